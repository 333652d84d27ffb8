// The jobs of a transfer run through kuka_sim's controller model (faster than real time) and the
// simulated robot follows the timed path.
#include <cmath>
#include <cstdio>
#include <vector>

#include "hybridcell/motion/robot_plan_window.hpp"
#include "hybridcell/safety/rollout.hpp"
#include "hybridcell/sim/controller_model.hpp"
#include "motion_fixture.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using motion::JointArray;

TEST_GROUP(ControllerTracking) {
  test::MotionCell c;
};

// Tolerances: the controller ramps its path speed up over accel_time_s (0.25 s) at the start of
// every job and caps it before each job's last point, so the robot lags the path's clock by up to
// ~0.15 s per job; in space it stays on the path (joint-space deviation from the nearest path
// point, set by the 40 ms job waypoints against the 10 ms path samples).
TEST(ControllerTracking, TheRobotFollowsTheTimedPathAndEndsWhereItEnds) {
  motion::MotionConfig config;
  motion::MotionPlanner planner(c.robot, *c.scene, config);
  motion::TransferPlan plan;
  const motion::MotionResult r =
      planner.plan_transfer(c.request("MAIN FAN", {"FRONT SHROUD SAFETY"}), &plan);
  CHECK_TEXT(r.ok(), r.reason.c_str());

  sim::ControllerModel ctl(c.robot, sim::ControllerConfig{});
  ctl.set_joints(c.layout.home_q_rad);
  for (const hw::MotionJob& job : plan.jobs) {
    const hw::MotionStatus st = ctl.submit(job);
    CHECK_TEXT(st.state == hw::JobState::kQueued, st.message.c_str());
  }
  safety::StopCommand cmd;  // RUN: both stops released, full override
  cmd.safety_stop_1 = false;
  cmd.safety_stop_2 = false;
  cmd.override_pct = 100;
  double t = 0, progress = 0, worst = 0;
  bool gripper_closed_seen = false;
  // The host's side: a RobotPlan window cut at the measured progress every 50 ms (well inside safety_mcu's
  // plan_max_age_s); safety_mcu's side: the real roll-out, which uses the plan only while it
  // matches the measured state.
  safety::PlanInput plan_in;
  int moving_cycles = 0, plan_cycles = 0;
  std::vector<double> recent;  // progress of the last 5 cycles, for the rate
  std::size_t done = 0;
  const double limit = plan.path.duration_s() + 5 * 0.3 + 1.0;
  while (done < plan.jobs.size() && t < limit) {
    t += 0.004;
    ++cmd.heartbeat;
    ctl.on_command(cmd, t);
    ctl.step(t);
    for (const hw::MotionStatus& ev : ctl.take_events()) {
      if (ev.state == hw::JobState::kDone) ++done;
      CHECK_TEXT(ev.state != hw::JobState::kAborted && ev.state != hw::JobState::kRejected,
                 ev.message.c_str());
    }
    const safety::RobotState state = ctl.report().robot;
    const JointArray q = state.q;
    double d = 0;
    progress = motion::progress_from_q(plan.path, q, progress, 0.05, 0.5, &d);
    worst = std::max(worst, d);
    const auto now_us = static_cast<std::uint64_t>(t * 1e6);
    recent.push_back(progress);
    if (recent.size() > 6) recent.erase(recent.begin());
    if (!plan_in.present || now_us - plan_in.received_us >= 50'000) {
      motion::PlanWindowConfig wc;  // rate measured over the last 20 ms: ramps and overrides
      if (recent.size() == 6) wc.path_rate = (recent.back() - recent.front()) / 0.02;
      plan_in.present = motion::robot_plan_window(plan.path, progress, now_us, 1, wc, &plan_in.plan);
      plan_in.received_us = now_us;
    }
    double speed = 0;
    for (std::size_t j = 0; j < 6; ++j) speed = std::max(speed, std::abs(state.qd[j]));
    if (speed > 0.05) {
      safety::Rollout ro;
      safety::compute_rollout(c.robot, safety::RolloutConfig{}, state, plan_in, now_us, &ro);
      ++moving_cycles;
      if (ro.source == safety::RolloutSource::kPlan) ++plan_cycles;
    }
    if (ctl.job_status().gripper_closed) gripper_closed_seen = true;
  }
  LONGS_EQUAL(plan.jobs.size(), done);
  CHECK(t <= plan.path.duration_s() + 5 * 0.3);
  CHECK(t >= plan.path.duration_s());
  CHECK_TEXT(worst < 5e-3, std::to_string(worst).c_str());
  // Most of the motion is covered by the plan (the rest falls back to the worst case: safe;
  // it is where a job starts from rest and the measured rate still lags the controller).
  const double plan_share = static_cast<double>(plan_cycles) / std::max(moving_cycles, 1);
  std::printf("\n  tracking: worst %.4f rad off the path, %.2f s for a %.2f s path, plan used in %.0f %% "
              "of %d moving cycles\n", worst, t, plan.path.duration_s(), 100 * plan_share, moving_cycles);
  CHECK_TEXT(moving_cycles > 100 && plan_share > 0.9, std::to_string(plan_share).c_str());
  CHECK(gripper_closed_seen);                  // closed after the pick ...
  CHECK_FALSE(ctl.job_status().gripper_closed);  // ... and open after the place
  const JointArray end = ctl.report().robot.q;
  for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(plan.path.q.back()[j], end[j], 1e-6);
}

TEST(ControllerTracking, EachJobEndsAtItsPhasePosture) {
  motion::MotionPlanner planner(c.robot, *c.scene, {});
  motion::TransferPlan plan;
  CHECK(planner.plan_transfer(c.request("MAIN FAN", {"FRONT SHROUD SAFETY"}), &plan).ok());
  for (std::size_t k = 0; k < plan.jobs.size(); ++k) {
    JointArray q{};
    CHECK(plan.path.sample(plan.job_end_s[k], &q));
    const hw::Waypoint& last = plan.jobs[k].points.back();
    for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(q[j], last.q[j], 1e-9);
    // The XML channel carries it unchanged (6 decimals of rad).
    hw::MotionJob back;
    hw::MotionStatus st;
    hw::FaultRequest fr;
    std::string err;
    CHECK(hw::parse_message(hw::encode_job(plan.jobs[k]), &back, &st, &fr, &err) == hw::MessageKind::kJob);
    LONGS_EQUAL(plan.jobs[k].points.size(), back.points.size());
  }
}
