// The jobs of a transfer run through kuka_sim's controller model (faster than real time) and the
// simulated robot follows the timed path.
#include <cmath>
#include <cstdio>
#include <vector>

#include "hybridcell/motion/plan_tracker.hpp"
#include "hybridcell/safety/rollout.hpp"
#include "hybridcell/sim/controller_model.hpp"
#include "motion_fixture.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using motion::JointArray;

TEST_GROUP(ControllerTracking) { test::MotionCell c; };

// Tolerances: the controller ramps its path speed up over accel_time_s (0.25 s) at the start of
// every job and caps it before each job's last point, so the robot lags the path's clock by up to
// ~0.15 s per job; in space it stays on the path (joint-space deviation from the nearest path
// point, set by the 40 ms job waypoints against the 10 ms path samples).
namespace {

struct RunResult {
  std::size_t done = 0;
  double t = 0, worst = 0, plan_share = 0;
  int moving_cycles = 0;
  bool gripper_closed_seen = false, tracker_done = false;
  JointArray end{};
  double lowest_lambda_in_stop = 1.0;
};

// Runs the transfer's jobs through the controller model at 4 ms cycles, with safety_mcu's
// STOP 2 requested during [stop_from_s, stop_to_s). The host's side: PlanTracker cuts a
// RobotPlan window at the measured progress and rate every 50 ms (well inside safety_mcu's
// plan_max_age_s); safety_mcu's side: the real roll-out, which uses the plan only while it
// matches the measured state.
RunResult run_jobs(test::MotionCell& c, const motion::TransferPlan& plan, double stop_from_s,
                   double stop_to_s) {
  RunResult out;
  sim::ControllerModel ctl(c.robot, sim::ControllerConfig{});
  ctl.set_joints(c.layout.home_q_rad);
  for (const hw::MotionJob& job : plan.jobs) {
    const hw::MotionStatus st = ctl.submit(job);
    CHECK_TEXT(st.state == hw::JobState::kQueued, st.message.c_str());
  }
  safety::StopCommand cmd;  // RUN: both stops released, full override
  cmd.safety_stop_1 = false;
  cmd.override_pct = 100;
  safety::PlanInput plan_in;
  motion::PlanTracker tracker;
  tracker.reset(&plan.path);
  int plan_cycles = 0;
  const double limit = plan.path.duration_s() + 5 * 0.3 + (stop_to_s - stop_from_s) + 2.0;
  while (out.done < plan.jobs.size() && out.t < limit) {
    out.t += 0.004;
    ++cmd.heartbeat;
    cmd.safety_stop_2 = out.t >= stop_from_s && out.t < stop_to_s;
    ctl.on_command(cmd, out.t);
    ctl.step(out.t);
    if (out.t > stop_from_s + 0.5 && cmd.safety_stop_2) {
      out.lowest_lambda_in_stop = std::min(out.lowest_lambda_in_stop, ctl.lambda());
    }
    for (const hw::MotionStatus& ev : ctl.take_events()) {
      if (ev.state == hw::JobState::kDone) ++out.done;
      CHECK_TEXT(ev.state != hw::JobState::kAborted && ev.state != hw::JobState::kRejected,
                 ev.message.c_str());
    }
    const safety::RobotState state = ctl.report().robot;
    const auto now_us = static_cast<std::uint64_t>(out.t * 1e6);
    tracker.update(state.q, now_us);
    out.worst = std::max(out.worst, tracker.distance_rad());
    if (!plan_in.present || now_us - plan_in.received_us >= 50'000) {
      plan_in.present = tracker.window(now_us, 1, &plan_in.plan);
      plan_in.received_us = now_us;
    }
    double speed = 0;
    for (std::size_t j = 0; j < 6; ++j) speed = std::max(speed, std::abs(state.qd[j]));
    if (speed > 0.05) {
      safety::Rollout ro;
      safety::compute_rollout(c.robot, safety::RolloutConfig{}, state, plan_in, now_us, &ro);
      ++out.moving_cycles;
      if (ro.source == safety::RolloutSource::kPlan) ++plan_cycles;
    }
    if (ctl.job_status().gripper_closed) out.gripper_closed_seen = true;
  }
  out.plan_share = static_cast<double>(plan_cycles) / std::max(out.moving_cycles, 1);
  out.tracker_done = tracker.done();
  out.end = ctl.report().robot.q;
  CHECK_FALSE(ctl.job_status().gripper_closed);  // open after the place
  return out;
}

motion::TransferPlan main_fan(test::MotionCell& c) {
  motion::MotionPlanner planner(c.robot, *c.scene, motion::MotionConfig{});
  motion::TransferPlan plan;
  const motion::MotionResult r =
      planner.plan_transfer(c.request("MAIN FAN", {"FRONT SHROUD SAFETY"}), &plan);
  CHECK_TEXT(r.ok(), r.reason.c_str());
  return plan;
}

}  // namespace

