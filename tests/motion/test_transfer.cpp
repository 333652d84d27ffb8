// Transfer planning on the jet-engine cell: collision-free under a dense re-check, within the
// robot's limits, on target, deterministic, and clean failures.
#include <cmath>
#include <string>
#include <vector>

#include "hybridcell/safety/kinematics.hpp"
#include "motion_fixture.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using motion::JointArray;

namespace {

// Tool travel between two postures, bounded by the chain's levers (m).
double tool_travel_bound(const safety::RobotModel& m, const JointArray& a, const JointArray& b) {
  double s = 0;
  for (std::size_t j = 0; j < m.joint_count; ++j)
    s += std::abs(b[j] - a[j]) * (m.lever_m[j][m.joint_count] + 0.3);
  return s;
}

// Re-checks path time [t0, t1] at <= 5 mm of tool travel (bound incl. a 0.3 m held part).
bool dense_free(test::MotionCell& c, const motion::TimedPath& p, double t0, double t1,
                bool tolerant, std::string* why) {
  JointArray prev{}, q{};
  (void)p.sample(t0, &prev);
  for (std::size_t i = 0; i < p.t_s.size(); ++i) {
    if (p.t_s[i] <= t0 || p.t_s[i] > t1 + 1e-9) continue;
    const auto n = static_cast<int>(std::ceil(tool_travel_bound(c.robot, prev, p.q[i]) / 0.005));
    for (int k = 1; k <= std::max(n, 1); ++k) {
      for (std::size_t j = 0; j < 6; ++j)
        q[j] = prev[j] + (p.q[i][j] - prev[j]) * k / std::max(n, 1);
      motion::ContactReport r;
      if (c.scene->in_collision(q, &r, tolerant)) {
        *why = r.robot_part + " hits " + r.obstacle + " at t = " + std::to_string(p.t_s[i]);
        return false;
      }
    }
    prev = p.q[i];
  }
  return true;
}

double pose_error_m(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}
double pose_error_rad(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle();
}

}  // namespace

TEST_GROUP(Transfer) {
  test::MotionCell c;
  motion::MotionConfig config;
};

TEST(Transfer, APlacementIsCollisionFreeUnderADenseRecheckInEveryPhase) {
  // FIRST COMPRESSOR goes over the FRONT SHAFT: a rim grasp and a long insertion.
  const std::vector<std::string> before{"FRONT SHROUD SAFETY", "MAIN FAN", "SHROUD", "FRONT SHAFT"};
  motion::MotionPlanner planner(c.robot, *c.scene, config);
  motion::TransferPlan plan;
  const motion::TransferRequest req = c.request("FIRST COMPRESSOR", before);
  const motion::MotionResult r = planner.plan_transfer(req, &plan);
  CHECK_TEXT(r.ok(), r.reason.c_str());
  LONGS_EQUAL(5, plan.jobs.size());
  LONGS_EQUAL(5, plan.job_end_s.size());
  std::string why, err;
  // Jobs 1-2: nothing held, the part lies at CP2 (the gripper may touch it).
  CHECK(c.scene->set_assembled(before, &err));
  CHECK(c.scene->set_part_at_cp2(req.part, req.part_pose_cp2, &err));
  CHECK_TEXT(dense_free(c, plan.path, 0, plan.job_end_s[1], false, &why), why.c_str());
  // Jobs 3-4: the part in the gripper; contact within the tolerance only (lift, insertion).
  CHECK(c.scene->set_part_at_cp2("", Eigen::Isometry3d::Identity(), &err));
  CHECK(c.scene->attach(req.part, (req.part_pose_cp2.inverse() * plan.grasp_tool).inverse(), &err));
  CHECK_TEXT(dense_free(c, plan.path, plan.job_end_s[1], plan.job_end_s[3], true, &why),
             why.c_str());
  // Job 5: the part is assembled, the gripper retreats and goes home.
  CHECK(c.scene->attach("", Eigen::Isometry3d::Identity(), &err));
  std::vector<std::string> after = before;
  after.push_back(req.part);
  CHECK(c.scene->set_assembled(after, &err));
  CHECK_TEXT(dense_free(c, plan.path, plan.job_end_s[3], plan.job_end_s[4], false, &why),
             why.c_str());
}

