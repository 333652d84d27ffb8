// Issue 18's defects on the safety loop's side, each reproduced first: a capture time from the
// future, bodies that are no body, a reset that starts the robot, timers that follow a stepped
// protocol clock, and ISO 13855's approach speed. Time is injected; no clock is read.
#include "hybridcell/safety/safety_monitor.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::safety;
using protocol::SafetyMode;

namespace {

constexpr std::uint64_t kCycle = 4000;  // µs
constexpr double kFar = 3.0;            // m: clear of any roll-out at rest
constexpr double kNear = 1.2;           // m: inside the required separation

struct Cell {
  RobotModel model = testing::load_shipped_robot();
  MonitorConfig config;
  SafetyMonitor* monitor = nullptr;
  RobotState robot;
  std::uint64_t now = 1'000'000;        // monotonic
  std::int64_t protocol_offset = 0;     // protocol clock minus monotonic, µs
  bool reset = false, start = false;
  std::uint16_t last_heartbeat = 0;

  void make() {
    delete monitor;
    monitor = new SafetyMonitor(model, config);
    robot = testing::state_at(model, JointVector{});
  }
  ~Cell() { delete monitor; }
  std::uint64_t pnow() const { return static_cast<std::uint64_t>(static_cast<std::int64_t>(now) + protocol_offset); }
  const CycleResult& step() {
    now += kCycle;
    CycleInputs in;
    in.now_us = now;
    in.protocol_now_us = pnow();
    in.robot_read_ok = true;
    robot.command_echo = last_heartbeat;  // a controller that takes every command
    in.robot = &robot;
    in.reset_input = reset;
    in.start_input = start;
    const CycleResult& r = monitor->step(in);
    last_heartbeat = r.command.heartbeat;
    return r;
  }
  void send(const protocol::HumanSpheres& m) { monitor->accept_spheres(m, now, pnow()); }
  void human(double x) { send(testing::human_at(x, 0, pnow())); }
  const CycleResult& run_with_human(double x, double seconds) {
    const CycleResult* r = nullptr;
    for (int i = 0; i < static_cast<int>(seconds * 1e6 / kCycle); ++i) {
      human(x);
      r = &step();
    }
    return *r;
  }
  // Cycles until `mode` or `max_cycles`; the number of cycles it took, or -1.
  int cycles_until(SafetyMode mode, int max_cycles, double human_x) {
    for (int i = 1; i <= max_cycles; ++i) {
      human(human_x);
      if (step().mode == mode) return i;
    }
    return -1;
  }
};

Cell* c = nullptr;

}  // namespace

TEST_GROUP(HumanDataIntegrity) {
  void setup() override {
    c = new Cell;
    c->make();
  }
  void teardown() override { delete c; }
};

TEST(HumanDataIntegrity, AFrameFromTheFutureDoesNotKeepTheRobotRunningWithAPersonInside) {
  CHECK(c->run_with_human(kFar, 1.0).mode == SafetyMode::kRun);
  // One genuine-looking frame captured 60 s ahead (a host clock glitch), showing nobody near.
  c->send(testing::human_at(kFar, 0, c->pnow() + 60'000'000));
  // Then the person walks inside the separation; the genuine frames must be taken at once.
  const int budget = static_cast<int>((c->config.human_watchdog_us + kCycle) / kCycle);
  const int took = c->cycles_until(SafetyMode::kStop, budget, kNear);
  CHECK_TRUE(took > 0);
  CHECK_TRUE(took <= budget);
}

TEST(HumanDataIntegrity, HeldDataCapturedInTheFutureStopsTheRobot) {
  CHECK(c->run_with_human(kFar, 1.0).mode == SafetyMode::kRun);
  c->send(testing::human_at(kFar, 0, c->pnow() + 3'000'000));  // +3 s, nothing after it
  const CycleResult& r = c->step();
  CHECK(r.mode == SafetyMode::kStop);
  CHECK(r.reasons & protocol::kReasonHumanDataStale);
}

TEST(HumanDataIntegrity, ACaptureJustAheadWithinTheToleranceIsFresh) {
  c->run_with_human(kFar, 1.0);
  c->send(testing::human_at(kFar, 0, c->pnow() + kCycle + c->config.max_capture_future_us));
  CHECK(c->step().mode == SafetyMode::kRun);
}

TEST(HumanDataIntegrity, ATrackedPersonWithTooFewSpheresStopsTheRobot) {
  c->run_with_human(kFar, 1.0);
  c->send(testing::human_at(kFar, 0, c->pnow(), c->config.body.min_spheres - 1));
  const CycleResult& r = c->step();
  CHECK(r.mode == SafetyMode::kStop);
  CHECK(r.reasons & protocol::kReasonHumanImplausible);
  LONGS_EQUAL(1, c->monitor->counters().implausible_bodies);
}

TEST(HumanDataIntegrity, ATrackedPersonWithZeroSpheresStopsTheRobot) {
  c->run_with_human(kFar, 1.0);
  c->send(testing::human_at(kFar, 0, c->pnow(), 0));
  CHECK(c->step().reasons & protocol::kReasonHumanImplausible);
}

TEST(HumanDataIntegrity, APersonLargerThanABodyStopsTheRobot) {
  c->run_with_human(kFar, 1.0);
  protocol::HumanSpheres m = testing::human_at(kFar, 0, c->pnow());
  m.humans[0].spheres[0].x = static_cast<float>(kFar + 3.5);  // one sphere 3.5 m off the rest
  c->send(m);
  CHECK(c->step().reasons & protocol::kReasonHumanImplausible);
}

