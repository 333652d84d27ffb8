// Issue 19 §2 and §3 on the safety loop's side: no single robot signal is trusted, and a
// commanded stop is proven. Synthetic controller states, injected time.
#include <cmath>

#include "hybridcell/safety/robot_checks.hpp"
#include "hybridcell/safety/safety_monitor.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::safety;

namespace {

constexpr std::uint64_t kCycle = 4000;  // µs

// A controller whose arm moves A1 at `speed` and reports `reported` as its speed.
struct Arm {
  RobotModel model = testing::load_shipped_robot();
  RolloutConfig rollout;
  RobotCheckConfig config;
  RobotChecks* checks = nullptr;
  RobotState s = testing::state_at(model, JointVector{});
  std::uint64_t now = 1'000'000;
  std::uint16_t hb = 0;
  RobotState judged;

  Arm() { checks = new RobotChecks(model, rollout, config); }
  ~Arm() { delete checks; }
  // One cycle: the arm moves by its true speed, the state is read, the check runs; the
  // command written in the previous cycle asked for `stop`.
  RobotCheckFault cycle(double true_speed, double reported, bool stop, bool echo = true) {
    now += kCycle;
    s.q[0] += true_speed * kCycle * 1e-6;
    s.qd[0] = reported;
    if (echo) s.command_echo = hb;
    const RobotCheckFault f = checks->update(s, now, stop, true, hb, &judged);
    ++hb;
    return f;
  }
};

}  // namespace

TEST_GROUP(RobotChecks){};

TEST(RobotChecks, AStateThatAgreesWithItsMotionPasses) {
  Arm a;
  for (int i = 0; i < 50; ++i) LONGS_EQUAL(0, static_cast<int>(a.cycle(2.0, 2.0, false)));
  DOUBLES_EQUAL(2.0, a.judged.qd[0], 1e-9);
}

TEST(RobotChecks, AReportedSpeedOfZeroWhileTheArmMovesIsReplacedByTheObservedOne) {
  Arm a;
  a.cycle(2.0, 0.0, false);
  a.cycle(2.0, 0.0, false);
  DOUBLES_EQUAL(2.0, a.judged.qd[0], 1e-6);  // the roll-out sees the motion at once
}

TEST(RobotChecks, AReportedSpeedOfZeroWhileTheArmMovesFaultsAfterTheConfiguredCycles) {
  Arm a;
  RobotCheckFault f = RobotCheckFault::kNone;
  int cycles = 0;
  while (f == RobotCheckFault::kNone && cycles < 20) {
    f = a.cycle(2.0, 0.0, false);
    ++cycles;
  }
  CHECK(f == RobotCheckFault::kSpeedMismatch);
  LONGS_EQUAL(1 + static_cast<int>(a.config.speed_mismatch_cycles), cycles);  // first: no reference
}

TEST(RobotChecks, AFrozenStateWithACountingHeartbeatFaultsWhileTheArmMoves) {
  Arm a;
  for (int i = 0; i < 5; ++i) a.cycle(2.0, 2.0, false);
  RobotCheckFault f = RobotCheckFault::kNone;
  for (int i = 0; i < 10 && f == RobotCheckFault::kNone; ++i) f = a.cycle(0.0, 2.0, false);
  CHECK(f == RobotCheckFault::kSpeedMismatch);
}

TEST(RobotChecks, AControllerThatStopsEchoingOurCommandsFaults) {
  Arm a;
  for (int i = 0; i < 5; ++i) a.cycle(0.0, 0.0, false);
  RobotCheckFault f = RobotCheckFault::kNone;
  int cycles = 0;
  while (f == RobotCheckFault::kNone && cycles < 20) {
    f = a.cycle(0.0, 0.0, false, /*echo=*/false);
    ++cycles;
  }
  CHECK(f == RobotCheckFault::kEchoMissing);
  LONGS_EQUAL(static_cast<int>(a.config.max_echo_lag_cycles) + 1, cycles);  // lag > the limit
}

TEST(RobotChecks, AControllerThatFlagsTheCommandBlockAsBadFaults) {
  Arm a;
  a.cycle(0.0, 0.0, false);
  a.s.command_error = true;
  CHECK(a.cycle(0.0, 0.0, false) == RobotCheckFault::kCommandRejected);
}

