// Every mode transition and fail-safe rule of the safety monitor, driven by injected time.
#include <algorithm>
#include <cmath>
#include <limits>

#include "hybridcell/safety/safety_monitor.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::safety;
using protocol::SafetyMode;

namespace {

constexpr std::uint64_t kCycle = 4000;  // µs
constexpr double kFar = 3.0;            // m from the base: clear of any roll-out at rest
constexpr double kNear = 1.2;           // m: inside the required separation of the stretched arm
constexpr std::uint16_t kMaxTrackingUncertaintyMmForTest = protocol::kMaxTrackingUncertaintyMm;

struct Bench {
  RobotModel model = testing::load_shipped_robot();
  MonitorConfig config;
  SafetyMonitor* monitor = nullptr;
  RobotState robot;
  std::uint64_t now = 1'000'000;
  bool reset = false, start = false;
  bool read_ok = true, write_ok = true, overrun = false;
  std::uint32_t rejected = 0;
  std::uint16_t last_heartbeat = 0;

  void make() {
    delete monitor;
    monitor = new SafetyMonitor(model, config);
    robot = testing::state_at(model, JointVector{});
  }
  const CycleResult& step() {
    now += kCycle;
    CycleInputs in;
    in.now_us = now;
    in.robot_read_ok = read_ok;
    in.robot_write_ok = write_ok;
    robot.command_echo = last_heartbeat;  // a controller that takes every command
    in.robot = &robot;
    in.rejected_frames = rejected;
    in.overrun = overrun;
    in.reset_input = reset;
    in.start_input = start;
    rejected = 0;
    const CycleResult& r = monitor->step(in);
    last_heartbeat = r.command.heartbeat;
    return r;
  }
  void human(double x, std::uint16_t uncertainty_mm = 0) {
    protocol::HumanSpheres m = testing::human_at(x, 0, now);
    m.tracking_uncertainty_mm = uncertainty_mm;
    monitor->accept_spheres(m, now);
  }
  // Steps `seconds` of cycles with fresh human data at x every cycle.
  const CycleResult& run_with_human(double x, double seconds) {
    const CycleResult* r = nullptr;
    const auto n = static_cast<int>(seconds * 1e6 / kCycle);
    for (int i = 0; i < n; ++i) {
      human(x);
      r = &step();
    }
    return *r;
  }
};

Bench* b = nullptr;

}  // namespace

TEST_GROUP(SafetyMonitor){void setup() override{b = new Bench;
b->make();
}
void teardown() override {
  delete b->monitor;
  delete b;
}
}
;

TEST(SafetyMonitor, StopsWhenNoHumanDataHasArrivedYet) {
  const CycleResult& r = b->step();
  CHECK(r.mode == SafetyMode::kStop);
  CHECK(r.reasons & protocol::kReasonNoHumanData);
  CHECK_TRUE(r.command.safety_stop_2);
  CHECK_FALSE(r.command.safety_stop_1);
  LONGS_EQUAL(0, r.command.override_pct);
}

TEST(SafetyMonitor, RunsOnlyAfterTheHoldTimeWhenTheHumanIsFarAway) {
  const CycleResult& early = b->run_with_human(kFar, 0.2);
  CHECK(early.mode == SafetyMode::kStop);
  CHECK(early.reasons & protocol::kReasonHoldTime);
  const CycleResult& later = b->run_with_human(kFar, 0.4);
  CHECK(later.mode == SafetyMode::kRun);
  LONGS_EQUAL(protocol::kReasonNone, later.reasons);
  LONGS_EQUAL(100, later.command.override_pct);
  CHECK_FALSE(later.command.safety_stop_2);
  CHECK_TRUE(later.separation.min_gap_m > later.separation.required_m);
}

TEST(SafetyMonitor, StopsWhenHumanDataIsOlderThanTheWatchdog) {
  b->run_with_human(kFar, 1.0);
  // No new data for longer than the 100 ms watchdog.
  const CycleResult* r = nullptr;
  for (int i = 0; i < 24; ++i) r = &b->step();
  CHECK(r->mode == SafetyMode::kRun);  // 96 ms: still fresh
  for (int i = 0; i < 2; ++i) r = &b->step();
  CHECK(r->mode == SafetyMode::kStop);
  CHECK(r->reasons & protocol::kReasonHumanDataStale);
}

