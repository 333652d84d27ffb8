// kuka_sim's controller model, faster than real time: braking per stop category within the
// robot file's stopping data, release rules, the heartbeat watchdog and override.
#include <algorithm>
#include <cmath>
#include <limits>

#include <stdexcept>

#include "hybridcell/sim/controller_model.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using safety::StopState;

namespace {

safety::RobotModel robot() {
  safety::RobotModel m;
  std::string error;
  if (!safety::load_robot_model(HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot", &m, &error)) {
    FAIL(error.c_str());
  }
  return m;
}

safety::StopCommand command(std::uint16_t hb, bool stop1, bool stop2, std::uint8_t ov = 100,
                            bool reset = false) {
  safety::StopCommand c;
  c.safety_stop_1 = stop1;
  c.safety_stop_2 = stop2;
  c.override_pct = ov;
  c.heartbeat = hb;
  c.reset_request = reset;
  return c;
}

hw::MotionJob far_job() {
  hw::MotionJob j;
  j.id = 1;
  j.joint_count = 6;
  hw::Waypoint w;
  w.q = {2.5, -1.2, 1.2, 0, 0.5, 0, 0};
  w.speed = 1.0;
  j.points.push_back(w);
  return j;
}

struct Run {
  sim::ControllerModel m{robot(), sim::ControllerConfig{}};
  double t = 0;
  std::uint16_t hb = 0;
  // Steps `cycles` controller cycles, commanding (stop1, stop2) with a live heartbeat.
  void cycles(int n, bool stop1, bool stop2, std::uint8_t ov = 100, bool reset = false) {
    for (int i = 0; i < n; ++i) {
      t += 0.004;
      m.on_command(command(++hb, stop1, stop2, ov, reset), t);
      m.step(t);
    }
  }
  double peak_speed_after(int n) {
    double peak = 0;
    for (int i = 0; i < n; ++i) {
      cycles(1, false, false);
      peak = std::max(peak, std::abs(m.report().robot.qd[0]));
    }
    return peak;
  }
};

}  // namespace

TEST_GROUP(ControllerModel) { Run r; };

TEST(ControllerModel, HoldsBeforeTheFirstCommand) {
  CHECK(r.m.submit(far_job()).state == hw::JobState::kQueued);
  for (int i = 0; i < 50; ++i) r.m.step(i * 0.004);
  CHECK(r.m.stop_state() == StopState::kStop2Holding);
  DOUBLES_EQUAL(0.0, r.m.report().robot.q[0], 1e-12);
}

TEST(ControllerModel, StartsInTheConfiguredInitialPosture) {
  sim::ControllerConfig c;
  c.has_initial_q = true;
  c.initial_q_rad = {0.0, -1.5708, 1.5708, 0.0, 1.5708, 0.0};
  sim::ControllerModel m(robot(), c);
  m.step(0.004);
  DOUBLES_EQUAL(-1.5708, m.report().robot.q[1], 1e-12);
  DOUBLES_EQUAL(1.5708, m.report().robot.q[4], 1e-12);
}

TEST(ControllerModel, RefusesAnInitialPostureOutsideTheJointLimits) {
  sim::ControllerConfig c;
  c.has_initial_q = true;
  c.initial_q_rad = {0.0, 2.0, 0.0, 0.0, 0.0, 0.0};  // A2 is limited to +45 deg
  CHECK_THROWS(std::invalid_argument, sim::ControllerModel(robot(), c));
}

TEST(ControllerModel, ReleasedJobReachesFullSpeedAndEndsAtItsWaypoint) {
  CHECK(r.m.submit(far_job()).state == hw::JobState::kQueued);
  const double peak = r.peak_speed_after(100);
  DOUBLES_EQUAL(robot().joints[0].max_speed_rad_s, peak, 0.05);
  r.cycles(400, false, false);
  DOUBLES_EQUAL(2.5, r.m.report().robot.q[0], 1e-9);
  CHECK(r.m.job_status().state == hw::JobState::kDone);
}

TEST(ControllerModel, ACycleOfDenormalLengthOnASlowSegmentReturns) {
  // The smallest positive time step on a segment longer than 2 s: its path time divided by the
  // segment time rounds to 0. The old step loop spun there for ever (kuka_sim froze).
  hw::MotionJob slow = far_job();
  slow.points.front().speed = 0.05;  // 2.5 rad at 5 % of A1's speed: several seconds
  CHECK(r.m.submit(slow).state == hw::JobState::kQueued);
  // Cycles ending exactly at t = 0, so the next step can be 5e-324 s long.
  for (int i = 199; i >= 0; --i) {
    const double t = -0.004 * i;
    r.m.on_command(command(++r.hb, false, false), t);
    r.m.step(t);
  }
  const double q_before = r.m.report().robot.q[0];
  CHECK(q_before > 0.0);
  r.m.step(std::numeric_limits<double>::denorm_min());
  DOUBLES_EQUAL(q_before, r.m.report().robot.q[0], 1e-12);
  CHECK(r.m.job_status().state == hw::JobState::kRunning);
}

TEST(ControllerModel, OverrideScalesTheSpeed) {
  CHECK(r.m.submit(far_job()).state == hw::JobState::kQueued);
  double peak = 0;
  for (int i = 0; i < 100; ++i) {
    r.cycles(1, false, false, 30);
    peak = std::max(peak, std::abs(r.m.report().robot.qd[0]));
  }
  DOUBLES_EQUAL(0.3 * robot().joints[0].max_speed_rad_s, peak, 0.05);
}

TEST(ControllerModel, Stop2RampsDownAlongThePathWithinTheStoppingDataThenHolds) {
  CHECK(r.m.submit(far_job()).state == hw::JobState::kQueued);
  r.peak_speed_after(70);
  const hw::ControllerReport before = r.m.report();
  CHECK_TRUE(before.robot.qd[0] > 6.0);
  const double t0 = r.t;
  while (r.m.stop_state() != StopState::kStop2Holding && r.t - t0 < 2.0) r.cycles(1, false, true);
  const hw::ControllerReport after = r.m.report();
  const safety::RobotModel m = robot();
  CHECK_TRUE(r.t - t0 <= m.stop[2].time_s[0]);
  CHECK_TRUE(after.robot.q[0] - before.robot.q[0] <= m.stop[2].angle_rad[0]);
  // Along the path: the joints kept their ratio of progress.
  const double f0 = after.robot.q[0] / 2.5;
  const double f1 = after.robot.q[1] / -1.2;
  DOUBLES_EQUAL(f0, f1, 1e-9);
  CHECK_TRUE(r.m.drives_on());
  r.cycles(50, false, true);
  DOUBLES_EQUAL(after.robot.q[0], r.m.report().robot.q[0], 1e-12);
}

TEST(ControllerModel, ReleaseAfterStop2ResumesTheJob) {
  CHECK(r.m.submit(far_job()).state == hw::JobState::kQueued);
  r.peak_speed_after(30);
  r.cycles(200, false, true);
  const double held = r.m.report().robot.q[0];
  r.cycles(50, false, false);
  CHECK_TRUE(r.m.report().robot.q[0] > held + 0.05);
}

TEST(ControllerModel, Stop1BrakesThenDropsTheDrives) {
  CHECK(r.m.submit(far_job()).state == hw::JobState::kQueued);
  r.peak_speed_after(70);
  const double t0 = r.t;
  r.cycles(1, true, true);
  CHECK(r.m.stop_state() == StopState::kStop1Braking);
  CHECK_TRUE(r.m.drives_on());
  while (r.m.stop_state() == StopState::kStop1Braking && r.t - t0 < 2.0) r.cycles(1, true, true);
  CHECK(r.m.stop_state() == StopState::kStop1Off);
  CHECK_FALSE(r.m.drives_on());
  CHECK_TRUE(r.t - t0 <= robot().stop[1].time_s[0]);  // A1 is the joint that brakes
}

TEST(ControllerModel, DrivesStayOffAfterStop1UntilAResetEdge) {
  r.cycles(10, true, true);
  r.cycles(200, true, true);
  CHECK(r.m.stop_state() == StopState::kStop1Off);
  r.cycles(50, false, false);
  CHECK(r.m.stop_state() == StopState::kStop1Off);
  r.cycles(1, true, true, 100, true);  // reset while stop 1 is still requested: ignored
  r.cycles(5, false, false);
  CHECK(r.m.stop_state() == StopState::kStop1Off);
  r.cycles(1, false, false, 100, true);
  r.cycles(1, false, false);
  CHECK(r.m.stop_state() == StopState::kNone);
  CHECK_TRUE(r.m.drives_on());
}

TEST(ControllerModel, FrozenHeartbeatTripsTheWatchdogIntoStop1) {
  r.cycles(10, false, false);
  CHECK(r.m.stop_state() == StopState::kNone);
  for (int i = 0; i < 100; ++i) {
    r.t += 0.004;
    r.m.on_command(command(r.hb, false, false), r.t);  // same heartbeat every cycle
    r.m.step(r.t);
  }
  CHECK_TRUE(r.m.watchdog_tripped());
  CHECK(r.m.stop_state() == StopState::kStop1Off);
}

TEST(ControllerModel, TheFirstAcknowledgeAfterAWatchdogTripBringsTheDrivesBack) {
  r.cycles(10, false, false);
  for (int i = 0; i < 100; ++i) {
    r.t += 0.004;
    r.m.on_command(command(r.hb, false, false), r.t);  // frozen heartbeat: watchdog trips
    r.m.step(r.t);
  }
  CHECK(r.m.stop_state() == StopState::kStop1Off);
  r.cycles(5, false, true);  // heartbeat alive again, stop 1 released
  r.cycles(1, false, true, 100, true);
  CHECK_TRUE(r.m.drives_on());
  CHECK_FALSE(r.m.watchdog_tripped());
  r.cycles(5, false, true);
  CHECK(r.m.stop_state() == StopState::kStop2Holding);
}

TEST(ControllerModel, CorruptCommandBlockMeansStop) {
  r.cycles(10, false, false);
  r.t += 0.004;
  r.m.on_bad_command(r.t);
  r.m.step(r.t);
  CHECK(r.m.stop_state() == StopState::kStop2Holding);  // standing: straight to holding
}

TEST(ControllerModel, RejectsAJobWithTheWrongJointCount) {
  hw::MotionJob j = far_job();
  j.joint_count = 7;
  const hw::MotionStatus s = r.m.submit(j);
  CHECK(s.state == hw::JobState::kRejected);
  STRCMP_CONTAINS("joints", s.message.c_str());
}

TEST(ControllerModel, RejectsAnUnusableCycleTime) {
  sim::ControllerConfig c;
  c.cycle_s = 0;
  bool threw = false;
  try {
    sim::ControllerModel bad(robot(), c);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  CHECK_TRUE(threw);
}
