#include "hybridcell/tracking/joint_imm.hpp"

#include <algorithm>
#include <cmath>

namespace hybridcell::tracking {
namespace {

const JointFilterConfig& model_config(std::size_t m, const JointImmConfig& c) {
  return m == 0 ? c.steady : c.manoeuvre;
}

}  // namespace

void JointImm::initialise(const Eigen::Vector3d& position, double sigma_m, double t_s,
                          const JointImmConfig& config) {
  for (std::size_t m = 0; m < 2; ++m)
    models_[m].initialise(position, sigma_m, t_s, model_config(m, config));
  mu_ = {config.steady_prior, 1 - config.steady_prior};
}

void JointImm::predict(double t_s, const JointImmConfig& config) {
  for (std::size_t m = 0; m < 2; ++m) models_[m].predict(t_s, model_config(m, config));
}

void JointImm::mix(const JointImmConfig& config) {
  const double p = config.switch_probability;
  // c[j] = sum_i p(i -> j) mu[i]; w[i][j] = p(i -> j) mu[i] / c[j].
  const std::array<double, 2> c = {(1 - p) * mu_[0] + p * mu_[1], p * mu_[0] + (1 - p) * mu_[1]};
  const std::array<std::array<double, 2>, 2> w = {
      {{(1 - p) * mu_[0] / c[0], p * mu_[1] / c[0]}, {p * mu_[0] / c[1], (1 - p) * mu_[1] / c[1]}}};
  // The models' difference, once: each mixed state is model 0 plus a share of it.
  const Eigen::Vector3d dp = models_[1].p_ - models_[0].p_;
  const Eigen::Vector3d dv = models_[1].v_ - models_[0].v_;
  const double dpp = dp.squaredNorm() / 3, dpv = dp.dot(dv) / 3, dvv = dv.squaredNorm() / 3;
  const JointFilter m0 = models_[0];
  const JointFilter& m1 = models_[1];
  for (std::size_t j = 0; j < 2; ++j) {
    const double a = w[j][0], b = w[j][1];
    JointFilter& out = models_[j];
    out.p_ = m0.p_ + b * dp;
    out.v_ = m0.v_ + b * dv;
    // Sum of w_i (P_i + spread_i); the spread of two means is a*b times their difference,
    // averaged over the axes (the covariances are isotropic).
    out.ppp_ = a * m0.ppp_ + b * m1.ppp_ + a * b * dpp;
    out.ppv_ = a * m0.ppv_ + b * m1.ppv_ + a * b * dpv;
    out.pvv_ = a * m0.pvv_ + b * m1.pvv_ + a * b * dvv;
  }
  mu_ = c;
}

GateResult JointImm::update(const Eigen::Vector3d& z, double t_meas_s, double sigma_m,
                            double gate_chi2, double gate_floor_m, const JointImmConfig& config) {
  const JointFilter& wide = models_[1];
  const double lag = std::max(0.0, wide.t_ - t_meas_s);
  const double d2_wide = wide.mahalanobis2(z, t_meas_s, sigma_m, config.manoeuvre);
  if (d2_wide > gate_chi2 && (z - (wide.p_ - wide.v_ * lag)).norm() > gate_floor_m) {
    return GateResult::kRejected;
  }
  mix(config);
  std::array<double, 2> d2{};
  std::array<double, 2> s{};
  for (std::size_t m = 0; m < 2; ++m) {
    d2[m] = models_[m].mahalanobis2(z, t_meas_s, sigma_m, model_config(m, config), &s[m]);
    // The gate above already admitted the measurement for the whole estimator.
    (void)models_[m].update(z, t_meas_s, sigma_m, 1e300, 0.0, model_config(m, config));
  }
  // Only the ratio of the two Gaussian likelihoods (3-D, variances s) matters:
  // L1 / L0 = exp(-(d2_1 - d2_0) / 2) * (s0 / s1)^1.5, clamped so exp() stays finite.
  const double q = s[0] / s[1];
  const double ratio =
      std::exp(std::clamp(-0.5 * (d2[1] - d2[0]), -200.0, 200.0)) * q * std::sqrt(q);
  const double total = mu_[0] + ratio * mu_[1];
  if (total > 0 && std::isfinite(total)) mu_ = {mu_[0] / total, ratio * mu_[1] / total};
  // Neither model is ever ruled out: a floor keeps the switch able to happen.
  mu_[0] = std::clamp(mu_[0], 1e-3, 1 - 1e-3);
  mu_[1] = 1 - mu_[0];
  return GateResult::kAccepted;
}

Eigen::Vector3d JointImm::position_at(double t_s, const JointImmConfig& config) const {
  // The models share the state time, the last measurement and the coasting settings, so the
  // extrapolation is linear in (p, v): the mean of the extrapolated models is the extrapolated
  // mean state, one extrapolation instead of two (association calls this per joint and track).
  JointFilter mean = models_[0];
  mean.p_ = mu_[0] * models_[0].p_ + mu_[1] * models_[1].p_;
  mean.v_ = mu_[0] * models_[0].v_ + mu_[1] * models_[1].v_;
  return mean.position_at(t_s, config.steady);
}

double JointImm::position_sigma_at(double t_s, const JointImmConfig& config) const {
  Eigen::Vector3d mean;
  double sigma = 0;
  estimate_at(t_s, config, &mean, &sigma);
  return sigma;
}

void JointImm::estimate_at(double t_s, const JointImmConfig& config, Eigen::Vector3d* position,
                           double* sigma_m) const {
  const Eigen::Vector3d p0 = models_[0].position_at(t_s, config.steady);
  const Eigen::Vector3d p1 = models_[1].position_at(t_s, config.manoeuvre);
  const Eigen::Vector3d mean = mu_[0] * p0 + mu_[1] * p1;
  const double s0 = models_[0].position_sigma_at(t_s, config.steady);
  const double s1 = models_[1].position_sigma_at(t_s, config.manoeuvre);
  *position = mean;
  *sigma_m = std::sqrt(mu_[0] * (s0 * s0 + (p0 - mean).squaredNorm() / 3) +
                       mu_[1] * (s1 * s1 + (p1 - mean).squaredNorm() / 3));
}

}  // namespace hybridcell::tracking