TEST(SafetyMonitor, StopsWhenTrackingReportsALostOrImplausibleHuman) {
  b->run_with_human(kFar, 1.0);
  protocol::HumanSpheres msg = testing::human_at(kFar, 0, b->now);
  msg.humans[0].state = protocol::TrackingState::kLost;
  b->monitor->accept_spheres(msg, b->now);
  const CycleResult& r = b->step();
  CHECK(r.mode == SafetyMode::kStop);
  CHECK(r.reasons & protocol::kReasonTrackingLost);
  b->run_with_human(kFar, 1.0);
  msg.capture_time_us = b->now;
  msg.humans[0].state = protocol::TrackingState::kImplausible;
  b->monitor->accept_spheres(msg, b->now);
  CHECK(b->step().reasons & protocol::kReasonTrackingLost);
}

TEST(SafetyMonitor, StopsWhenASphereEntersTheRequiredSeparation) {
  b->run_with_human(kFar, 1.0);
  b->human(kNear);
  const CycleResult& r = b->step();
  CHECK(r.mode == SafetyMode::kStop);
  CHECK(r.reasons & protocol::kReasonSeparation);
  CHECK_TRUE(r.separation.min_gap_m < r.separation.required_m);
}

TEST(SafetyMonitor, AReportedTrackingUncertaintyAboveTheFloorWidensTheSeparationByTheDifference) {
  const double floor = b->config.separation.tracking_uncertainty_m;
  const double base = b->run_with_human(kFar, 0.6).separation.required_m;
  b->human(kFar, 150);
  DOUBLES_EQUAL(base + 0.150 - floor, b->step().separation.required_m, 1e-9);
  b->human(kFar, kMaxTrackingUncertaintyMmForTest);
  DOUBLES_EQUAL(base + 0.5 - floor, b->step().separation.required_m, 1e-9);
}

TEST(SafetyMonitor, AReportBelowTheFloorOrNoReportKeepsTheConfiguredTrackingUncertainty) {
  const double base = b->run_with_human(kFar, 0.6).separation.required_m;
  b->human(kFar, 20);  // below the 50 mm floor
  DOUBLES_EQUAL(base, b->step().separation.required_m, 1e-9);
  b->human(kFar, 0);
  DOUBLES_EQUAL(base, b->step().separation.required_m, 1e-9);
}

TEST(SafetyMonitor, ResumesOnlyAfterTheSeparationHasBeenClearForTheHoldTime) {
  b->run_with_human(kFar, 1.0);
  b->run_with_human(kNear, 0.1);
  const CycleResult& clear_soon = b->run_with_human(kFar, 0.48);
  CHECK(clear_soon.mode == SafetyMode::kStop);
  CHECK(clear_soon.reasons == protocol::kReasonHoldTime);
  CHECK(b->run_with_human(kFar, 0.04).mode == SafetyMode::kRun);
}

// Where the person stands so that the separation is clear by `clearance` metres, found from the
// gap at kFar (the gap falls one for one as the person comes closer along x there).
double at_clearance(double clearance) {
  const CycleResult& far = b->run_with_human(kFar, 0.6);
  CHECK(far.mode == SafetyMode::kRun);
  return kFar - (far.separation.min_gap_m - far.separation.required_m - clearance);
}

TEST(SafetyMonitor, AResumeMarginKeepsTheStopWhileThePersonIsClearByLessThanIt) {
  b->config.resume_age_margin_us = 50'000;  // 1.6 m/s x 0.05 s = 0.08 m
  b->make();
  b->run_with_human(kFar, 1.0);
  const double x = at_clearance(0.04);
  b->run_with_human(kNear, 0.1);
  const CycleResult& hover = b->run_with_human(x, 2.0);
  const double clearance = hover.separation.min_gap_m - hover.separation.required_m;
  CHECK_TRUE_TEXT(clearance > 0.02 && clearance < 0.06, "the person is not where the test meant");
  CHECK(hover.mode == SafetyMode::kStop);
  LONGS_EQUAL(protocol::kReasonHoldTime, hover.reasons);
  CHECK(b->monitor->counters().resume_deferred_cycles > 400);
  // Clear by more than the margin: the hold time runs out as usual.
  CHECK(b->run_with_human(kFar, 0.48).mode == SafetyMode::kStop);
  CHECK(b->run_with_human(kFar, 0.04).mode == SafetyMode::kRun);
}