TEST(HumanDataIntegrity, ASphereFasterThanAHumanStopsTheRobotUntilPlausibleDataFollows) {
  c->run_with_human(kFar, 1.0);
  // 2 m within one 4 ms frame interval: 500 m/s.
  c->human(kFar + 2.0);
  CHECK(c->step().reasons & protocol::kReasonHumanImplausible);
  c->human(kFar + 2.0);  // the same place again: plausible, so only the hold time remains
  const CycleResult& r = c->step();
  CHECK_FALSE(r.reasons & protocol::kReasonHumanImplausible);
  CHECK(r.mode == SafetyMode::kStop);
}

TEST(HumanDataIntegrity, AWalkingPersonStaysPlausible) {
  c->run_with_human(kFar, 1.0);
  double x = kFar;
  for (int i = 0; i < 250; ++i) {  // 1 s at 2 m/s, one frame per cycle
    x += 2.0 * kCycle * 1e-6;
    c->human(x);
    CHECK_FALSE(c->step().reasons & protocol::kReasonHumanImplausible);
  }
}

TEST(HumanDataIntegrity, AResetAloneNeverStartsTheRobot) {
  c->run_with_human(kFar, 1.0);
  c->reset = true;  // a reset edge, no FAULT latched: forwarded, then a start is required
  c->step();
  c->reset = false;
  const CycleResult& r = c->run_with_human(kFar, 2.0);
  CHECK(r.mode == SafetyMode::kStop);
  CHECK(r.reasons & protocol::kReasonStartRequired);
}

TEST(HumanDataIntegrity, AStartAfterTheResetRunsOnlyAfterTheHoldTime) {
  c->run_with_human(kFar, 1.0);
  c->reset = true;
  c->step();
  c->reset = false;
  c->run_with_human(kFar, 0.1);
  c->start = true;
  c->human(kFar);
  CHECK(c->step().mode == SafetyMode::kStop);  // the hold time runs from the start
  c->start = false;
  CHECK(c->run_with_human(kFar, 0.4).mode == SafetyMode::kStop);
  CHECK(c->run_with_human(kFar, 0.2).mode == SafetyMode::kRun);
  LONGS_EQUAL(1, c->monitor->counters().starts);
}

TEST(HumanDataIntegrity, AStartInTheSameCycleAsTheResetIsNotASeparateStart) {
  c->run_with_human(kFar, 1.0);
  c->reset = true;
  c->start = true;
  c->step();
  c->reset = false;
  c->start = false;
  CHECK(c->run_with_human(kFar, 1.0).reasons & protocol::kReasonStartRequired);
}

TEST(HumanDataIntegrity, AStartIsRequiredAtStartupWhenConfigured) {
  c->config.start_required_at_startup = true;
  c->make();
  CHECK(c->run_with_human(kFar, 1.0).reasons & protocol::kReasonStartRequired);
  c->start = true;
  c->human(kFar);
  c->step();
  c->start = false;
  CHECK(c->run_with_human(kFar, 0.6).mode == SafetyMode::kRun);
}

TEST(HumanDataIntegrity, ABackwardStepOfTheProtocolClockDoesNotSkipTheHoldTime) {
  c->run_with_human(kFar, 1.0);
  c->human(kNear);
  CHECK(c->step().mode == SafetyMode::kStop);
  // The realtime protocol clock steps back by 10 s; the monotonic clock goes on.
  c->protocol_offset -= 10'000'000;
  c->run_with_human(kFar, 0.2);
  const CycleResult& r = c->run_with_human(kFar, 0.1);
  CHECK(r.mode == SafetyMode::kStop);  // 0.3 s after the intrusion: the 0.5 s hold is not over
  CHECK(c->run_with_human(kFar, 0.4).mode == SafetyMode::kRun);
}

TEST(HumanDataIntegrity, AForwardStepOfTheProtocolClockMakesHeldDataStaleNotFresh) {
  c->run_with_human(kFar, 1.0);
  c->protocol_offset += 10'000'000;  // held data now 10 s old on the protocol clock
  CHECK(c->step().reasons & protocol::kReasonHumanDataStale);
}

TEST(HumanDataIntegrity, NoFrameForTheWatchdogStopsEvenIfTheProtocolClockStandsStill) {
  c->run_with_human(kFar, 1.0);
  // The protocol clock freezes (offset falls as monotonic time goes on): capture ages stay 0.
  for (int i = 0; i < 30; ++i) {
    c->protocol_offset -= static_cast<std::int64_t>(kCycle);
    c->step();
  }
  CHECK(c->step().reasons & protocol::kReasonHumanDataStale);
}

TEST_GROUP(ApproachSpeed){};

TEST(ApproachSpeed, UsesTwoMetresPerSecondWhereTheDistanceStaysWithinHalfAMetre) {
  SeparationConfig s;
  DOUBLES_EQUAL(0.40, approach_distance_m(s, 0.20), 1e-12);
  DOUBLES_EQUAL(0.50, approach_distance_m(s, 0.25), 1e-12);
}

TEST(ApproachSpeed, UsesOnePointSixBeyondWithHalfAMetreAtLeast) {
  SeparationConfig s;
  DOUBLES_EQUAL(0.50, approach_distance_m(s, 0.26), 1e-12);  // 1.6 x 0.26 = 0.416 < 0.5
  DOUBLES_EQUAL(1.6 * 0.59, approach_distance_m(s, 0.59), 1e-12);
}

TEST(ApproachSpeed, NeverBelowTheStandardsMinimum) {
  SeparationConfig s;
  DOUBLES_EQUAL(0.10, approach_distance_m(s, 0.01), 1e-12);
}

TEST(ApproachSpeed, IsNonDecreasingInTime) {
  SeparationConfig s;
  double last = 0;
  for (int i = 0; i <= 2000; ++i) {
    const double d = approach_distance_m(s, i * 1e-3);
    CHECK_TRUE(d >= last);
    last = d;
  }
}
