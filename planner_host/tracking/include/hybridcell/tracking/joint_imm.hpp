// Interacting multiple model (IMM) estimator of one joint's 3-D position: two constant-velocity
// Kalman filters (JointFilter) that differ only in their process noise, a "steady" one (a trunk
// walking at constant speed, a foot planted, a guard held) and a "manoeuvre" one (a step's swing,
// a punch), mixed at every measurement after Blom and Bar-Shalom's IMM (IEEE TAC 33(8), 1988)
// with a Markov switch between them. One constant-velocity filter must choose one process noise
// for both regimes: low, it lags every swing; high, it passes the sensor noise through while the
// joint is steady. The IMM weights each model by how well it has predicted the measurements, so
// it smooths hard in steady phases and follows fast in manoeuvres.
//
// Both models share the state time. Covariances stay isotropic (one 2x2 per-axis matrix per
// model): the mixing spread term is averaged over the three axes, an approximation that keeps
// the cost at a few dozen flops per update. Out-of-sequence measurements are handled as in
// JointFilter (retrodicted against the state, never rewound).
//
// Units: m, m/s, s. No allocation, no exceptions.
#pragma once

#include <array>

#include <Eigen/Core>

#include "hybridcell/tracking/joint_filter.hpp"

namespace hybridcell::tracking {

// The two models must differ in accel_psd only (the coasting settings are the steady model's).
struct JointImmConfig {
  JointFilterConfig steady;          // low process noise
  JointFilterConfig manoeuvre;       // high process noise
  double switch_probability = 0.05;  // per measurement, of moving from one model to the other
  double steady_prior = 0.5;         // model probability of `steady` at (re)initialisation
};

class JointImm {
 public:
  void initialise(const Eigen::Vector3d& position, double sigma_m, double t_s,
                  const JointImmConfig& config);
  bool initialised() const { return models_[0].initialised(); }
  void predict(double t_s, const JointImmConfig& config);
  // Gated on the manoeuvre model (the wider one), as JointFilter::update; on acceptance the
  // models are mixed, updated and re-weighted by their likelihoods. Call predict(t) first when
  // the measurement is newer than the state.
  [[nodiscard]] GateResult update(const Eigen::Vector3d& z, double t_meas_s, double sigma_m,
                                  double gate_chi2, double gate_floor_m,
                                  const JointImmConfig& config);

  // Probability-weighted mean of the models at `t_s`, and its 1-sigma per axis (the models'
  // variances plus their spread).
  Eigen::Vector3d position_at(double t_s, const JointImmConfig& config) const;
  double position_sigma_at(double t_s, const JointImmConfig& config) const;
  // Both at once (one extrapolation per model instead of three).
  void estimate_at(double t_s, const JointImmConfig& config, Eigen::Vector3d* position,
                   double* sigma_m) const;
  double last_measured() const { return models_[0].last_measured(); }
  double steady_probability() const { return mu_[0]; }

 private:
  void mix(const JointImmConfig& config);

  std::array<JointFilter, 2> models_{};  // [0] steady, [1] manoeuvre
  std::array<double, 2> mu_{0.5, 0.5};
};

}  // namespace hybridcell::tracking
