// RobotPlan windows: what safety_mcu receives, through the real protocol codec and the safety
// core's own plan sampling.
#include <array>
#include <cmath>
#include <vector>

#include "hybridcell/motion/plan_tracker.hpp"
#include "hybridcell/motion/robot_plan_window.hpp"
#include "hybridcell/protocol/frame.hpp"
#include "hybridcell/safety/rollout.hpp"

#include "shipped_robot.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using motion::JointArray;

namespace {

safety::RobotModel robot() { return test::shipped_robot(); }

motion::TimedPath path(const safety::RobotModel& m) {
  JointArray a{}, b{}, c{};
  a = {0.0, -1.5708, 1.5708, 0.0, 1.5708, 0.0, 0.0};
  b = {0.8, -1.2, 1.3, 0.4, 1.0, -0.5, 0.0};
  c = {-0.3, -1.0, 1.0, 0.0, 1.2, 0.8, 0.0};
  motion::TimingConfig slow;
  slow.speed_fraction = 0.1;  // a path of several seconds
  motion::TimedPath p;
  CHECK(motion::time_polyline(m, {a, b, c}, slow, &p));
  CHECK(p.duration_s() > 3.0);
  return p;
}

}  // namespace

TEST_GROUP(PlanWindow) {
  safety::RobotModel m = robot();
  motion::TimedPath p = path(m);
  std::uint64_t now_us = 5'000'000'000ull;
};