TEST(Transfer, ReachesTheGraspAndThePlaceWithinToleranceAndEndsAtHome) {
  motion::MotionPlanner planner(c.robot, *c.scene, config);
  motion::TransferPlan plan;
  const motion::MotionResult r =
      planner.plan_transfer(c.request("MAIN FAN", {"FRONT SHROUD SAFETY"}), &plan);
  CHECK_TEXT(r.ok(), r.reason.c_str());
  JointArray q{};
  CHECK(plan.path.sample(plan.job_end_s[1], &q));  // end of the pick job
  CHECK(pose_error_m(c.scene->tool_pose(q), plan.grasp_tool) < 1e-3);
  CHECK(pose_error_rad(c.scene->tool_pose(q), plan.grasp_tool) < 1e-2);
  CHECK(plan.path.sample(plan.job_end_s[3], &q));  // end of the place job
  CHECK(pose_error_m(c.scene->tool_pose(q), plan.place_tool) < 1e-3);
  CHECK(pose_error_rad(c.scene->tool_pose(q), plan.place_tool) < 1e-2);
  // The part ends exactly at its assembled pose: place = assembled * (grasp in the part).
  Eigen::Isometry3d assembled;
  CHECK(c.scene->assembled_pose("MAIN FAN", &assembled));
  const Eigen::Isometry3d part_at_place =
      plan.place_tool * (c.at_cp2("MAIN FAN").inverse() * plan.grasp_tool).inverse();
  CHECK(pose_error_m(part_at_place, assembled) < 1e-9);
  for (std::size_t j = 0; j < 6; ++j)
    DOUBLES_EQUAL(c.layout.home_q_rad[j], plan.path.q.back()[j], 1e-9);
  // The tool points down at the grasp.
  DOUBLES_EQUAL(-1.0, plan.grasp_tool.linear().col(0).z(), 1e-9);
}

TEST(Transfer, StaysWithinJointLimitsSpeedsAndAccelerations) {
  motion::MotionPlanner planner(c.robot, *c.scene, config);
  motion::TransferPlan plan;
  const motion::MotionResult r =
      planner.plan_transfer(c.request("SHROUD", {"FRONT SHROUD SAFETY", "MAIN FAN"}), &plan);
  CHECK_TEXT(r.ok(), r.reason.c_str());
  const motion::TimedPath& p = plan.path;
  for (std::size_t i = 0; i < p.t_s.size(); ++i) {
    for (std::size_t j = 0; j < 6; ++j) {
      const safety::JointModel& jm = c.robot.joints[j];
      CHECK(p.q[i][j] >= jm.min_rad && p.q[i][j] <= jm.max_rad);
      CHECK(std::abs(p.qd[i][j]) <= config.timing.speed_fraction * jm.max_speed_rad_s * (1 + 1e-6));
      if (i == 0) continue;
      const double dt = p.t_s[i] - p.t_s[i - 1];
      CHECK(dt > 0);
      CHECK(std::abs(p.q[i][j] - p.q[i - 1][j]) / dt <=
            config.timing.speed_fraction * jm.max_speed_rad_s * (1 + 1e-6));
      CHECK(std::abs(p.qd[i][j] - p.qd[i - 1][j]) / dt <=
            std::min(jm.max_accel_rad_s2, jm.max_decel_rad_s2) * (1 + 1e-6));
    }
  }
  for (const hw::MotionJob& job : plan.jobs) {
    CHECK(!job.points.empty());
    CHECK(job.points.size() <= hw::kMaxWaypoints);
    for (const hw::Waypoint& w : job.points) CHECK(w.speed > 0 && w.speed <= 1.0);
  }
  CHECK(plan.jobs[1].type == hw::JobType::kPick && plan.jobs[1].part == "SHROUD");
  CHECK(plan.jobs[3].type == hw::JobType::kPlace && plan.jobs[3].part == "SHROUD");
}