TEST(ControllerTracking, TheRobotFollowsTheTimedPathAndEndsWhereItEnds) {
  const motion::TransferPlan plan = main_fan(c);
  const RunResult r = run_jobs(c, plan, 1e9, 1e9);
  std::printf(
      "\n  tracking: worst %.4f rad off the path, %.2f s for a %.2f s path, plan used in %.0f %% "
      "of %d moving cycles\n",
      r.worst, r.t, plan.path.duration_s(), 100 * r.plan_share, r.moving_cycles);
  LONGS_EQUAL(plan.jobs.size(), r.done);
  CHECK(r.tracker_done);
  CHECK(r.t <= plan.path.duration_s() + 5 * 0.3);
  CHECK(r.t >= plan.path.duration_s());
  CHECK_TEXT(r.worst < 5e-3, std::to_string(r.worst).c_str());
  // Most of the motion is covered by the plan (the rest falls back to the worst case: safe;
  // it is where a job starts from rest and the measured rate still lags the controller).
  CHECK_TEXT(r.moving_cycles > 100 && r.plan_share > 0.9, std::to_string(r.plan_share).c_str());
  CHECK(r.gripper_closed_seen);
  for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(plan.path.q.back()[j], r.end[j], 1e-6);
}

TEST(ControllerTracking, AStopMidTransferBrakesOnThePathAndTheTransferResumes) {
  const motion::TransferPlan plan = main_fan(c);
  const RunResult r = run_jobs(c, plan, 2.0, 3.0);  // during the transfer move (job 3)
  LONGS_EQUAL(plan.jobs.size(), r.done);
  DOUBLES_EQUAL(0.0, r.lowest_lambda_in_stop, 1e-12);           // at rest while the stop holds
  CHECK(r.t >= plan.path.duration_s() + 1.0);                   // the stop cost at least its length
  CHECK_TEXT(r.worst < 5e-3, std::to_string(r.worst).c_str());  // braked along the path
  CHECK(r.tracker_done);
  for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(plan.path.q.back()[j], r.end[j], 1e-6);
}

TEST(ControllerTracking, EachJobEndsAtItsPhasePosture) {
  const motion::TransferPlan plan = main_fan(c);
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
    CHECK(hw::parse_message(hw::encode_job(plan.jobs[k]), &back, &st, &fr, &err) ==
          hw::MessageKind::kJob);
    LONGS_EQUAL(plan.jobs[k].points.size(), back.points.size());
  }
}