TEST(SafetyMonitor, WithoutAResumeMarginThePersonClearByLittleResumesAfterTheHoldTime) {
  b->run_with_human(kFar, 1.0);
  const double x = at_clearance(0.04);
  b->run_with_human(kNear, 0.1);
  CHECK(b->run_with_human(x, 0.48).mode == SafetyMode::kStop);
  CHECK(b->run_with_human(x, 0.04).mode == SafetyMode::kRun);
  LONGS_EQUAL(0, b->monitor->counters().resume_deferred_cycles);
}

TEST(SafetyMonitor, AResumeMarginNeverDelaysAStop) {
  b->config.resume_age_margin_us = 50'000;
  b->make();
  b->run_with_human(kFar, 1.0);
  const double x = at_clearance(0.04);
  // Running with the person clear by less than the margin: RUN goes on (the margin is no
  // threshold for running), and the first cycle inside the separation stops.
  // Walking there at 1 m/s (a jump would be a stop cause of its own).
  const CycleResult* r = nullptr;
  for (double at = kFar; at > x; at -= 0.004) {
    b->human(std::max(at, x));
    r = &b->step();
    CHECK(r->mode == SafetyMode::kRun);
  }
  CHECK(b->run_with_human(x, 0.5).mode == SafetyMode::kRun);
  b->human(kNear);
  CHECK(b->step().mode == SafetyMode::kStop);
}

TEST(SafetyMonitor, NeverReleasesAStopWhileTheHumanStaysClose) {
  b->run_with_human(kFar, 1.0);
  const CycleResult& r = b->run_with_human(kNear, 5.0);
  CHECK(r.mode == SafetyMode::kStop);
  CHECK(r.reasons & protocol::kReasonSeparation);
}

TEST(SafetyMonitor, CountsARejectedFrameAndFaultsOnASecondWithinTheWindow) {
  b->run_with_human(kFar, 1.0);
  b->rejected = 1;
  b->human(kFar);
  CHECK(b->step().mode == SafetyMode::kRun);
  LONGS_EQUAL(1, b->monitor->counters().rejected_frames);
  b->run_with_human(kFar, 0.5);
  b->rejected = 1;
  b->human(kFar);
  const CycleResult& r = b->step();
  CHECK(r.mode == SafetyMode::kFault);
  CHECK(r.fault_flags & protocol::kReasonRejectedFrames);
  CHECK_TRUE(r.command.safety_stop_1);
}

TEST(SafetyMonitor, DoesNotFaultOnRejectedFramesFartherApartThanTheWindow) {
  b->run_with_human(kFar, 1.0);
  b->rejected = 1;
  b->run_with_human(kFar, 1.1);
  b->rejected = 1;
  CHECK(b->run_with_human(kFar, 0.01).mode == SafetyMode::kRun);
}

TEST(SafetyMonitor, FaultsWhenTheFieldbusReadFails) {
  b->run_with_human(kFar, 1.0);
  b->read_ok = false;
  const CycleResult& r = b->run_with_human(kFar, 0.004);
  CHECK(r.mode == SafetyMode::kFault);
  CHECK(r.fault_flags & protocol::kReasonFieldbus);
}

TEST(SafetyMonitor, FaultsWhenTheFieldbusWriteFailed) {
  b->run_with_human(kFar, 1.0);
  b->write_ok = false;
  CHECK(b->run_with_human(kFar, 0.004).fault_flags & protocol::kReasonFieldbus);
}

TEST(SafetyMonitor, FaultsOnANonFiniteOrOutOfLimitRobotState) {
  b->run_with_human(kFar, 1.0);
  b->robot.q[2] = std::numeric_limits<double>::quiet_NaN();
  CHECK(b->run_with_human(kFar, 0.004).fault_flags & protocol::kReasonRobotState);
  b->make();
  b->robot.q[0] = b->model.joints[0].max_rad + 0.1;
  CHECK(b->run_with_human(kFar, 0.004).fault_flags & protocol::kReasonRobotState);
  b->make();
  b->robot.qd[5] = b->model.joints[5].max_speed_rad_s * 1.5;
  CHECK(b->run_with_human(kFar, 0.004).fault_flags & protocol::kReasonRobotState);
  b->make();
  b->robot.joint_count = 7;
  CHECK(b->run_with_human(kFar, 0.004).fault_flags & protocol::kReasonRobotState);
}