TEST(Transfer, IsDeterministicForASeed) {
  const auto req = c.request("FRONT SHAFT", {"FRONT SHROUD SAFETY", "MAIN FAN", "SHROUD"});
  motion::TransferPlan a, b;
  motion::MotionPlanner p1(c.robot, *c.scene, config);
  CHECK(p1.plan_transfer(req, &a).ok());
  motion::MotionPlanner p2(c.robot, *c.scene, config);
  CHECK(p2.plan_transfer(req, &b).ok());
  LONGS_EQUAL(a.path.t_s.size(), b.path.t_s.size());
  for (std::size_t i = 0; i < a.path.t_s.size(); ++i) {
    for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(a.path.q[i][j], b.path.q[i][j], 0.0);
  }
  for (std::size_t k = 0; k < a.jobs.size(); ++k)
    CHECK(hw::encode_job(a.jobs[k]) == hw::encode_job(b.jobs[k]));
}

TEST(Transfer, AWallAcrossTheStraightPathForcesADetourThatAvoidsIt) {
  // From home to a posture swung 100 degrees about A1: a wall between them, standing on the
  // floor in front of the robot's side, blocks the straight joint-space motion.
  JointArray from = c.layout.home_q_rad, to = from;
  to[0] += 1.75;
  std::string err;
  motion::ContactReport hit;
  JointArray mid = from;
  mid[0] += 0.875;
  const Eigen::Vector3d tool_mid = c.scene->tool_pose(mid).translation();
  Eigen::Isometry3d wall = Eigen::Isometry3d::Identity();
  wall.translation() = tool_mid;
  CHECK(c.scene->add_box("wall", wall, {0.15, 0.15, 0.25}, &err));
  CHECK(c.scene->in_collision(mid, &hit));  // the straight motion would hit the wall
  STRCMP_CONTAINS("wall", hit.obstacle.c_str());
  motion::MotionPlanner planner(c.robot, *c.scene, config);
  motion::TimedPath p;
  const motion::MotionResult r = planner.plan_move(from, to, &p);
  CHECK_TEXT(r.ok(), r.reason.c_str());
  std::string why;
  CHECK_TEXT(dense_free(c, p, 0, p.duration_s(), false, &why), why.c_str());
  for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(to[j], p.q.back()[j], 1e-9);
  // A detour: some joint other than A1 leaves its straight-line value.
  double off = 0;
  for (const JointArray& q : p.q) {
    for (std::size_t j = 1; j < 6; ++j) off = std::max(off, std::abs(q[j] - from[j]));
  }
  CHECK(off > 0.05);
  // The detour came from OMPL (the straight segment is blocked): a second planner with the
  // same seed repeats it exactly.
  motion::MotionPlanner again(c.robot, *c.scene, config);
  motion::TimedPath p2;
  CHECK(again.plan_move(from, to, &p2).ok());
  LONGS_EQUAL(p.t_s.size(), p2.t_s.size());
  for (std::size_t i = 0; i < p.t_s.size(); ++i) {
    for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(p.q[i][j], p2.q[i][j], 0.0);
  }
  // ... and another seed gives another detour (the seed reaches OMPL's sampler).
  motion::MotionConfig other = config;
  other.seed = 2;
  motion::MotionPlanner reseeded(c.robot, *c.scene, other);
  motion::TimedPath p3;
  CHECK(reseeded.plan_move(from, to, &p3).ok());
  bool differs = p3.t_s.size() != p.t_s.size();
  for (std::size_t i = 0; !differs && i < p.t_s.size(); ++i) differs = p3.q[i][1] != p.q[i][1];
  CHECK(differs);
  c.scene->clear_boxes();
}

TEST(Transfer, FailsCleanlyForAnUnreachablePose) {
  motion::MotionPlanner planner(c.robot, *c.scene, config);
  motion::TransferPlan plan;
  motion::TransferRequest req = c.request("MAIN FAN", {"FRONT SHROUD SAFETY"});
  req.part_pose_cp2.translation() = Eigen::Vector3d(-1.2, 0.9, 0.75);  // the bin, 3 m away
  const motion::MotionResult r = planner.plan_transfer(req, &plan);
  CHECK(r.error == motion::MotionError::kUnreachable);
  STRCMP_CONTAINS("no IK solution", r.reason.c_str());
  CHECK(plan.jobs.empty());
  CHECK(plan.path.empty());
}

