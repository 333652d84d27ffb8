// The two-model (IMM) joint estimator against one constant-velocity filter of either model's
// process noise: a joint that rests, then swings at 3 m/s, then rests again, measured at 120 Hz
// with 30 mm noise per axis (the virtual Kinect at 3.2 m). Seeds are fixed.
#include <algorithm>
#include <cmath>
#include <random>

#include "hybridcell/tracking/joint_imm.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::tracking;

namespace {

constexpr double kRate = 120.0;
constexpr double kSigma = 0.03;

// Rest at the origin for 1 s, then 0.3 s at 3 m/s along x, then rest at x = 0.9 m.
Eigen::Vector3d truth(double t) {
  const double moving = std::clamp(t - 1.0, 0.0, 0.3);
  return {3.0 * moving, 0, 1.0};
}
bool swinging(double t) { return t >= 1.0 && t < 1.5; }

struct Errors {
  double steady_sq = 0, swing_sq = 0;
  int steady_n = 0, swing_n = 0;
  double steady_rms() const { return std::sqrt(steady_sq / steady_n); }
  double swing_rms() const { return std::sqrt(swing_sq / swing_n); }
};

JointImmConfig imm_config(double steady_psd, double manoeuvre_psd) {
  JointImmConfig c;
  c.steady.accel_psd = steady_psd;
  c.manoeuvre.accel_psd = manoeuvre_psd;
  return c;
}

Errors run_joint(const JointImmConfig& config, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, kSigma);
  JointImm f;
  f.initialise(truth(0), kSigma, 0.0, config);
  Errors e;
  for (int i = 1; i < static_cast<int>(2.5 * kRate); ++i) {
    const double t = i / kRate;
    f.predict(t, config);
    (void)f.update(truth(t) + Eigen::Vector3d(n(rng), n(rng), n(rng)), t, kSigma, 11.34, 0.05,
                   config);
    const double err = (f.position_at(t, config) - truth(t)).squaredNorm();
    if (t < 0.3) continue;  // settling after initialisation
    if (swinging(t)) {
      e.swing_sq += err;
      ++e.swing_n;
    } else {
      e.steady_sq += err;
      ++e.steady_n;
    }
  }
  return e;
}

}  // namespace

TEST_GROUP(JointImm){};

TEST(JointImm, SmoothsARestingJointLikeTheSteadyModelAndFollowsASwingLikeTheFastOne) {
  constexpr double kSlow = 0.1, kFast = 60.0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Errors slow = run_joint(imm_config(kSlow, kSlow), seed);  // equal models: one CV filter
    const Errors fast = run_joint(imm_config(kFast, kFast), seed);
    const Errors imm = run_joint(imm_config(kSlow, kFast), seed);
    // At rest the IMM beats the fast filter clearly; in the swing it beats the slow one clearly.
    CHECK(imm.steady_rms() < 0.8 * fast.steady_rms());
    CHECK(imm.swing_rms() < 0.7 * slow.swing_rms());
  }
}

TEST(JointImm, EqualModelsBehaveAsOneConstantVelocityFilter) {
  const JointImmConfig c = imm_config(4.0, 4.0);
  JointImm imm;
  JointFilter cv;
  imm.initialise(Eigen::Vector3d::Zero(), 0.05, 0.0, c);
  cv.initialise(Eigen::Vector3d::Zero(), 0.05, 0.0, c.steady);
  for (int i = 1; i < 60; ++i) {
    const double t = i / 30.0;
    const Eigen::Vector3d z(0.5 * t, 0.01 * (i % 3), 1.0);
    imm.predict(t, c);
    cv.predict(t, c.steady);
    // Out of sequence every third frame: measured 20 ms before the state time.
    const double tm = i % 3 == 0 ? t - 0.02 : t;
    (void)imm.update(z, tm, 0.03, 11.34, 0.05, c);
    (void)cv.update(z, tm, 0.03, 11.34, 0.05, c.steady);
  }
  CHECK((imm.position_at(2.0, c) - cv.position_at(2.0, c.steady)).norm() < 1e-9);
  DOUBLES_EQUAL(cv.position_sigma_at(2.0, c.steady), imm.position_sigma_at(2.0, c), 1e-9);
}

TEST(JointImm, GatesOutAWildMeasurementWithoutMovingEitherModel) {
  const JointImmConfig c = imm_config(0.1, 60.0);
  JointImm f;
  f.initialise(Eigen::Vector3d::Zero(), 0.02, 0.0, c);
  for (int i = 1; i <= 30; ++i) {
    f.predict(i / 30.0, c);
    (void)f.update(Eigen::Vector3d::Zero(), i / 30.0, 0.02, 11.34, 0.05, c);
  }
  const Eigen::Vector3d before = f.position_at(1.0, c);
  const double mu = f.steady_probability();
  CHECK(f.update(Eigen::Vector3d(1.0, 0, 0), 1.0, 0.02, 11.34, 0.05, c) == GateResult::kRejected);
  CHECK((f.position_at(1.0, c) - before).norm() < 1e-12);
  DOUBLES_EQUAL(mu, f.steady_probability(), 1e-12);
}