TEST(SafetyMonitor, FaultsOnlyAfterTheConfiguredNumberOfConsecutiveOverruns) {
  b->run_with_human(kFar, 1.0);
  b->overrun = true;
  CHECK(b->run_with_human(kFar, 0.008).mode == SafetyMode::kRun);  // two in a row
  b->overrun = false;
  CHECK(b->run_with_human(kFar, 0.004).mode == SafetyMode::kRun);  // the run is broken
  b->overrun = true;
  b->run_with_human(kFar, 0.008);
  const CycleResult& r = b->run_with_human(kFar, 0.004);  // the third in a row
  CHECK(r.mode == SafetyMode::kFault);
  CHECK(r.fault_flags & protocol::kReasonOverrun);
  LONGS_EQUAL(5, b->monitor->counters().overruns);
}

TEST(SafetyMonitor, KeepsAFaultLatchedUntilAResetEdge) {
  b->run_with_human(kFar, 1.0);
  b->read_ok = false;
  b->run_with_human(kFar, 0.004);
  b->read_ok = true;
  const CycleResult& r = b->run_with_human(kFar, 2.0);
  CHECK(r.mode == SafetyMode::kFault);
  CHECK(r.reasons & protocol::kReasonResetRequired);
}

TEST(SafetyMonitor, IgnoresAResetWhileTheFaultCauseRemains) {
  b->run_with_human(kFar, 1.0);
  b->read_ok = false;
  b->run_with_human(kFar, 0.004);
  b->reset = true;
  CHECK(b->run_with_human(kFar, 0.004).mode == SafetyMode::kFault);
  b->read_ok = true;  // healthy again, but the button is still held: no new edge
  CHECK(b->run_with_human(kFar, 0.1).mode == SafetyMode::kFault);
  LONGS_EQUAL(0, b->monitor->counters().resets);
}

TEST(SafetyMonitor, ClearsAFaultOnAResetEdgeAndThenWaitsTheHoldTimeInStop) {
  b->run_with_human(kFar, 1.0);
  b->read_ok = false;
  b->run_with_human(kFar, 0.004);
  b->read_ok = true;
  b->run_with_human(kFar, 0.1);
  b->reset = true;
  const CycleResult& r = b->run_with_human(kFar, 0.004);
  CHECK(r.mode == SafetyMode::kStop);
  CHECK_TRUE(r.command.reset_request);
  CHECK_FALSE(r.command.safety_stop_1);
  LONGS_EQUAL(0, r.fault_flags);
  b->reset = false;
  CHECK(b->run_with_human(kFar, 1.0).reasons & protocol::kReasonStartRequired);
  b->start = true;  // the separate start (IEC 60204-1), then the hold time
  CHECK(b->run_with_human(kFar, 0.4).mode == SafetyMode::kStop);
  CHECK(b->run_with_human(kFar, 0.2).mode == SafetyMode::kRun);
}

TEST(SafetyMonitor, ForwardsALocalResetEdgeToTheControllerWhenNothingIsLatched) {
  CHECK(b->run_with_human(kFar, 1.0).mode == SafetyMode::kRun);
  b->reset = true;
  const CycleResult& r = b->run_with_human(kFar, 0.004);
  CHECK_TRUE(r.command.reset_request);  // e.g. the controller dropped its drives on its own
  CHECK(r.mode == SafetyMode::kStop);     // and motion then waits for a start
  CHECK(r.reasons & protocol::kReasonStartRequired);
  LONGS_EQUAL(0, b->monitor->counters().resets);  // nothing here was latched
  // A pulse the controller's own sampling cannot miss, then off although the input stays high.
  CHECK_TRUE(b->run_with_human(kFar, 0.012).command.reset_request);
  CHECK_FALSE(b->run_with_human(kFar, 0.012).command.reset_request);
  CHECK_FALSE(b->run_with_human(kFar, 0.1).command.reset_request);  // an edge, not a level
}

TEST(SafetyMonitor, ForwardsNoResetWhileAFaultCauseRemains) {
  b->run_with_human(kFar, 1.0);
  b->read_ok = false;
  b->run_with_human(kFar, 0.004);
  b->reset = true;
  CHECK_FALSE(b->run_with_human(kFar, 0.004).command.reset_request);
}

TEST(SafetyMonitor, SlowsBeforeItStopsInTriModalMode) {
  b->config.tri_modal = true;
  b->config.slow_margin_m = 0.5;
  b->make();
  b->run_with_human(kFar, 1.0);
  // Find the distance band between "required" and "required + margin" by walking closer.
  bool saw_slow = false;
  for (double x = kFar; x > kNear; x -= 0.01) {
    b->human(x);
    const CycleResult& r = b->step();
    if (r.mode == SafetyMode::kSlow) {
      saw_slow = true;
      LONGS_EQUAL(b->config.slow_override_pct, r.command.override_pct);
      CHECK_FALSE(r.command.safety_stop_2);
      CHECK_TRUE(r.separation.min_gap_m < r.separation.required_m + 0.5);
    }
    if (r.mode == SafetyMode::kStop) break;
  }
  CHECK_TRUE(saw_slow);
}

