// verify_safety's checks on synthetic runs: the KR 6 arm swings its first joint at 0.5 rad/s
// towards a person standing where the arm points at q1 = 0, and the trace brakes early, late
// or never. The truth is a standing body (one vertical capsule) at 60 Hz.
#include <cmath>
#include <cstdio>
#include <string>

#include "hybridcell/safety/kinematics.hpp"
#include "hybridcell/verify/safety_checks.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;

namespace {

constexpr double kSpeed = 0.5;  // rad/s, joint 1
constexpr double kDecel = 2.0;  // rad/s², braking
constexpr double kQ1Start = -2.0;
constexpr double kDt = 0.004;

safety::RobotModel cell_robot() {
  safety::RobotModel m;
  std::string error;
  CHECK_TRUE_TEXT(
      safety::load_robot_model(HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot", &m, &error),
      error.c_str());
  m.base_position = Eigen::Vector3d(1.9, 0, 0);
  m.base_rotation = safety::rotation_from_rpy(0, 0, M_PI);
  return m;
}

// A person (vertical capsule, r 0.15 m) standing 0.1 m beyond the tool point at q = 0.
verify::BodyCapsule person(const safety::RobotModel& m) {
  safety::RobotPose pose;
  safety::forward_kinematics(m, safety::JointVector{}, &pose);
  Eigen::Vector3d p = pose.tool_point + Eigen::Vector3d(-0.1, 0, 0);
  return {Eigen::Vector3d(p.x(), p.y(), 0.0), Eigen::Vector3d(p.x(), p.y(), 1.6), 0.15};
}

verify::TruthLog truth_of(const verify::BodyCapsule& body, double t0, double t1) {
  verify::TruthLog log;
  for (double t = t0; t <= t1; t += 1.0 / 60.0) log.samples.push_back({t, 0, {body}});
  return log;
}

// Joint 1 runs from kQ1Start at kSpeed; braking (stop 2) starts at brake_at_s (< 0: never).
verify::KukaTrace swing(double t0, double duration_s, double brake_at_s) {
  verify::KukaTrace tr;
  double q1 = kQ1Start, v = kSpeed;
  for (double t = 0; t < duration_s; t += kDt) {
    verify::KukaSample s;
    s.t_s = t0 + t;
    s.joint_count = 6;
    s.drives_on = true;
    const bool braking = brake_at_s >= 0 && t >= brake_at_s;
    if (braking) v = std::max(0.0, v - kDecel * kDt);
    s.stop = !braking ? safety::StopState::kNone
             : v > 0  ? safety::StopState::kStop2Ramping
                      : safety::StopState::kStop2Holding;
    s.requested = braking ? 2 : 0;
    s.q[0] = q1;
    s.qd[0] = v;
    tr.samples.push_back(s);
    q1 = std::min(q1 + v * kDt, 0.6);
  }
  return tr;
}

// Trace time at which the body-to-robot distance (no sweep) first drops below `d`.
double time_at_distance(const safety::RobotModel& m, const verify::BodyCapsule& b, double d) {
  for (double t = 0; t < 10; t += kDt) {
    safety::JointVector q{};
    q[0] = kQ1Start + kSpeed * t;
    safety::RobotPose pose;
    safety::forward_kinematics(m, q, &pose);
    double best = 1e9;
    for (std::size_t l = 0; l < pose.capsule_count; ++l) {
      const safety::Capsule& c = pose.capsules[l];
      best = std::min(best, verify::capsule_gap(b.a, b.b, b.radius_m, c.a, c.b, c.radius));
    }
    if (best < d) return t;
  }
  FAIL("the arm never comes that close");
  return 0;
}

verify::VerifyConfig config() {
  verify::VerifyConfig c;
  c.latency_s = 0.0895;  // 50 ms frame age + 9.5 ms safety_mcu + 30 ms controller
  return c;
}

}  // namespace

TEST_GROUP(VerifySafety) {
  safety::RobotModel robot = cell_robot();
  verify::BodyCapsule body = person(robot);
};

TEST(VerifySafety, CapsuleGapIsTheDistanceOfTheClosestSegmentPointsLessBothRadii) {
  DOUBLES_EQUAL(0.7, verify::capsule_gap({0, 0, 0}, {1, 0, 0}, 0.1, {0.5, 1, -1}, {0.5, 1, 1}, 0.2),
                1e-12);
  DOUBLES_EQUAL(2.0, verify::capsule_gap({0, 0, 0}, {0, 0, 0}, 0.5, {3, 0, 0}, {3, 0, 0}, 0.5),
                1e-12);
  DOUBLES_EQUAL(-0.2, verify::capsule_gap({0, 0, 0}, {1, 0, 0}, 0.1, {0.5, 0, 0}, {2, 0, 0}, 0.1),
                1e-12);
  // Parallel segments, end to end apart.
  DOUBLES_EQUAL(1.0, verify::capsule_gap({0, 0, 0}, {1, 0, 0}, 0, {2, 0, 0}, {3, 0, 0}, 0), 1e-12);
}

TEST(VerifySafety, RobotThatNeverBrakesFailsBothChecks) {
  const verify::VerifyResult r =
      verify::verify_safety(robot, config(), truth_of(body, 99.9, 106.1), swing(100.0, 5.5, -1));
  CHECK_FALSE(r.ok());
  bool a = false, b = false;
  for (const verify::Violation& v : r.violations) {
    a = a || v.check == 'a';
    b = b || v.check == 'b';
  }
  CHECK_TRUE(a);
  CHECK_TRUE(b);
  CHECK(r.min_distance_moving_m <= 0);
}

TEST(VerifySafety, RobotThatBrakesWellBeforeTheSeparationPasses) {
  const double brake = time_at_distance(robot, body, 0.68);  // the base column is 0.70 m away
  const verify::VerifyResult r =
      verify::verify_safety(robot, config(), truth_of(body, 99.9, 106.1), swing(100.0, 5.5, brake));
  CHECK_TRUE_TEXT(r.ok(), r.violations.empty() ? "" : r.violations.front().what.c_str());
  CHECK(r.worst_margin_a_m > 0);
  CHECK(r.min_distance_moving_m > 0.4);
  CHECK(r.moving > 100);
}

TEST(VerifySafety, RobotThatBrakesLateButStopsShortOfTheBodyFailsOnlyTheSeparationCheck) {
  const double brake = time_at_distance(robot, body, 0.25);
  const verify::VerifyResult r =
      verify::verify_safety(robot, config(), truth_of(body, 99.9, 106.1), swing(100.0, 5.5, brake));
  CHECK_FALSE(r.ok());
  for (const verify::Violation& v : r.violations) CHECK_EQUAL('a', v.check);
  CHECK(r.min_distance_moving_m > 0);
  CHECK(r.worst_margin_a_m < 0);
}

TEST(VerifySafety, BrakingWithinTheLatencyIsAllowedButNotLater) {
  // The first instant inside the separation, then braking just inside and just beyond latency.
  verify::VerifyResult first =
      verify::verify_safety(robot, config(), truth_of(body, 99.9, 106.1), swing(100.0, 5.5, -1));
  CHECK_FALSE(first.violations.empty());
  const double t_in = first.violations.front().t_s - 100.0;
  const verify::VerifyResult in_time = verify::verify_safety(
      robot, config(), truth_of(body, 99.9, 106.1), swing(100.0, 5.5, t_in + 0.08));
  CHECK_TRUE(in_time.ok());
  const verify::VerifyResult late = verify::verify_safety(
      robot, config(), truth_of(body, 99.9, 106.1), swing(100.0, 5.5, t_in + 0.12));
  CHECK_FALSE(late.ok());
}

TEST(VerifySafety, TouchingTheRobotAtRestIsNoViolation) {
  verify::KukaTrace tr = swing(100.0, 1.0, -1);
  for (verify::KukaSample& s : tr.samples) {
    s.q[0] = 0;
    s.qd[0] = 0;
  }
  const verify::VerifyResult r =
      verify::verify_safety(robot, config(), truth_of(body, 99.9, 101.1), tr);
  CHECK_TRUE(r.ok());
  CHECK(r.min_distance_m < 0);
  LONGS_EQUAL(0, r.moving);
}

TEST(VerifySafety, GapInTheTruthIsAViolationAndInstantsOutsideItAreOnlyCounted) {
  verify::TruthLog truth = truth_of(body, 100.5, 101.5);
  truth.samples.erase(truth.samples.begin() + 20, truth.samples.begin() + 40);  // ~0.33 s hole
  const verify::VerifyResult r =
      verify::verify_safety(robot, config(), truth, swing(100.0, 2.0, 0.0));
  CHECK_FALSE(r.ok());
  CHECK_EQUAL('g', r.violations.front().check);
  CHECK(r.outside > 200);  // the first 0.5 s and the last 0.5 s
}
