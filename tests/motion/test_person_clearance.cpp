// The host's avoidance aids (issue 21 §3): the sphere predictor, the predicted clearance of a
// robot path stretch, and the gate that holds a stretch while a person is in its way.
#include <cmath>

#include "hybridcell/motion/person_clearance.hpp"
#include "hybridcell/safety/kinematics.hpp"

#include "shipped_robot.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using motion::JointArray;

namespace {

safety::RobotModel robot() { return test::shipped_robot(); }

// A slow A1 sweep of about 1.6 rad: the tool swings round the base.
motion::TimedPath sweep(const safety::RobotModel& m) {
  JointArray a = {-0.8, -1.2, 1.3, 0.0, 1.0, 0.0, 0.0};
  JointArray b = {0.8, -1.2, 1.3, 0.0, 1.0, 0.0, 0.0};
  motion::TimingConfig slow;
  slow.speed_fraction = 0.2;
  motion::TimedPath p;
  CHECK(motion::time_polyline(m, {a, b}, slow, &p));
  return p;
}

Eigen::Vector3d tool_at(const safety::RobotModel& m, const motion::TimedPath& p, double t) {
  JointArray q{};
  CHECK(p.sample(t, &q));
  safety::JointVector jq{};
  for (std::size_t j = 0; j < p.joint_count; ++j) jq[j] = q[j];
  safety::RobotPose pose;
  safety::forward_kinematics(m, jq, &pose);
  return pose.tool_point;
}

protocol::HumanSpheres one_sphere(std::uint16_t id, const Eigen::Vector3d& c, double r) {
  protocol::HumanSpheres hs;
  hs.human_count = 1;
  hs.humans[0].id = id;
  hs.humans[0].state = protocol::TrackingState::kTracked;
  hs.humans[0].sphere_count = 1;
  hs.humans[0].spheres[0] = {static_cast<float>(c.x()), static_cast<float>(c.y()),
                             static_cast<float>(c.z()), static_cast<float>(r), 255};
  return hs;
}

motion::PersonSphere still(const Eigen::Vector3d& c, double r) {
  return {c, Eigen::Vector3d::Zero(), r};
}

}  // namespace

TEST_GROUP(PersonClearance) {
  safety::RobotModel m = robot();
  motion::TimedPath p = sweep(m);
  motion::PredictionConfig prediction;
};

TEST(PersonClearance, APersonStandingOnThePathLeavesNoClearanceAndOneBesideItLeavesSome) {
  const Eigen::Vector3d end = tool_at(m, p, p.duration_s());
  const auto on = motion::path_clearance(m, p, 0, p.duration_s(), {still(end, 0.1)}, prediction);
  CHECK(on.any_person);
  CHECK(on.clearance_m < 0);
  DOUBLES_EQUAL(p.duration_s(), on.at_path_s, 0.06);
  const Eigen::Vector3d away = end + Eigen::Vector3d(0, 0, 2.0);
  const auto off = motion::path_clearance(m, p, 0, p.duration_s(), {still(away, 0.1)}, prediction);
  CHECK(off.clearance_m > 0.8);
}

TEST(PersonClearance, OnlyTheStretchAskedForCounts) {
  // A person at the sweep's end blocks the whole path but not its first fifth.
  const Eigen::Vector3d end = tool_at(m, p, p.duration_s());
  const auto first =
      motion::path_clearance(m, p, 0, 0.2 * p.duration_s(), {still(end, 0.1)}, prediction);
  CHECK(first.clearance_m > 0.3);
}

TEST(PersonClearance, APersonWalkingTowardsThePathIsPredictedIntoIt) {
  // 1.2 m beside the tool's position half a second into the path, walking at 1.6 m/s towards it:
  // still, the person is clear; predicted, inside.
  const double t = 0.5;
  const Eigen::Vector3d tool = tool_at(m, p, t);
  const Eigen::Vector3d dir = Eigen::Vector3d(tool.x(), tool.y(), 0).normalized();
  motion::PersonSphere walking{tool + 1.2 * dir, -1.6 * dir, 0.1};
  prediction.growth_m_per_s = 0;
  const auto moving = motion::path_clearance(m, p, 0, t, {walking}, prediction);
  walking.velocity_m_s.setZero();
  const auto standing = motion::path_clearance(m, p, 0, t, {walking}, prediction);
  CHECK(standing.clearance_m > 0.5);
  CHECK(moving.clearance_m < standing.clearance_m - 0.5);
}

