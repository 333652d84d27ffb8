// Time parameterisation: synchronised trapezoids within the robot file's limits.
#include <cmath>
#include <random>
#include <vector>

#include "hybridcell/motion/timed_path.hpp"

#include "shipped_robot.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using motion::JointArray;

namespace {

safety::RobotModel robot() { return test::shipped_robot(); }

std::vector<JointArray> random_polyline(const safety::RobotModel& m, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<JointArray> v;
  for (int i = 0; i < count; ++i) {
    JointArray q{};
    for (std::size_t j = 0; j < m.joint_count; ++j) {
      std::uniform_real_distribution<double> d(0.5 * m.joints[j].min_rad,
                                               0.5 * m.joints[j].max_rad);
      q[j] = d(rng);
    }
    v.push_back(q);
  }
  return v;
}

// Speeds from position differences and accelerations from velocity differences stay within
// the configured fractions of the robot's limits.
void check_limits(const safety::RobotModel& m, const motion::TimedPath& p,
                  const motion::TimingConfig& c, double accel_scale) {
  for (std::size_t i = 1; i < p.t_s.size(); ++i) {
    const double dt = p.t_s[i] - p.t_s[i - 1];
    CHECK(dt > 0);
    for (std::size_t j = 0; j < m.joint_count; ++j) {
      const double v = std::abs(p.q[i][j] - p.q[i - 1][j]) / dt;
      const double a = std::abs(p.qd[i][j] - p.qd[i - 1][j]) / dt;
      const double a_max = accel_scale * c.accel_fraction *
                           std::min(m.joints[j].max_accel_rad_s2, m.joints[j].max_decel_rad_s2);
      CHECK(v <= c.speed_fraction * m.joints[j].max_speed_rad_s * (1 + 1e-6));
      CHECK(std::abs(p.qd[i][j]) <= c.speed_fraction * m.joints[j].max_speed_rad_s * (1 + 1e-6));
      CHECK(a <= a_max * (1 + 1e-6));
    }
  }
}

}  // namespace

TEST_GROUP(Timing) { safety::RobotModel m = robot(); };

TEST(Timing, TrapezoidsStayWithinSpeedAndAccelerationLimitsAndStopAtEveryVertex) {
  const auto v = random_polyline(m, 5, 7);
  motion::TimingConfig c;
  c.speed_fraction = 0.8;
  motion::TimedPath p;
  CHECK(motion::time_polyline(m, v, c, &p));
  check_limits(m, p, c, 1.0);
  std::size_t vertex = 0;
  for (std::size_t i = 0; i < p.t_s.size() && vertex < v.size(); ++i) {
    bool same = true;
    for (std::size_t j = 0; j < m.joint_count; ++j)
      same = same && std::abs(p.q[i][j] - v[vertex][j]) < 1e-12;
    if (!same) continue;
    for (std::size_t j = 0; j < m.joint_count; ++j) DOUBLES_EQUAL(0.0, p.qd[i][j], 1e-12);
    ++vertex;
  }
  LONGS_EQUAL(v.size(), vertex);  // every vertex is passed, at rest, in order
}

TEST(Timing, TheSlowestJointSetsTheDurationAndAllJointsArriveTogether) {
  JointArray a{}, b{};
  b[0] = 1.0;  // A1: 360 deg/s
  b[5] = 0.5;  // A6: 615 deg/s, would be done much earlier alone
  motion::TimingConfig c;
  c.speed_fraction = 1.0;
  motion::TimedPath p;
  CHECK(motion::time_polyline(m, {a, b}, c, &p));
  const double amax = std::min(m.joints[0].max_accel_rad_s2, m.joints[0].max_decel_rad_s2);
  const double vmax = m.joints[0].max_speed_rad_s;
  const double expected =
      vmax * vmax / amax >= 1.0 ? 2 * std::sqrt(1.0 / amax) : 1.0 / vmax + vmax / amax;
  DOUBLES_EQUAL(expected, p.duration_s(), 1e-9);
  for (std::size_t i = 0; i < p.t_s.size(); ++i) DOUBLES_EQUAL(p.q[i][0] * 0.5, p.q[i][5], 1e-12);
}

TEST(Timing, ADenseLineRunsWithoutStopsWithinTheLimits) {
  std::vector<JointArray> v;
  for (int k = 0; k <= 100; ++k) {
    JointArray q{};
    q[1] = -1.0 + 0.01 * k;
    q[2] = 1.0 + 0.2 * std::sin(0.03 * k);
    v.push_back(q);
  }
  motion::TimingConfig c;
  motion::TimedPath p;
  CHECK(motion::time_dense_polyline(m, v, c, &p));
  check_limits(m, p, c, 1.0);
  for (std::size_t i = 1; i + 1 < p.t_s.size(); ++i) CHECK(std::abs(p.qd[i][1]) > 0);
  DOUBLES_EQUAL(0.0, p.q.back()[1], 1e-12);
  motion::TimedPath stops;
  CHECK(motion::time_polyline(m, v, c, &stops));
  CHECK(p.duration_s() < 0.5 * stops.duration_s());
}

TEST(Timing, RejectsBadFractionsAndNonFinitePostures) {
  const auto v = random_polyline(m, 3, 1);
  motion::TimedPath p;
  motion::TimingConfig c;
  c.speed_fraction = 0.0;
  CHECK_FALSE(motion::time_polyline(m, v, c, &p));
  c = {};
  c.accel_fraction = 1.5;
  CHECK_FALSE(motion::time_polyline(m, v, c, &p));
  c = {};
  auto bad = v;
  bad[1][2] = NAN;
  CHECK_FALSE(motion::time_polyline(m, bad, c, &p));
  CHECK_FALSE(motion::time_dense_polyline(m, bad, c, &p));
  CHECK_FALSE(motion::time_polyline(m, {}, c, &p));
}

TEST(Timing, SamplingInterpolatesAndClampsToTheEnds) {
  motion::TimedPath p;
  CHECK(motion::time_polyline(m, random_polyline(m, 2, 3), {}, &p));
  JointArray q{}, qd{};
  CHECK(p.sample(-1.0, &q, &qd));
  DOUBLES_EQUAL(p.q.front()[0], q[0], 1e-12);
  CHECK(p.sample(NAN, &q, &qd));
  DOUBLES_EQUAL(p.q.front()[0], q[0], 1e-12);
  CHECK(p.sample(p.duration_s() + 5, &q, &qd));
  DOUBLES_EQUAL(p.q.back()[3], q[3], 1e-12);
  const double t = 0.5 * (p.t_s[3] + p.t_s[4]);
  CHECK(p.sample(t, &q, &qd));
  DOUBLES_EQUAL(0.5 * (p.q[3][2] + p.q[4][2]), q[2], 1e-12);
  motion::TimedPath empty;
  CHECK_FALSE(empty.sample(0.0, &q, &qd));
}