TEST(RobotChecks, AStopThatIsNeverAcknowledgedFaultsAfterTheReactionTime) {
  Arm a;
  for (int i = 0; i < 5; ++i) a.cycle(2.0, 2.0, false);
  a.s.stop = StopState::kNone;  // ignores stop 2 and keeps going
  RobotCheckFault f = RobotCheckFault::kNone;
  double t = 0;
  while (f == RobotCheckFault::kNone && t < 1.0) {
    f = a.cycle(2.0, 2.0, true);
    t += kCycle * 1e-6;
  }
  CHECK(f == RobotCheckFault::kStopNotAcknowledged);
  CHECK_TRUE(t <= a.model.reaction_time_s + a.config.stop_ack_slack_s + 2 * kCycle * 1e-6);
}

TEST(RobotChecks, AnAcknowledgedStopThatDoesNotBrakeLeavesTheEnvelope) {
  Arm a;
  for (int i = 0; i < 5; ++i) a.cycle(2.0, 2.0, false);
  a.s.stop = StopState::kStop2Ramping;  // says it brakes, does not
  RobotCheckFault f = RobotCheckFault::kNone;
  for (int i = 0; i < 300 && f == RobotCheckFault::kNone; ++i) f = a.cycle(2.0, 2.0, true);
  CHECK(f == RobotCheckFault::kOutsideEnvelope);
}

TEST(RobotChecks, APathStopWithinTheRollOutsBrakingTimeStaysInsideTheEnvelope) {
  Arm a;
  for (int i = 0; i < 5; ++i) a.cycle(2.0, 2.0, false);
  a.s.stop = StopState::kStop2Ramping;
  const double tr = a.model.reaction_time_s + a.rollout.extra_reaction_s;
  const double tb = stopping_horizon_s(a.model, a.rollout, a.s) - tr;
  double v = 2.0, t = 0;
  for (int i = 0; i < 300; ++i) {
    t += kCycle * 1e-6;
    // Brakes from the controller's own reaction on, a linear ramp just inside T_b.
    if (t > a.model.reaction_time_s) v = std::max(0.0, v - 2.0 / (0.95 * tb) * kCycle * 1e-6);
    LONGS_EQUAL(0, static_cast<int>(a.cycle(v, v, true)));
  }
}

TEST(RobotChecks, ABrakeThreeTimesSlowerThanTheRollOutAssumesLeavesTheEnvelope) {
  Arm a;
  for (int i = 0; i < 5; ++i) a.cycle(2.0, 2.0, false);
  a.s.stop = StopState::kStop2Ramping;
  const double tr = a.model.reaction_time_s + a.rollout.extra_reaction_s;
  const double tb = stopping_horizon_s(a.model, a.rollout, a.s) - tr;
  double v = 2.0, t = 0;
  RobotCheckFault f = RobotCheckFault::kNone;
  for (int i = 0; i < 500 && f == RobotCheckFault::kNone; ++i) {
    t += kCycle * 1e-6;
    if (t > a.model.reaction_time_s) v = std::max(0.0, v - 2.0 / (3.0 * tb) * kCycle * 1e-6);
    f = a.cycle(v, v, true);
  }
  CHECK(f == RobotCheckFault::kOutsideEnvelope);
  CHECK_TRUE(t < tr + tb + 0.05);  // caught before the bound's own standstill time
}

TEST_GROUP(StopEffectInTheMonitor){};

TEST(StopEffectInTheMonitor, AnIneffectiveStopLatchesFaultAndOpensTheHardwiredStopUntilTheReset) {
  const RobotModel model = testing::load_shipped_robot();
  MonitorConfig config;
  SafetyMonitor monitor(model, config);
  RobotState s = testing::state_at(model, JointVector{});
  s.q[0] = -1.0;
  s.qd[0] = 2.0;
  s.stop = StopState::kNone;  // a controller that ignores every stop
  std::uint64_t now = 1'000'000;
  std::uint16_t echo = 0;
  const CycleResult* r = nullptr;
  for (int i = 0; i < 100; ++i) {  // no human data: STOP commanded from the first cycle
    now += kCycle;
    s.q[0] += s.qd[0] * kCycle * 1e-6;
    s.command_echo = echo;
    CycleInputs in;
    in.now_us = now;
    in.robot_read_ok = true;
    in.robot = &s;
    r = &monitor.step(in);
    echo = r->command.heartbeat;
    if (r->mode == protocol::SafetyMode::kFault) break;
  }
  CHECK(r->mode == protocol::SafetyMode::kFault);
  CHECK(r->fault_flags & protocol::kReasonStopIneffective);
  CHECK_TRUE(r->command.hardwired_stop);
  CHECK_TRUE(r->command.safety_stop_1);
  CHECK(r->robot_check == RobotCheckFault::kStopNotAcknowledged);
}