TEST(PersonClearance, NobodyInTheCellLeavesThePathClear) {
  const auto c = motion::path_clearance(m, p, 0, p.duration_s(), {}, prediction);
  CHECK_FALSE(c.any_person);
  motion::JobGate gate;
  CHECK(gate.may_start(c, 0.0));
}

TEST_GROUP(PersonPredictor){};

TEST(PersonPredictor, GivesASphereTheVelocityOfItsCentreBetweenTwoSnapshots) {
  motion::PersonPredictor pred;
  pred.update(one_sphere(7, {1.0, 0.0, 1.0}, 0.1), 1'000'000);
  pred.update(one_sphere(7, {1.1, 0.0, 1.0}, 0.1), 1'100'000);
  LONGS_EQUAL(1, pred.spheres().size());
  DOUBLES_EQUAL(1.0, pred.spheres()[0].velocity_m_s.x(), 1e-5);
  DOUBLES_EQUAL(0.0, pred.spheres()[0].velocity_m_s.y(), 1e-9);
}

TEST(PersonPredictor, ClampsAJumpToAHumansTopSpeed) {
  motion::PersonPredictor pred;
  pred.update(one_sphere(7, {1.0, 0.0, 1.0}, 0.1), 1'000'000);
  pred.update(one_sphere(7, {2.0, 0.0, 1.0}, 0.1), 1'100'000);  // 10 m/s
  DOUBLES_EQUAL(pred.config().max_speed_m_s, pred.spheres()[0].velocity_m_s.norm(), 1e-6);
}

TEST(PersonPredictor, ANewPersonOrALostOneGetsNoVelocityFromSomeoneElse) {
  motion::PersonPredictor pred;
  pred.update(one_sphere(7, {1.0, 0.0, 1.0}, 0.1), 1'000'000);
  pred.update(one_sphere(8, {1.5, 0.0, 1.0}, 0.1), 1'100'000);
  CHECK(pred.spheres()[0].velocity_m_s.isZero());
  protocol::HumanSpheres lost = one_sphere(8, {1.5, 0.0, 1.0}, 0.1);
  lost.humans[0].state = protocol::TrackingState::kLost;
  pred.update(lost, 1'200'000);
  CHECK(pred.spheres().empty());
}

TEST_GROUP(JobGate){};

TEST(JobGate, HoldsAStretchWhileAPersonIsInItsWayAndStartsItWhenTheyLeave) {
  motion::JobGate gate({0.7, 20.0});
  motion::PathClearance blocked;
  blocked.any_person = true;
  blocked.clearance_m = 0.3;
  CHECK_FALSE(gate.may_start(blocked, 10.0));
  CHECK(gate.waiting());
  CHECK_FALSE(gate.may_start(blocked, 12.0));
  DOUBLES_EQUAL(2.0, gate.waited_s(12.0), 1e-9);
  motion::PathClearance clear = blocked;
  clear.clearance_m = 0.9;
  CHECK(gate.may_start(clear, 13.5));
  CHECK_FALSE(gate.waiting());
  DOUBLES_EQUAL(3.5, gate.total_waited_s(), 1e-9);
}

TEST(JobGate, StopsWaitingAfterItsLimitAndLeavesThePersonToSafetyMcu) {
  motion::JobGate gate({0.7, 5.0});
  motion::PathClearance blocked;
  blocked.any_person = true;
  blocked.clearance_m = 0.1;
  CHECK_FALSE(gate.may_start(blocked, 0.0));
  CHECK_FALSE(gate.may_start(blocked, 4.9));
  CHECK(gate.may_start(blocked, 5.0));
}