TEST(Transfer, FailsCleanlyForAStartInCollision) {
  motion::MotionPlanner planner(c.robot, *c.scene, config);
  motion::TransferPlan plan;
  motion::TransferRequest req = c.request("MAIN FAN", {"FRONT SHROUD SAFETY"});
  req.q_start[1] = 0.2;  // A2 forward: the arm reaches down into the table
  req.q_start[2] = 0.3;
  const motion::MotionResult r = planner.plan_transfer(req, &plan);
  CHECK_TEXT(r.error == motion::MotionError::kStartInCollision, r.reason.c_str());
  STRCMP_CONTAINS("hits", r.reason.c_str());
  CHECK(plan.jobs.empty());
}

TEST(Transfer, RejectsBadInputWithAReason) {
  motion::MotionPlanner planner(c.robot, *c.scene, config);
  motion::TransferPlan plan;
  motion::TransferRequest req = c.request("MAIN FAN", {"FRONT SHROUD SAFETY"});
  req.part = "FLUX CAPACITOR";
  CHECK(planner.plan_transfer(req, &plan).error == motion::MotionError::kBadInput);
  req = c.request("MAIN FAN", {"NO SUCH PART"});
  CHECK(planner.plan_transfer(req, &plan).error == motion::MotionError::kBadInput);
  req = c.request("MAIN FAN", {"FRONT SHROUD SAFETY"});
  req.q_start[3] = NAN;
  CHECK(planner.plan_transfer(req, &plan).error == motion::MotionError::kStartOutsideLimits);
  req = c.request("MAIN FAN", {"FRONT SHROUD SAFETY"});
  req.q_start[0] = 4.0;  // beyond A1's 170 degrees
  CHECK(planner.plan_transfer(req, &plan).error == motion::MotionError::kStartOutsideLimits);
  req = c.request("MAIN FAN", {"FRONT SHROUD SAFETY"});
  req.part_pose_cp2.translation().x() = INFINITY;
  CHECK(planner.plan_transfer(req, &plan).error == motion::MotionError::kBadInput);
}

TEST(Transfer, AnIkSolutionIsNearestToTheCurrentPosture) {
  motion::MotionPlanner planner(c.robot, *c.scene, config);
  const JointArray home = c.layout.home_q_rad;
  const Eigen::Isometry3d target = c.scene->tool_pose(home);
  JointArray q{};
  CHECK(planner.solve_ik(target, home, true, &q).ok());
  for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(home[j], q[j], 1e-2);
}

TEST(Transfer, AtThePlaceTouchingIsAllowedButSinkingIntoTheAssemblyIsNot) {
  motion::MotionPlanner planner(c.robot, *c.scene, config);
  motion::TransferPlan plan;
  const motion::TransferRequest req = c.request("MAIN FAN", {"FRONT SHROUD SAFETY"});
  CHECK(planner.plan_transfer(req, &plan).ok());
  std::string err;
  CHECK(c.scene->set_assembled(req.assembled, &err));
  CHECK(c.scene->set_part_at_cp2("", Eigen::Isometry3d::Identity(), &err));
  CHECK(c.scene->attach(req.part, (req.part_pose_cp2.inverse() * plan.grasp_tool).inverse(), &err));
  JointArray q_place{};
  CHECK(plan.path.sample(plan.job_end_s[3], &q_place));
  CHECK_FALSE(c.scene->held_part_overlaps_assembly(q_place));
  CHECK_FALSE(c.scene->in_collision(q_place, nullptr, true));
  // 3 mm further along the insertion: the fan would be inside the shroud's seat.
  Eigen::Isometry3d deeper = plan.place_tool;
  deeper.translation().z() -= 0.003;
  JointArray q_deeper{};
  CHECK(planner.solve_ik(deeper, q_place, false, &q_deeper).ok());
  CHECK(c.scene->held_part_overlaps_assembly(q_deeper));
  motion::ContactReport hit;
  CHECK(c.scene->in_collision(q_deeper, &hit, true));
  STRCMP_CONTAINS("held part MAIN FAN", hit.robot_part.c_str());
  STRCMP_CONTAINS("FRONT SHROUD SAFETY", hit.obstacle.c_str());
  CHECK(c.scene->attach("", Eigen::Isometry3d::Identity(), &err));
}
