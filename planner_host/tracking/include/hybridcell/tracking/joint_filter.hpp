// Constant-velocity Kalman filter for one joint's 3-D position.
//
// Process and measurement noise are isotropic, so the three axes share one 2x2 covariance
// (position, velocity) and the filter costs a handful of flops per update. Measurements may be
// older than the state (unsynchronised sensors with different latencies): such an
// out-of-sequence measurement is applied against the state retrodicted with H = [1, -lag] and its
// noise inflated by the process noise over the lag, an approximation of Bar-Shalom's
// one-step OOSM update that never rewinds the state.
//
// Units: m, m/s, s. No allocation, no exceptions.
#pragma once

#include <Eigen/Core>

namespace hybridcell::tracking {

struct JointFilterConfig {
  double accel_psd = 4.0;        // white-acceleration spectral density q, m^2/s^3
  double initial_sigma_v = 1.0;  // velocity uncertainty at initialisation, m/s
  // Unmeasured for longer than this, the velocity decays (time constant below) so an occluded
  // joint does not fly off along a stale velocity.
  double coast_after_s = 0.1;
  double coast_tau_s = 0.2;
};

enum class GateResult : unsigned char { kAccepted, kRejected };

class JointFilter {
 public:
  void initialise(const Eigen::Vector3d& position, double sigma_m, double t_s,
                  const JointFilterConfig& config);
  bool initialised() const { return initialised_; }

  // Advances the state to `t_s` (no-op if t_s is not later than the state time).
  void predict(double t_s, const JointFilterConfig& config);

  // Mahalanobis distance squared (3 dof) of measurement `z` taken at `t_meas_s` (<= state
  // time) with noise sigma `sigma_m`, plus the innovation variance it used.
  double mahalanobis2(const Eigen::Vector3d& z, double t_meas_s, double sigma_m,
                      const JointFilterConfig& config, double* innovation_var = nullptr) const;

  // Gates and, if within `gate_chi2`, applies the measurement. Call predict(t) first when the
  // measurement is newer than the state. `gate_floor_m` widens the gate so an overconfident
  // filter cannot lock itself out of a fast but real motion.
  [[nodiscard]] GateResult update(const Eigen::Vector3d& z, double t_meas_s, double sigma_m,
                                  double gate_chi2, double gate_floor_m,
                                  const JointFilterConfig& config);

  Eigen::Vector3d position() const { return p_; }
  Eigen::Vector3d velocity() const { return v_; }
  // Position at `t_s` extrapolated as predict() would (constant velocity, decaying once the
  // joint has coasted unmeasured), without changing the state.
  Eigen::Vector3d position_at(double t_s, const JointFilterConfig& config) const;
  double position_sigma() const;  // 1-sigma per axis, m
  // 1-sigma per axis after predicting to `t_s` (grows with the process noise).
  double position_sigma_at(double t_s, const JointFilterConfig& config) const;
  double time() const { return t_; }
  double last_measured() const { return last_measured_; }

 private:
  friend class JointImm;  // mixes the states of its models (joint_imm.cpp)
  bool initialised_ = false;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero();
  double ppp_ = 0, ppv_ = 0, pvv_ = 0;  // shared per-axis covariance
  double t_ = 0;
  double last_measured_ = 0;
};

}  // namespace hybridcell::tracking