TEST(StopEffectInTheMonitor, SpeedsThatDisagreeWithTheMotionAlsoOpenTheHardwiredStop) {
  // A frozen or lying state hides whether the arm brakes: the fieldbus alone is not trusted.
  const RobotModel model = testing::load_shipped_robot();
  MonitorConfig config;
  SafetyMonitor monitor(model, config);
  RobotState s = testing::state_at(model, JointVector{});
  s.q[0] = -1.0;
  s.stop = StopState::kStop2Ramping;
  std::uint64_t now = 1'000'000;
  std::uint16_t echo = 0;
  const CycleResult* r = nullptr;
  for (int i = 0; i < 50; ++i) {
    now += kCycle;
    s.q[0] += 2.0 * kCycle * 1e-6;  // moves at 2 rad/s, reports qd = 0
    s.command_echo = echo;
    CycleInputs in;
    in.now_us = now;
    in.robot_read_ok = true;
    in.robot = &s;
    r = &monitor.step(in);
    echo = r->command.heartbeat;
    if (r->mode == protocol::SafetyMode::kFault) break;
  }
  CHECK(r->fault_flags & protocol::kReasonSpeedMismatch);
  CHECK_TRUE(r->command.hardwired_stop);
}

TEST(StopEffectInTheMonitor, AStateIsRolledOutFromItsOwnTime) {
  const RobotModel model = testing::load_shipped_robot();
  MonitorConfig config;
  SafetyMonitor fresh(model, config), aged(model, config);
  RobotState s = testing::state_at(model, JointVector{});
  s.qd[0] = 1.0;
  s.q[0] = 0.0;
  const protocol::HumanSpheres far = testing::human_at(3.0, 0, 1'000'000);
  fresh.accept_spheres(far, 1'000'000);
  aged.accept_spheres(far, 1'000'000);
  CycleInputs in;
  in.now_us = 1'000'000;
  in.robot_read_ok = true;
  in.robot = &s;
  const double h_fresh = fresh.step(in).horizon_s;
  s.age_us = 12'000;  // the controller's heartbeat had stood still for 12 ms
  const double h_aged = aged.step(in).horizon_s;
  // 12 ms more reaction, and the arm may have sped up meanwhile, so braking takes longer too.
  CHECK_TRUE(h_aged >= h_fresh + 0.012 - 1e-9);
}

// Issue 19 §4: the reaction-time budget is enforced, not assumed.
TEST_GROUP(ReactionBudget){};

namespace {

struct Loop {
  RobotModel model = testing::load_shipped_robot();
  MonitorConfig config;
  SafetyMonitor* monitor = nullptr;
  RobotState s = testing::state_at(model, JointVector{});
  std::uint64_t now = 1'000'000;
  std::uint16_t echo = 0;
  Loop() { monitor = new SafetyMonitor(model, config); }
  ~Loop() { delete monitor; }
  const CycleResult& step(std::uint64_t dt_us, bool write_ok = true) {
    now += dt_us;
    s.command_echo = echo;
    monitor->accept_spheres(testing::human_at(3.0, 0, now), now);
    CycleInputs in;
    in.now_us = now;
    in.robot_read_ok = true;
    in.robot_write_ok = write_ok;
    in.robot = &s;
    const CycleResult& r = monitor->step(in);
    echo = r.command.heartbeat;
    return r;
  }
};

}  // namespace