TEST(PlanWindow, PutsTheRobotsProgressAtNowAndCoversTheHorizon) {
  protocol::RobotPlan plan;
  motion::PlanWindowConfig c;
  CHECK(motion::robot_plan_window(p, 0.7, now_us, 42, c, &plan));
  LONGS_EQUAL(42, plan.plan_id);
  LONGS_EQUAL(6, plan.joint_count);
  LONGS_EQUAL(protocol::kMaxWaypoints, plan.waypoint_count);
  CHECK(plan.start_time_us == now_us - 24'000);  // the lead before the progress
  LONGS_EQUAL(0, plan.waypoints[0].t_offset_us);
  LONGS_EQUAL(1'024'000, plan.waypoints[plan.waypoint_count - 1].t_offset_us);
  JointArray q{};
  CHECK(p.sample(0.7 - 0.024, &q));
  for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(q[j], plan.waypoints[0].q[j], 1e-6);
  for (std::size_t w = 1; w < plan.waypoint_count; ++w) {
    CHECK(plan.waypoints[w].t_offset_us > plan.waypoints[w - 1].t_offset_us);
  }
  // At the path's start there is nothing before: waypoint 0 is the start, at now.
  CHECK(motion::robot_plan_window(p, 0.0, now_us, 43, c, &plan));
  CHECK(plan.start_time_us == now_us);
}

TEST(PlanWindow, ARobotAdvancingAtHalfRateGetsAWindowRunningAtHalfRate) {
  protocol::RobotPlan plan;
  motion::PlanWindowConfig c;
  c.path_rate = 0.5;
  CHECK(motion::robot_plan_window(p, 1.0, now_us, 7, c, &plan));
  CHECK(plan.start_time_us == now_us - 48'000);
  LONGS_EQUAL(1'048'000, plan.waypoints[plan.waypoint_count - 1].t_offset_us);
  safety::JointVector q{}, qd{};
  CHECK(safety::sample_plan(plan, 6, now_us + 200'000, &q, &qd));
  JointArray pq{}, pqd{};
  CHECK(p.sample(1.0 + 0.1, &pq, &pqd));  // 0.2 s at half rate = 0.1 s of path
  for (std::size_t j = 0; j < 6; ++j) {
    DOUBLES_EQUAL(pq[j], q[j], 1e-3);
    DOUBLES_EQUAL(0.5 * pqd[j], qd[j], 0.05);
  }
}

TEST(PlanWindow, SafetyMcuSamplesTheSamePostureAndAVelocityWithinItsTolerance) {
  protocol::RobotPlan plan;
  CHECK(motion::robot_plan_window(p, 0.3, now_us, 1, {}, &plan));
  for (double dt : {0.0, 0.11, 0.5, 0.75}) {
    safety::JointVector q{}, qd{};
    CHECK(safety::sample_plan(plan, 6, now_us + static_cast<std::uint64_t>(dt * 1e6), &q, &qd));
    JointArray pq{}, pqd{};
    CHECK(p.sample(0.3 + dt, &pq, &pqd));
    for (std::size_t j = 0; j < 6; ++j) {
      DOUBLES_EQUAL(pq[j], q[j], 2e-3);   // chords of a 24 ms window spacing
      DOUBLES_EQUAL(pqd[j], qd[j], 0.2);  // safety_mcu's plan_velocity_tolerance_rad_s
    }
  }
}

TEST(PlanWindow, AHeldRobotGetsAWindowThatStartsAtRestAndRampsUpAsTheControllerWould) {
  // Held by a stop (rate 0), released any moment: the controller ramps its path rate from 0
  // to 1 in 0.25 s, so 0.25 s after now the robot is 0.125 s along the path, at full rate.
  motion::PlanWindowConfig c;
  c.path_rate = 0.0;
  c.ramp_per_s = 4.0;
  DOUBLES_EQUAL(0.125, motion::window_path_advance(c, 0.25), 1e-12);
  DOUBLES_EQUAL(0.125 + 0.5, motion::window_path_advance(c, 0.75), 1e-12);
  DOUBLES_EQUAL(0.25, motion::window_wall_time(c, 0.125), 1e-12);
  DOUBLES_EQUAL(0.1, motion::window_wall_time(c, motion::window_path_advance(c, 0.1)), 1e-12);
  protocol::RobotPlan plan;
  CHECK(motion::robot_plan_window(p, 1.0, now_us, 9, c, &plan));
  safety::JointVector q{}, qd{};
  JointArray pq{}, pqd{};
  CHECK(safety::sample_plan(plan, 6, now_us, &q, &qd));
  CHECK(p.sample(1.0, &pq, &pqd));
  for (std::size_t j = 0; j < 6; ++j) {
    DOUBLES_EQUAL(pq[j], q[j], 2e-3);
    DOUBLES_EQUAL(0.0, qd[j], 0.2);  // the held robot's measured velocity is within tolerance
  }
  CHECK(safety::sample_plan(plan, 6, now_us + 500'000, &q, &qd));
  CHECK(p.sample(1.0 + motion::window_path_advance(c, 0.5), &pq, &pqd));
  for (std::size_t j = 0; j < 6; ++j) {
    DOUBLES_EQUAL(pq[j], q[j], 2e-3);
    DOUBLES_EQUAL(pqd[j], qd[j], 0.2);  // at full rate by then
  }
}

TEST(PlanWindow, EncodesAndDecodesThroughTheProtocol) {
  protocol::RobotPlan plan;
  CHECK(motion::robot_plan_window(p, 1.0, now_us, 9, {}, &plan));
  protocol::FrameHeader h;
  h.sequence = 1;
  h.timestamp_us = now_us;
  protocol::Key key;
  key.present = true;
  key.bytes.fill(0x5a);
  std::array<std::uint8_t, protocol::kMaxFrameSize> buf{};
  std::size_t written = 0;
  CHECK(protocol::encode(h, plan, key, buf, &written) == protocol::DecodeStatus::kOk);
  protocol::Frame f;
  CHECK(protocol::decode(std::span<const std::uint8_t>(buf.data(), written), key, &f) ==
        protocol::DecodeStatus::kOk);
  const auto& back = std::get<protocol::RobotPlan>(f.payload);
  LONGS_EQUAL(plan.waypoint_count, back.waypoint_count);
  CHECK(plan.start_time_us == back.start_time_us);
  for (std::size_t w = 0; w < plan.waypoint_count; ++w) {
    LONGS_EQUAL(plan.waypoints[w].t_offset_us, back.waypoints[w].t_offset_us);
    for (std::size_t j = 0; j < 6; ++j)
      DOUBLES_EQUAL(plan.waypoints[w].q[j], back.waypoints[w].q[j], 0.0);
  }
}

TEST(PlanWindow, PastTheEndTheRobotHoldsItsFinalPosture) {
  protocol::RobotPlan plan;
  CHECK(motion::robot_plan_window(p, p.duration_s() + 3.0, now_us, 2, {}, &plan));
  LONGS_EQUAL(2, plan.waypoint_count);  // the final posture now and kFinalHoldS later
  LONGS_EQUAL(0, plan.waypoints[0].t_offset_us);
  LONGS_EQUAL(static_cast<long>(motion::kFinalHoldS * 1e6), plan.waypoints[1].t_offset_us);
  for (std::size_t w = 0; w < 2; ++w) {
    for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(p.q.back()[j], plan.waypoints[w].q[j], 1e-6);
  }
}

TEST(PlanWindow, AWindowThatReachesThePathsEndClosesWithAnExplicitHold) {
  protocol::RobotPlan plan;
  CHECK(motion::robot_plan_window(p, p.duration_s() - 0.3, now_us, 2, {}, &plan));
  const protocol::Waypoint& last = plan.waypoints[plan.waypoint_count - 1];
  const protocol::Waypoint& end = plan.waypoints[plan.waypoint_count - 2];
  LONGS_EQUAL(protocol::kMaxWaypoints, plan.waypoint_count);
  LONGS_EQUAL(static_cast<long>(motion::kFinalHoldS * 1e6), last.t_offset_us - end.t_offset_us);
  for (std::size_t j = 0; j < 6; ++j) {
    DOUBLES_EQUAL(p.q.back()[j], end.q[j], 1e-6);
    DOUBLES_EQUAL(p.q.back()[j], last.q[j], 1e-6);
  }
}

TEST(PlanWindow, AWindowEndsWithAHoldWhereTheControllersLastJobEnds) {
  // Jobs sent up to path time 1.5 s: the controller cannot drive past it, so the window closes
  // there with the explicit hold, and a robot waiting there gets the hold alone.
  protocol::RobotPlan plan;
  motion::PlanWindowConfig c;
  c.end_s = 1.5;
  CHECK(motion::robot_plan_window(p, 1.2, now_us, 5, c, &plan));
  JointArray at_end{};
  CHECK(p.sample(1.5, &at_end));
  const protocol::Waypoint& last = plan.waypoints[plan.waypoint_count - 1];
  const protocol::Waypoint& end = plan.waypoints[plan.waypoint_count - 2];
  LONGS_EQUAL(static_cast<long>(motion::kFinalHoldS * 1e6), last.t_offset_us - end.t_offset_us);
  for (std::size_t j = 0; j < 6; ++j) {
    DOUBLES_EQUAL(at_end[j], end.q[j], 1e-6);
    DOUBLES_EQUAL(at_end[j], last.q[j], 1e-6);
  }
  CHECK(motion::robot_plan_window(p, 1.5, now_us, 5, c, &plan));
  LONGS_EQUAL(2, plan.waypoint_count);
  for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(at_end[j], plan.waypoints[1].q[j], 1e-6);
  // Before any job is sent (end 0) the robot holds the path's start.
  c.end_s = 0.0;
  CHECK(motion::robot_plan_window(p, 0.0, now_us, 5, c, &plan));
  LONGS_EQUAL(2, plan.waypoint_count);
  for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(p.q.front()[j], plan.waypoints[0].q[j], 1e-6);
  // An end past the path's is the path's own.
  c.end_s = p.duration_s() + 10.0;
  CHECK(motion::robot_plan_window(p, p.duration_s() + 3.0, now_us, 5, c, &plan));
  LONGS_EQUAL(2, plan.waypoint_count);
  c.end_s = NAN;
  CHECK_FALSE(motion::robot_plan_window(p, 1.0, now_us, 5, c, &plan));
}

TEST(PlanWindow, AnEmptyPathOrNonFiniteProgressGivesNoPlan) {
  protocol::RobotPlan plan;
  CHECK_FALSE(motion::robot_plan_window(motion::TimedPath{}, 0.0, now_us, 3, {}, &plan));
  LONGS_EQUAL(0, plan.waypoint_count);
  CHECK_FALSE(motion::robot_plan_window(p, NAN, now_us, 3, {}, &plan));
  LONGS_EQUAL(0, plan.waypoint_count);
  motion::PlanWindowConfig c;
  c.max_points = 1;
  CHECK_FALSE(motion::robot_plan_window(p, 0.0, now_us, 3, c, &plan));
}

TEST(PlanWindow, ProgressFromAMeasuredPostureFindsItsPathTime) {
  for (double t : {0.0, 0.42, 1.234, p.duration_s()}) {
    JointArray q{};
    CHECK(p.sample(t, &q));
    q[0] += 0.002;  // measurement noise
    double d = 0;
    const double found = motion::progress_from_q(p, q, t + 0.1, 0.5, 0.5, &d);
    DOUBLES_EQUAL(t, found, 0.05);
    CHECK(d <= 0.0045);  // the noise plus the tie margin that keeps progress monotone
  }
  // At rest at the start the first path time is the answer.
  double d = 0;
  DOUBLES_EQUAL(0.0, motion::progress_from_q(p, p.q.front(), 0.0, 1.0, 1.0, &d), 1e-9);
}

TEST(PlanWindow, ATrackerWithoutAPathSendsHold) {
  motion::PlanTracker tracker;
  protocol::RobotPlan plan;
  CHECK_FALSE(tracker.window(now_us, 5, &plan));
  LONGS_EQUAL(0, plan.waypoint_count);
  LONGS_EQUAL(5, plan.plan_id);
}

TEST(PlanWindow, ATrackerMeasuresTheRateAndExtrapolatesToNow) {
  motion::PlanTracker tracker;
  tracker.reset(&p);
  JointArray q{};
  for (int k = 0; k <= 10; ++k) {  // the robot advances at half the path's pace
    CHECK(p.sample(0.5 + 0.5 * 0.01 * k, &q));
    tracker.update(q, now_us + static_cast<std::uint64_t>(k) * 10'000);
  }
  DOUBLES_EQUAL(0.55, tracker.progress_s(), 0.01);
  DOUBLES_EQUAL(0.5, tracker.rate(), 0.1);
  protocol::RobotPlan plan;
  const std::uint64_t later = now_us + 100'000 + 40'000;  // 40 ms after the last sample
  CHECK(tracker.window(later, 6, &plan));
  safety::JointVector sq{}, sqd{};
  CHECK(safety::sample_plan(plan, 6, later, &sq, &sqd));
  CHECK(p.sample(0.55 + 0.5 * 0.04, &q));
  for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(q[j], sq[j], 5e-3);
}
