// kuka_sim's controller behaviour faults (issue 19 §3), faster than real time: a controller
// that ignores stop 2, acknowledges a stop without braking, brakes too slowly, reports qd = 0
// while moving, or freezes its reported state while its heartbeat counts; and that without a
// fault (or once it is cleared or over) the controller brakes and reports as before.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hybridcell/sim/controller_model.hpp"
#include "hybridcell/sim/kuka_sim.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using safety::StopState;
using sim::BehaviourFault;

namespace {

constexpr double kCycle = 0.004;

safety::RobotModel robot() {
  safety::RobotModel m;
  std::string error;
  if (!safety::load_robot_model(HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot", &m, &error)) {
    FAIL(error.c_str());
  }
  return m;
}

safety::StopCommand command(std::uint16_t hb, bool stop1, bool stop2, std::uint8_t ov) {
  safety::StopCommand c;
  c.safety_stop_1 = stop1;
  c.safety_stop_2 = stop2;
  c.override_pct = ov;
  c.heartbeat = hb;
  return c;
}

// A1 from -2.9 to 2.9 rad at half speed: far enough that no stop here reaches the waypoint.
hw::MotionJob long_job() {
  hw::MotionJob j;
  j.id = 1;
  j.joint_count = 6;
  hw::Waypoint w;
  w.q = {2.9, -1.0, 1.0, 0, 0.5, 0, 0};
  w.speed = 0.5;
  j.points.push_back(w);
  return j;
}

struct Run {
  explicit Run(const sim::ControllerConfig& c = sim::ControllerConfig{}) : m(robot(), c) {
    m.set_joints({-2.9, 0, 0, 0, 0, 0, 0});
  }
  sim::ControllerModel m;
  double t = 0;
  std::uint16_t hb = 0;
  // Steps `n` controller cycles, commanding (stop1, stop2) with a live heartbeat.
  void cycles(int n, bool stop1, bool stop2, std::uint8_t ov = 100) {
    for (int i = 0; i < n; ++i) {
      t += kCycle;
      m.on_command(command(++hb, stop1, stop2, ov), t);
      m.step(t);
    }
  }
  // Starts the long job and runs it 0.4 s: past the override ramp, at constant path speed.
  void moving(std::uint8_t ov = 100) {
    CHECK(m.submit(long_job()).state == hw::JobState::kQueued);
    cycles(100, false, false, ov);
    CHECK_TRUE(std::abs(m.report().robot.qd[0]) > 0.5);
  }
  void fault(BehaviourFault f, double duration_s = 0.0) { m.set_behaviour_fault(f, t, duration_s); }
  // Cycles with stop 2 requested until the stop holds (at most 3 s); the time it took.
  double brake_to_hold() {
    const double t0 = t;
    while (m.stop_state() != StopState::kStop2Holding && t - t0 < 3.0) cycles(1, false, true);
    return t - t0;
  }
};

}  // namespace

TEST_GROUP(ControllerBehaviourFaults) { Run r; };

TEST(ControllerBehaviourFaults, WithoutAFaultTheReportIsTheTruthAndStop2BrakesInItsTime) {
  r.moving();
  const double expected = r.m.path_braking_time_s(2);
  const double t0 = r.t;
  while (r.m.stop_state() != StopState::kStop2Holding && r.t - t0 < 3.0) {
    r.cycles(1, false, true);
    const hw::ControllerReport shown = r.m.report();
    const hw::ControllerReport truth = r.m.true_report();
    DOUBLES_EQUAL(truth.robot.q[0], shown.robot.q[0], 0.0);
    DOUBLES_EQUAL(truth.robot.qd[0], shown.robot.qd[0], 0.0);
  }
  CHECK(r.m.behaviour_fault() == BehaviourFault::kNone);
  DOUBLES_EQUAL(expected, r.t - t0, kCycle);
}

TEST(ControllerBehaviourFaults, IgnoringStop2KeepsMovingAtTheOverrideAndReportsNoStop) {
  r.moving(50);
  const hw::ControllerReport before = r.m.report();
  r.fault(BehaviourFault::kIgnoreStop2);
  r.cycles(50, false, true, 50);
  const hw::ControllerReport after = r.m.report();
  CHECK(after.robot.stop == StopState::kNone);
  CHECK(after.robot.program == safety::ProgramState::kRunning);
  DOUBLES_EQUAL(before.robot.qd[0], after.robot.qd[0], 1e-9);
  DOUBLES_EQUAL(50 * kCycle * before.robot.qd[0], after.robot.q[0] - before.robot.q[0], 1e-6);
  LONGS_EQUAL(r.hb, after.command_echo);
}

TEST(ControllerBehaviourFaults, ClearingIgnoreStop2BrakesOnTheStillRequestedStop2) {
  r.moving();
  r.fault(BehaviourFault::kIgnoreStop2);
  r.cycles(20, false, true);
  CHECK(r.m.stop_state() == StopState::kNone);
  const double expected = r.m.path_braking_time_s(2);
  r.fault(BehaviourFault::kNone);
  DOUBLES_EQUAL(expected, r.brake_to_hold(), kCycle);
}

TEST(ControllerBehaviourFaults, IgnoringStop2StillBrakesOnStop1) {
  r.moving();
  r.fault(BehaviourFault::kIgnoreStop2);
  r.cycles(1, true, true);
  CHECK(r.m.report().robot.stop == StopState::kStop1Braking);
}

TEST(ControllerBehaviourFaults, NoBrakeAcknowledgesStop2ButKeepsThePathSpeed) {
  r.moving();
  const hw::ControllerReport before = r.m.report();
  const double lambda = r.m.lambda();
  r.fault(BehaviourFault::kNoBrake);
  r.cycles(100, false, true);
  const hw::ControllerReport after = r.m.report();
  CHECK(after.robot.stop == StopState::kStop2Ramping);
  DOUBLES_EQUAL(lambda, r.m.lambda(), 0.0);
  DOUBLES_EQUAL(before.robot.qd[0], after.robot.qd[0], 1e-9);
  LONGS_EQUAL(r.hb, after.command_echo);
}

TEST(ControllerBehaviourFaults, NoBrakeAcknowledgesStop1AndKeepsTheDrivesOn) {
  r.moving();
  const double qd = r.m.report().robot.qd[0];
  r.fault(BehaviourFault::kNoBrake);
  r.cycles(100, true, true);
  CHECK(r.m.report().robot.stop == StopState::kStop1Braking);
  CHECK_TRUE(r.m.drives_on());
  DOUBLES_EQUAL(qd, r.m.report().robot.qd[0], 1e-9);
}

TEST(ControllerBehaviourFaults, ClearingNoBrakeFinishesTheStopInTheNormalBrakingTime) {
  r.moving();
  r.fault(BehaviourFault::kNoBrake);
  r.cycles(20, false, true);
  const double expected = r.m.path_braking_time_s(2);
  r.fault(BehaviourFault::kNone);
  DOUBLES_EQUAL(expected, r.brake_to_hold(), kCycle);
}

TEST(ControllerBehaviourFaults, SlowBrakeTakesThreeTimesTheBrakingTimeAlongThePath) {
  Run normal;
  normal.moving();
  const double t_normal = normal.brake_to_hold();
  r.moving();
  r.fault(BehaviourFault::kSlowBrake);
  r.cycles(1, false, true);
  CHECK(r.m.report().robot.stop == StopState::kStop2Ramping);
  const double t_slow = kCycle + r.brake_to_hold();
  DOUBLES_EQUAL(3.0 * t_normal, t_slow, 2 * kCycle);
  CHECK(r.m.job_status().state == hw::JobState::kRunning);  // stopped short of the waypoint
  // Along the path: A1 and A2 kept their ratio of progress from the start posture.
  const hw::JointArray q = r.m.report().robot.q;
  DOUBLES_EQUAL((q[0] + 2.9) / 5.8, q[1] / -1.0, 1e-9);
}

TEST(ControllerBehaviourFaults, SlowBrakeTakesTheConfiguredFactor) {
  sim::ControllerConfig c;
  c.slow_brake_factor = 2.0;
  Run slow(c);
  Run normal;
  normal.moving();
  const double t_normal = normal.brake_to_hold();
  slow.moving();
  slow.fault(BehaviourFault::kSlowBrake);
  DOUBLES_EQUAL(2.0 * t_normal, slow.brake_to_hold(), 2 * kCycle);
}

TEST(ControllerBehaviourFaults, RejectsASlowBrakeFactorBelowOne) {
  sim::ControllerConfig c;
  c.slow_brake_factor = 0.5;
  CHECK_THROWS(std::invalid_argument, sim::ControllerModel(robot(), c));
}

TEST(ControllerBehaviourFaults, QdZeroReportsStandingJointsWhileQKeepsMoving) {
  r.moving();
  r.fault(BehaviourFault::kQdZero);
  const double q0 = r.m.report().robot.q[0];
  r.cycles(10, false, false);
  const hw::ControllerReport shown = r.m.report();
  for (std::size_t j = 0; j < shown.robot.joint_count; ++j) {
    DOUBLES_EQUAL(0.0, shown.robot.qd[j], 0.0);
  }
  CHECK_TRUE(shown.robot.q[0] > q0 + 0.05);
  CHECK_TRUE(r.m.true_report().robot.qd[0] > 0.5);
  r.fault(BehaviourFault::kNone);
  DOUBLES_EQUAL(r.m.true_report().robot.qd[0], r.m.report().robot.qd[0], 0.0);
}

TEST(ControllerBehaviourFaults, FreezeStateHoldsQAndQdWhileHeartbeatAndEchoCount) {
  r.moving();
  r.fault(BehaviourFault::kFreezeState);
  const hw::ControllerReport frozen = r.m.report();
  r.cycles(20, false, false);
  const hw::ControllerReport shown = r.m.report();
  DOUBLES_EQUAL(frozen.robot.q[0], shown.robot.q[0], 0.0);
  DOUBLES_EQUAL(frozen.robot.qd[0], shown.robot.qd[0], 0.0);
  LONGS_EQUAL(static_cast<std::uint16_t>(frozen.robot.controller_heartbeat + 20),
              shown.robot.controller_heartbeat);
  LONGS_EQUAL(r.hb, shown.command_echo);
  CHECK_TRUE(r.m.true_report().robot.q[0] > frozen.robot.q[0] + 0.1);
}

TEST(ControllerBehaviourFaults, AFrozenStateStillBrakesWhenAsked) {
  r.moving();
  r.fault(BehaviourFault::kFreezeState);
  const hw::ControllerReport frozen = r.m.report();
  r.brake_to_hold();
  const hw::ControllerReport shown = r.m.report();
  CHECK(shown.robot.stop == StopState::kStop2Holding);
  DOUBLES_EQUAL(frozen.robot.qd[0], shown.robot.qd[0], 0.0);
  DOUBLES_EQUAL(0.0, r.m.true_report().robot.qd[0], 0.0);
  r.fault(BehaviourFault::kNone);
  DOUBLES_EQUAL(r.m.true_report().robot.q[0], r.m.report().robot.q[0], 0.0);
}

TEST(ControllerBehaviourFaults, AFaultWithADurationEndsByItself) {
  r.moving();
  r.fault(BehaviourFault::kQdZero, 0.1);
  r.cycles(20, false, false);  // 80 ms
  DOUBLES_EQUAL(0.0, r.m.report().robot.qd[0], 0.0);
  r.cycles(10, false, false);  // 120 ms
  CHECK(r.m.behaviour_fault() == BehaviourFault::kNone);
  CHECK_TRUE(r.m.report().robot.qd[0] > 0.5);
}

TEST(ControllerBehaviourFaults, AFaultWithoutADurationLastsUntilCleared) {
  r.fault(BehaviourFault::kNoBrake);
  r.cycles(2500, false, false);  // 10 s
  CHECK(r.m.behaviour_fault() == BehaviourFault::kNoBrake);
  r.fault(BehaviourFault::kNone);
  CHECK(r.m.behaviour_fault() == BehaviourFault::kNone);
}

TEST(ControllerBehaviourFaults, EveryBehaviourFaultNameParsesAndPrintsBack) {
  for (const char* name :
       {"ignore_stop2", "no_brake", "slow_brake", "qd_zero", "freeze_state", "ignore_override"}) {
    sim::Fault f = sim::Fault::kNone;
    CHECK_TRUE(sim::parse_fault(name, &f));
    STRCMP_EQUAL(name, sim::to_string(f));
  }
}

// The override (issue 21): a lowered override ramps the path speed down at the configured rate,
// as a KR C4 ramps $OV_PRO; ignore_override keeps the full speed whatever it is.
TEST(ControllerBehaviourFaults, ALoweredOverrideRampsThePathSpeedDownAtTheConfiguredRate) {
  for (const double ramp_s : {0.25, 0.5}) {
    sim::ControllerConfig c;
    c.override_ramp_s = ramp_s;
    Run run(c);
    run.moving(100);
    const double full = run.m.report().robot.qd[0];
    DOUBLES_EQUAL(1.0, run.m.lambda(), 1e-9);
    // 100 % -> 30 %: lambda falls by 1 / ramp_s per second, so the 0.7 take 0.7 x ramp_s.
    const double t0 = run.t;
    double last = run.m.lambda();
    while (run.m.lambda() > 0.3 + 1e-9 && run.t - t0 < 2.0) {
      run.cycles(1, false, false, 30);
      if (run.m.lambda() > 0.3 + 1e-9) DOUBLES_EQUAL(kCycle / ramp_s, last - run.m.lambda(), 1e-9);
      last = run.m.lambda();
    }
    DOUBLES_EQUAL(0.7 * ramp_s, run.t - t0, kCycle);
    run.cycles(10, false, false, 30);
    DOUBLES_EQUAL(0.3 * full, run.m.report().robot.qd[0], 1e-6);
  }
}

TEST(ControllerBehaviourFaults, IgnoringTheOverrideKeepsTheFullSpeedButStillBrakesOnAStop) {
  r.moving(100);
  const double full = r.m.report().robot.qd[0];
  r.fault(BehaviourFault::kIgnoreOverride);
  r.cycles(100, false, false, 20);  // 0.4 s at 20 %: more than the whole ramp
  DOUBLES_EQUAL(full, r.m.report().robot.qd[0], 1e-9);
  LONGS_EQUAL(20, r.m.report().robot.override_pct);  // it reports the override it got
  CHECK(r.m.report().robot.stop == StopState::kNone);
  const double expected = r.m.path_braking_time_s(2);
  DOUBLES_EQUAL(expected, r.brake_to_hold(), kCycle);
}

TEST(ControllerBehaviourFaults, AnOverrideRampTimeOfZeroIsRejected) {
  sim::ControllerConfig c;
  c.override_ramp_s = 0.0;
  CHECK_THROWS(std::invalid_argument, sim::ControllerModel(robot(), c));
}

// The hardwired safe stop (X11 on a KR C4): safety_mcu's separate output when the fieldbus
// stop was not obeyed. It must stop the arm whatever the controller's software does.
TEST(ControllerBehaviourFaults, AnOpenSafeStopInputStopsTheArmEvenWhenTheControllerDoesNotBrake) {
  r.moving();
  r.fault(BehaviourFault::kNoBrake);
  r.m.set_safe_stop_input(true);
  r.cycles(1, false, true);
  CHECK(r.m.stop_state() == StopState::kStop0);
  CHECK_FALSE(r.m.drives_on());
  const double limit = r.m.braking_time_s(1) + 2 * kCycle;
  double t = 0;
  while (std::abs(r.m.true_report().robot.qd[0]) > 1e-6 && t < 3.0) {
    r.cycles(1, false, true);
    t += kCycle;
  }
  CHECK_TRUE(t <= limit);
}

TEST(ControllerBehaviourFaults, TheSafeStopStaysLatchedUntilTheInputClosesAndAResetArrives) {
  r.m.set_safe_stop_input(true);
  r.cycles(5, true, true);
  r.m.set_safe_stop_input(false);
  r.cycles(5, true, true);
  CHECK(r.m.stop_state() == StopState::kStop0);  // closed, but no reset yet
  safety::StopCommand reset = command(++r.hb, false, true, 0);
  reset.reset_request = true;
  r.t += kCycle;
  r.m.on_command(reset, r.t);
  r.m.step(r.t);
  CHECK_TRUE(r.m.drives_on());
  CHECK(r.m.stop_state() == StopState::kStop2Holding);
}