TEST(SafetyMonitor, NeverCommandsSlowInTheDefaultBiModalMode) {
  b->run_with_human(kFar, 1.0);
  for (double x = kFar; x > kNear; x -= 0.01) {
    b->human(x);
    const CycleResult& r = b->step();
    CHECK(r.mode == SafetyMode::kRun || r.mode == SafetyMode::kStop);
  }
}

TEST(SafetyMonitor, IgnoresSpheresCapturedBeforeTheDataItHolds) {
  b->run_with_human(kFar, 1.0);
  const std::uint64_t t = b->now;
  b->monitor->accept_spheres(testing::human_at(kNear, 0, t - 50'000), t);
  CHECK(b->step().mode == SafetyMode::kRun);
  LONGS_EQUAL(1, b->monitor->counters().stale_spheres_ignored);
}

TEST(SafetyMonitor, IncrementsTheCommandHeartbeatEveryCycle) {
  const std::uint16_t h1 = b->step().command.heartbeat;
  const std::uint16_t h2 = b->step().command.heartbeat;
  LONGS_EQUAL(h1 + 1, h2);
}

TEST(SafetyMonitor, CountsNobodyInTheCellAsClear) {
  protocol::HumanSpheres empty;
  empty.human_count = 0;
  const CycleResult* r = nullptr;
  for (int i = 0; i < 200; ++i) {
    empty.capture_time_us = b->now;
    b->monitor->accept_spheres(empty, b->now);
    r = &b->step();
  }
  CHECK(r->mode == SafetyMode::kRun);
  CHECK_FALSE(r->separation.any_sphere);
}

TEST(SafetyMonitor, JudgesAToleratedLinkErrorFromTheLastGoodStateAndFaultsWhenTheyRunLonger) {
  b->config.max_consecutive_link_errors = 3;
  b->make();
  const double fresh_horizon = b->run_with_human(kFar, 1.0).horizon_s;
  b->read_ok = false;
  const CycleResult& first = b->run_with_human(kFar, 0.008);  // two failed reads
  CHECK(first.mode == SafetyMode::kRun);
  CHECK_TRUE(first.separation_computed);
  // Rolled out from the state read 8 ms ago, over a reaction time 8 ms longer (and a longer
  // stop, since the joints may gain speed over that reaction time too).
  CHECK(first.horizon_s >= fresh_horizon + 0.008 - 1e-9);
  LONGS_EQUAL(2, b->monitor->counters().tolerated_link_errors);
  b->read_ok = true;
  CHECK(b->run_with_human(kFar, 0.004).mode == SafetyMode::kRun);
  b->read_ok = false;
  b->run_with_human(kFar, 0.008);
  CHECK(b->run_with_human(kFar, 0.004).mode == SafetyMode::kFault);  // the third in a row
}

TEST(SafetyMonitor, StillStopsForTheSeparationDuringAToleratedLinkError) {
  b->config.max_consecutive_link_errors = 3;
  b->make();
  b->run_with_human(kNear, 1.0);
  b->read_ok = false;
  const CycleResult& r = b->run_with_human(kNear, 0.004);
  CHECK(r.mode == SafetyMode::kStop);
  CHECK(r.reasons & protocol::kReasonSeparation);
  CHECK_FALSE(r.reasons & protocol::kReasonFieldbus);
}

TEST(SafetyMonitor, UsesAPlanThatArrivedAfterTheLastGoodStateDuringAToleratedLinkError) {
  b->config.max_consecutive_link_errors = 3;
  b->make();
  // A plan that holds the robot's posture (zero) from well before now to well after.
  protocol::RobotPlan hold;
  hold.joint_count = 6;
  hold.waypoint_count = 2;
  hold.start_time_us = b->now - 100'000;
  hold.waypoints[1].t_offset_us = 2'000'000;
  b->run_with_human(kFar, 1.0);
  b->monitor->accept_plan(hold, b->now);
  CHECK(b->run_with_human(kFar, 0.004).plan_verdict == PlanVerdict::kUsed);
  b->read_ok = false;
  hold.start_time_us = b->now;
  b->monitor->accept_plan(hold, b->now + kCycle);  // received after the last good state
  const CycleResult& r = b->run_with_human(kFar, 0.004);
  CHECK(r.rollout_source == RolloutSource::kPlan);
  CHECK(r.plan_verdict == PlanVerdict::kUsed);
}

TEST(SafetyMonitor, StopsOnALinkErrorBeforeAnyGoodStateWasRead) {
  b->config.max_consecutive_link_errors = 3;
  b->make();
  b->read_ok = false;
  b->human(kFar);
  const CycleResult& r = b->step();
  CHECK(r.mode == SafetyMode::kStop);
  CHECK(r.reasons & protocol::kReasonFieldbus);
  CHECK_FALSE(r.separation_computed);
}

TEST(SafetyMonitor, FaultsWhenTheControllerStopsItselfToDrivesOffAndForwardsTheReset) {
  b->run_with_human(kFar, 1.0);
  b->robot.stop = StopState::kStop1Off;  // its heartbeat watchdog tripped
  const CycleResult& r = b->run_with_human(kFar, 0.004);
  CHECK(r.mode == SafetyMode::kFault);
  CHECK(r.fault_flags & protocol::kReasonControllerStopped);
  CHECK(b->run_with_human(kFar, 0.1).mode == SafetyMode::kFault);  // latched
  b->reset = true;
  const CycleResult& after = b->run_with_human(kFar, 0.004);
  CHECK_TRUE(after.command.reset_request);
  LONGS_EQUAL(0, after.fault_flags);
  b->reset = false;
  b->run_with_human(kFar, 0.1);  // the controller acknowledges within the grace
  b->robot.stop = StopState::kNone;
  b->start = true;
  CHECK(b->run_with_human(kFar, 1.0).mode == SafetyMode::kRun);
}

TEST(SafetyMonitor, FaultsAgainWhenTheControllerStaysOffAfterTheReset) {
  b->run_with_human(kFar, 1.0);
  b->robot.stop = StopState::kStop1Off;
  b->run_with_human(kFar, 0.004);
  b->reset = true;
  b->run_with_human(kFar, 0.004);
  b->reset = false;
  CHECK(b->run_with_human(kFar, 0.1).mode != SafetyMode::kFault);  // within the grace
  const CycleResult& r = b->run_with_human(kFar, 0.2);
  CHECK(r.mode == SafetyMode::kFault);
  CHECK(r.fault_flags & protocol::kReasonControllerStopped);
}

TEST(SafetyMonitor, DoesNotBlameTheControllerForTheStop1ItWasCommanded) {
  b->run_with_human(kFar, 1.0);
  b->read_ok = false;
  CHECK(b->run_with_human(kFar, 0.004).mode == SafetyMode::kFault);  // stop 1 commanded
  b->read_ok = true;
  b->robot.stop = StopState::kStop1Off;
  const CycleResult& r = b->run_with_human(kFar, 0.1);
  CHECK(r.mode == SafetyMode::kFault);
  CHECK_FALSE(r.fault_flags & protocol::kReasonControllerStopped);
}

TEST(SafetyMonitor, ChecksTheStateReadAfterAFailedWriteForPlausibility) {
  b->config.max_consecutive_link_errors = 3;
  b->make();
  b->run_with_human(kFar, 1.0);
  b->write_ok = false;
  b->robot.q[0] = std::numeric_limits<double>::quiet_NaN();
  const CycleResult& r = b->run_with_human(kFar, 0.004);
  CHECK(r.mode == SafetyMode::kFault);
  CHECK(r.fault_flags & protocol::kReasonRobotState);
}

TEST(SafetyMonitor, AnUnsureTrackerStopsTheRobotForAPersonWhomTheFloorWouldLetItPass) {
  b->run_with_human(kFar, 1.0);
  const double x = at_clearance(0.04);  // clear by 4 cm at the 5 cm floor
  b->run_with_human(x, 0.6);            // the step there ends the hold time again
  for (int i = 0; i < 10; ++i) {
    b->human(x);
    const CycleResult& r = b->step();
    CHECK_TEXT(r.mode == SafetyMode::kRun,
               ("clearance " + std::to_string(r.separation.min_gap_m - r.separation.required_m) +
                " reasons " + std::to_string(r.reasons))
                   .c_str());
  }
  b->human(x, 120);  // 7 cm more than the floor
  const CycleResult& r = b->step();
  CHECK(r.mode == SafetyMode::kStop);
  CHECK(r.reasons & protocol::kReasonSeparation);
}