namespace {

// The host's belief in the sequence of the fresh-clone CI run of 2026-12-25: the jobs go out
// 40 ms before safety_mcu's STOP 2 reaches the controller, which therefore never starts them,
// and the host, seeing RUN a while longer, ramps its rate model up; no job status comes (none
// is running). Returns safety_mcu's verdict on the host's windows over 2 s of the hold: the
// number of cycles at which its plan check refused them.
int refused_windows_for_an_unstarted_transfer(test::MotionCell& c, const motion::TransferPlan& plan,
                                              bool limit_to_started_jobs) {
  sim::ControllerModel ctl(c.robot, sim::ControllerConfig{});
  ctl.set_joints(c.layout.home_q_rad);
  safety::StopCommand cmd;
  cmd.safety_stop_1 = false;
  cmd.override_pct = 100;
  cmd.safety_stop_2 = true;  // the STOP that is already on its way
  double t = 0.0;
  ctl.on_command(cmd, t);
  ctl.step(t);
  for (std::size_t k = 0; k < 2; ++k) {  // the pick stretch
    const hw::MotionStatus st = ctl.submit(plan.jobs[k]);
    CHECK_TEXT(st.state == hw::JobState::kQueued, st.message.c_str());
  }
  const double sent_end_s = plan.job_end_s[1];
  double started_end_s = 0.0;  // no job reported running
  double progress = 0.0, rate = 0.0;
  double host_clock = 0.0;
  int refused = 0;
  safety::PlanInput plan_in;
  while (t < 2.3) {
    t += 0.004;
    ++cmd.heartbeat;
    ctl.on_command(cmd, t);
    ctl.step(t);
    for (const hw::MotionStatus& ev : ctl.take_events()) {
      if (ev.state == hw::JobState::kRunning)
        started_end_s = plan.job_end_s[ev.job_id - plan.jobs[0].id];
    }
    // The host's loop every 20 ms: RUN as it believes for the first 0.3 s (its first step also
    // counted 0.16 s of planning), then STOP; its model ramps over controller_ramp_s = 0.25 s.
    if (t - host_clock >= 0.02) {
      const double dt = host_clock == 0.0 ? 0.18 : t - host_clock;
      host_clock = t;
      const double target = t < 0.3 ? 1.0 : 0.0;
      rate =
          target > rate ? std::min(target, rate + dt / 0.25) : std::max(target, rate - dt / 0.25);
      const double limit = limit_to_started_jobs ? std::min(sent_end_s, started_end_s) : sent_end_s;
      progress = motion::modelled_progress(progress, rate, dt, limit);
      motion::PlanWindowConfig w;
      w.end_s = sent_end_s;
      const auto now_us = static_cast<std::uint64_t>(t * 1e6);
      plan_in.present = motion::robot_plan_window(plan.path, progress, now_us, 7, w, &plan_in.plan);
      plan_in.received_us = now_us;
    }
    if (t < 0.3) continue;  // judged over the hold
    safety::Rollout ro;
    safety::compute_rollout(c.robot, safety::RolloutConfig{}, ctl.report().robot, plan_in,
                            static_cast<std::uint64_t>(t * 1e6), &ro);
    if (ro.plan_verdict != safety::PlanVerdict::kUsed) ++refused;
  }
  for (std::size_t j = 0; j < 6; ++j)
    DOUBLES_EQUAL(c.layout.home_q_rad[j], ctl.report().robot.q[j], 1e-9);
  return refused;
}

}  // namespace

TEST(ControllerTracking, AHeldControllerThatNeverStartedTheJobsKeepsTheHostsWindowsValid) {
  const motion::TransferPlan plan = main_fan(c);
  const int with_limit = refused_windows_for_an_unstarted_transfer(c, plan, true);
  const int without = refused_windows_for_an_unstarted_transfer(c, plan, false);
  std::printf(
      "\n  unstarted transfer, 2 s held: windows refused in %d of 501 cycles with the limit, "
      "%d without\n",
      with_limit, without);
  LONGS_EQUAL(0, with_limit);
  // The same host without the limit believed the robot under way and safety_mcu refused its
  // windows for the whole hold (the deadlock CI saw): the check above can fail.
  CHECK(without > 400);
}

TEST(ControllerTracking, TheModelledProgressStopsAtItsLimitAndNeverGoesBack) {
  DOUBLES_EQUAL(0.5, motion::modelled_progress(0.4, 1.0, 0.1, 2.0), 1e-12);
  DOUBLES_EQUAL(0.45, motion::modelled_progress(0.4, 1.0, 0.1, 0.45), 1e-12);
  DOUBLES_EQUAL(0.4, motion::modelled_progress(0.4, 1.0, 0.1, 0.0),
                1e-12);  // beyond the limit: held
  DOUBLES_EQUAL(0.4, motion::modelled_progress(0.4, -1.0, 0.1, 2.0), 1e-12);
  DOUBLES_EQUAL(0.4, motion::modelled_progress(0.4, NAN, 0.1, 2.0), 1e-12);
  DOUBLES_EQUAL(0.4, motion::modelled_progress(0.4, 1.0, INFINITY, 2.0), 1e-12);
}