TEST(ReactionBudget, AStallIsCountedByTheCyclesItSwallowed) {
  Loop l;
  for (int i = 0; i < 10; ++i) l.step(kCycle);
  const CycleResult& r = l.step(100'000);  // one 100 ms stall: 24 cycles missed, not 1
  CHECK(r.mode == protocol::SafetyMode::kFault);
  CHECK(r.fault_flags & protocol::kReasonOverrun);
  LONGS_EQUAL(24, l.monitor->counters().missed_cycles);
}

TEST(ReactionBudget, ALateCycleWithinTheBudgetIsNoFault) {
  Loop l;
  for (int i = 0; i < 10; ++i) l.step(kCycle);
  // 7 ms: one cycle missed, the command in force 7 ms old (budget 8 ms).
  CHECK(l.step(7'000).mode != protocol::SafetyMode::kFault);
  for (int i = 0; i < 10; ++i) CHECK(l.step(kCycle).mode != protocol::SafetyMode::kFault);
}

TEST(ReactionBudget, NoGoodWriteForLongerThanTheBudgetFaults) {
  Loop l;
  l.config.max_consecutive_link_errors = 5;  // tolerated write failures...
  delete l.monitor;
  l.monitor = new SafetyMonitor(l.model, l.config);
  for (int i = 0; i < 10; ++i) l.step(kCycle);
  // The last cycle's write failed: the command in force was written 8 ms ago, at the budget.
  const CycleResult& first = l.step(kCycle, false);
  CHECK_EQUAL_TEXT(0u, first.fault_flags, "a write failure within the budget");
  const CycleResult& r = l.step(kCycle, false);  // ...but then 12 ms: beyond it
  CHECK(r.mode == protocol::SafetyMode::kFault);
  CHECK(r.fault_flags & protocol::kReasonOverrun);
}

// Issue 19 §2: the held part is part of the robot.
TEST_GROUP(Payload){};

namespace {

// Gap and mode after the hold time with a body at (x, 0) and the arm at rest in the zero posture
// (stretched along +x), for a monitor built with `config`.
std::pair<double, protocol::SafetyMode> settle(const MonitorConfig& config, double x,
                                               const protocol::RobotPlan* plan = nullptr) {
  const RobotModel model = testing::load_shipped_robot();
  SafetyMonitor m(model, config);
  RobotState s = testing::state_at(model, JointVector{});
  std::uint64_t now = 1'000'000;
  std::uint16_t echo = 0;
  const CycleResult* r = nullptr;
  for (int i = 0; i < 200; ++i) {
    now += kCycle;
    s.command_echo = echo;
    m.accept_spheres(testing::human_at(x, 0, now), now);
    if (plan != nullptr) {
      protocol::RobotPlan p = *plan;
      p.start_time_us = now - 100'000;
      m.accept_plan(p, now);
    }
    CycleInputs in;
    in.now_us = now;
    in.robot_read_ok = true;
    in.robot = &s;
    r = &m.step(in);
    echo = r->command.heartbeat;
  }
  return {r->separation.min_gap_m, r->mode};
}

}  // namespace

TEST(Payload, AHeldPartSweepsIntoABodyTheBareGripperWouldMiss) {
  MonitorConfig bare;
  MonitorConfig loaded;
  loaded.max_payload.count = 1;
  loaded.max_payload.capsules[0].radius = 0.30F;
  // Walk the body in until the bare arm just stops; one step farther out it runs.
  double x = 3.0;
  while (x > 0.5 && settle(bare, x - 0.05).second == protocol::SafetyMode::kRun) x -= 0.05;
  const auto b = settle(bare, x);
  const auto l = settle(loaded, x);
  CHECK(b.second == protocol::SafetyMode::kRun);
  CHECK(l.second == protocol::SafetyMode::kStop);
  CHECK_TRUE(l.first < b.first);
}

TEST(Payload, APlanDeclaresWhatIsHeld) {
  MonitorConfig loaded;
  loaded.max_payload.count = 1;
  loaded.max_payload.capsules[0].radius = 0.30F;
  protocol::RobotPlan hold;  // an explicit hold at the zero posture for 2 s, nothing held
  hold.joint_count = 6;
  hold.waypoint_count = 2;
  hold.waypoints[1].t_offset_us = 2'000'000;
  double x = 3.0;
  while (x > 0.5 && settle(loaded, x - 0.05, &hold).second == protocol::SafetyMode::kRun) {
    x -= 0.05;
  }
  CHECK(settle(loaded, x, &hold).second == protocol::SafetyMode::kRun);  // declared: nothing
  hold.payload_count = 1;
  hold.payload[0].radius = 0.30F;
  CHECK(settle(loaded, x, &hold).second == protocol::SafetyMode::kStop);  // declared: the part
}
