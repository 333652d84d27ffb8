#include "hybridcell/safety/speed_scaling.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hybridcell::safety {
namespace {

// Integral over [x0, x1] of min(f, g) for f, g linear with the given end values.
double integral_of_min(double x0, double x1, double f0, double f1, double g0, double g1) {
  const double w = x1 - x0;
  if (!(w > 0)) return 0;
  const double d0 = f0 - g0, d1 = f1 - g1;
  if (d0 <= 0 && d1 <= 0) return 0.5 * w * (f0 + f1);
  if (d0 >= 0 && d1 >= 0) return 0.5 * w * (g0 + g1);
  const double u = d0 / (d0 - d1);  // where they cross, in (0, 1)
  const double xc = x0 + u * w, vc = f0 + u * (f1 - f0);
  const double lo0 = std::min(f0, g0), lo1 = std::min(f1, g1);
  return 0.5 * (xc - x0) * (lo0 + vc) + 0.5 * (x1 - xc) * (vc + lo1);
}

}  // namespace

SpeedScaling::SpeedScaling(const RobotModel& model, const SpeedScalingConfig& config,
                           const SeparationConfig& separation, const RolloutConfig& rollout,
                           const SpeedEnvelopeConfig& tolerance, double speed_cap)
    : model_(model),
      config_(config),
      separation_(separation),
      rollout_(rollout),
      speed_cap_(speed_cap) {
  min_pct_ = static_cast<std::uint8_t>(
      std::clamp(std::ceil(config.min_fraction * 100.0 - 1e-9), 1.0, 100.0));
  ramp_per_s_ = 1.0 / std::max(config.override_ramp_s, 1e-3);
  // Braking from lambda x the largest plausible speed of every joint: no state the monitor
  // accepts is faster (MonitorConfig::speed_tolerance), no plan it uses is either.
  for (std::size_t p = 0; p <= 100; ++p) {
    JointVector v{};
    for (std::size_t j = 0; j < model.joint_count; ++j) {
      v[j] = static_cast<double>(p) / 100.0 * speed_cap * model.joints[j].max_speed_rad_s;
    }
    braking_s_[p] = braking_time_s(model, v);
    verified_[p] = verified_rate(model, tolerance, static_cast<double>(p) / 100.0);
  }
  // Between two whole percents r / T_b(r) >= (p - 1) / T_b(p) (T_b never falls with the
  // speed); below 1 % T_b is linear in r (both its terms are, below the table's first point),
  // so the ratio there is that at 1 %.
  double slowest = braking_s_[1] > 0 ? 0.01 / braking_s_[1] : 1.0;
  for (std::size_t p = 2; p <= 100; ++p) {
    if (braking_s_[p] > 0) {
      slowest = std::min(slowest, static_cast<double>(p - 1) / 100.0 / braking_s_[p]);
    }
  }
  slowest_brake_per_s_ = std::isfinite(slowest) ? slowest : 1.0;
  for (std::size_t j = 0; j < model.joint_count; ++j) {
    tool_lever_m_[j] = model.lever_m[j][model.joint_count];  // the longest lever of joint j
  }
}

namespace {

// The rate bound of lambda over the roll-out's time (speed_scaling.hpp), and the pieces
// [s0, s1] of [T_r, T_e] on which it is linear and non-increasing: a stop taking effect in a
// piece starts braking from at most its rate at s0.
struct Profile {
  double tr = 0, h0 = 1, h1 = 1, l = 1, rho = 4, te = 0;
  std::size_t count = 0;
  std::array<double, kPlanRampPieces + 3> at{};  // piece ends: at[0] = T_r ... at[count] = T_e
  double rate(double t) const {
    return std::min(1.0, std::max(l, std::min(h0, h1 - rho * (t - tr))));
  }
};

Profile profile(double tr, double h0, double h1, double l, double rho, double lookahead,
                std::size_t pieces) {
  Profile p;
  p.tr = tr;
  p.l = std::clamp(l, 0.0, 1.0);
  p.h0 = std::clamp(h0, 0.0, 1.0);
  p.h1 = h1;
  p.rho = rho;
  // From t_l on the rate is at most l (a raise may be in force at once); the robot surely
  // runs at lambda from max(T_r, t_l); a stop the next cycle then asks for is in force T_r later.
  const double tl = p.h0 <= p.l ? 0.0 : tr + std::max(0.0, (p.h1 - p.l) / rho);
  p.te = std::max(tr, tl) + tr + std::max(lookahead, 0.0);
  const double ta = std::clamp(tr + (p.h1 - p.h0) / rho, tr, p.te);  // decay below h0 begins
  const double tb = std::clamp(tl, ta, p.te);                        // ... and ends at l
  std::size_t n = 0;
  p.at[n] = tr;
  const auto push = [&](double t) {
    if (t > p.at[n] + 1e-9) p.at[++n] = t;
  };
  push(ta);
  pieces = std::clamp<std::size_t>(pieces, 1, kPlanRampPieces);
  for (std::size_t i = 1; i <= pieces; ++i) {
    push(ta + (tb - ta) * static_cast<double>(i) / static_cast<double>(pieces));
  }
  push(p.te);
  p.count = n;
  return p;
}

}  // namespace

void SpeedScaling::path_speed(const protocol::RobotPlan& plan, const Rollout& r,
                              ScalingInput* in) const {
  in->has_path_speed = true;
  in->path_speed_rad_s = JointVector{};
  const std::size_t n = std::min<std::size_t>(plan.waypoint_count, protocol::kMaxWaypoints);
  for (std::size_t w = 1; w < n; ++w) {
    const double t0 = static_cast<double>(plan.start_time_us + plan.waypoints[w - 1].t_offset_us);
    const double t1 = static_cast<double>(plan.start_time_us + plan.waypoints[w].t_offset_us);
    if (t1 <= r.plan_from_us) continue;
    const double dt = (t1 - t0) * 1e-6;
    for (std::size_t j = 0; j < model_.joint_count; ++j) {
      const double cap = speed_cap_ * model_.joints[j].max_speed_rad_s;
      const double dq = std::abs(static_cast<double>(plan.waypoints[w].q[j]) -
                                 static_cast<double>(plan.waypoints[w - 1].q[j]));
      const double v = dt > 0 ? std::min(dq / dt, cap) : cap;
      in->path_speed_rad_s[j] = std::max(in->path_speed_rad_s[j], v);
    }
  }
}

double SpeedScaling::plan_brake_s(double rate, const ScalingInput& in) const {
  if (!in.has_path_speed) {
    const double pct = std::ceil(std::clamp(rate, 0.0, 1.0) * 100.0 - 1e-9);
    return braking_s_[static_cast<std::size_t>(std::clamp(pct, 0.0, 100.0))];
  }
  // The measured velocity may differ from rate x planned by the plan velocity tolerance.
  JointVector v{};
  for (std::size_t j = 0; j < model_.joint_count; ++j) {
    v[j] = std::min(rate * in.path_speed_rad_s[j] + rollout_.plan_velocity_tolerance_rad_s,
                    speed_cap_ * model_.joints[j].max_speed_rad_s);
  }
  return braking_time_s(model_, v);
}

double SpeedScaling::plan_advance_s(std::uint8_t pct, const ScalingInput& in,
                                    double* horizon) const {
  const Profile p = profile(in.reaction_s, in.rate_bound, in.rate_schedule, verified_[pct],
                            ramp_per_s_, config_.lookahead_s, kPlanRampPieces);
  // A stop taking effect at s advances the path by the rate's integral I(s), then by at most
  // r(s) T_b(r(s)) while braking, and stands by s + T_b(r(s)). On a piece, with T_b(r(s)) <=
  // T_b(r0): I(s0) + r0 u - rho' u^2 / 2 + (r0 - rho' u) T_b(r0) (rho' the piece's slope) is
  // largest where the rate is rho' T_b(r0), clamped to the piece. Up to T_r: rate <= rate(0).
  double integral = p.tr * p.rate(0.0);
  double advance = 0;
  *horizon = in.stop_horizon_s;
  for (std::size_t i = 0; i < p.count; ++i) {
    const double s0 = p.at[i], s1 = p.at[i + 1];
    const double r0 = p.rate(s0), r1 = p.rate(s1);
    const double tb = plan_brake_s(r0, in);
    const double slope = s1 > s0 ? (r0 - r1) / (s1 - s0) : 0.0;
    double best = integral + 0.5 * (r0 + r1) * (s1 - s0) + r1 * tb;  // at s1
    if (slope > 0) {
      const double r = std::clamp(slope * tb, r1, r0);
      best = std::max(best, integral + (r0 * r0 - r * r) / (2.0 * slope) + r * tb);
    }
    advance = std::max(advance, best);
    *horizon = std::max(*horizon, s1 + tb);
    integral += 0.5 * (r0 + r1) * (s1 - s0);
  }
  *horizon = std::max(*horizon, rollout_.min_horizon_s);
  return advance;  // min_horizon_s is a time horizon: the stop roll-out's H_stop carries it
}

double SpeedScaling::worst_case_excess_m(std::uint8_t pct, const ScalingInput& in,
                                         const RobotState& s, const Rollout& stop,
                                         double* horizon) const {
  const Profile p = profile(in.reaction_s, in.rate_bound, in.rate_schedule, verified_[pct],
                            ramp_per_s_, config_.lookahead_s, kRampPieces);
  const double tr = p.tr;
  // Per joint and direction (0: +q, 1: -q): up to T_r the stop roll-out's reaction phase
  // (rollout.cpp reach_max), then speed U <= min(rate x vcap, vr): without a plan the program
  // is assumed not to speed a joint up beyond what the reaction phase allows (the prediction;
  // the stop roll-out itself, which V(lambda) contains, needs no such assumption).
  std::array<std::array<double, kMaxRobotJoints>, 2> x{}, vr{}, vcap{}, far{};
  for (std::size_t j = 0; j < model_.joint_count; ++j) {
    const JointModel& jm = model_.joints[j];
    const double a = jm.max_accel_rad_s2;
    for (std::size_t dir = 0; dir < 2; ++dir) {
      const double q = dir == 0 ? s.q[j] : -s.q[j];
      const double v0 = dir == 0 ? s.qd[j] : -s.qd[j];
      vcap[dir][j] = std::max(jm.max_speed_rad_s, std::abs(v0));
      const double t1 = std::clamp((vcap[dir][j] - v0) / a, 0.0, tr);
      vr[dir][j] = std::min(v0 + a * tr, vcap[dir][j]);
      x[dir][j] = q + v0 * t1 + 0.5 * a * t1 * t1 + vcap[dir][j] * (tr - t1);
      far[dir][j] = x[dir][j];
    }
  }
  // A stop taking effect in piece [s0, s1]: from at most min(rate(s0) vcap, vr) per joint,
  // within T_b of those speeds; the position has no interior maximum, so it is at most
  // max(X(s0), X(s1)) plus the braking travel.
  *horizon = in.stop_horizon_s;
  JointVector speed{};
  std::array<std::array<double, kMaxRobotJoints>, 2> u{}, x1{};
  for (std::size_t i = 0; i < p.count; ++i) {
    const double s0 = p.at[i], s1 = p.at[i + 1];
    const double r0 = p.rate(s0), r1 = p.rate(s1);
    for (std::size_t j = 0; j < model_.joint_count; ++j) {
      speed[j] = 0;
      for (std::size_t dir = 0; dir < 2; ++dir) {
        const double c = vcap[dir][j], v = vr[dir][j];
        x1[dir][j] = x[dir][j] + integral_of_min(s0, s1, r0 * c, r1 * c, v, v);
        u[dir][j] = std::min(r0 * c, v);
        speed[j] = std::max(speed[j], u[dir][j]);
      }
    }
    const double tb = braking_time_s(model_, speed);
    *horizon = std::max(*horizon, s1 + tb);
    for (std::size_t j = 0; j < model_.joint_count; ++j) {
      const double d = model_.joints[j].max_decel_rad_s2;
      for (std::size_t dir = 0; dir < 2; ++dir) {
        const double v = u[dir][j];
        const double brake = v > 0 ? std::max(v * v / (2.0 * d), 0.5 * v * tb) : 0.0;
        far[dir][j] = std::max(far[dir][j], std::max(x[dir][j], x1[dir][j]) + brake);
        x[dir][j] = x1[dir][j];
      }
    }
  }
  *horizon = std::max(*horizon, rollout_.min_horizon_s);
  const std::size_t last = stop.stop_interval_count - 1;
  double excess = 0;
  for (std::size_t j = 0; j < model_.joint_count; ++j) {
    const double hi = stop.postures[last][j] + stop.intervals[last].pad_rad[j];
    const double lo = stop.postures[last][j] - stop.intervals[last].pad_rad[j];
    const double e = std::max({far[0][j] - hi, lo + far[1][j], 0.0});
    excess += e * (tool_lever_m_[j] + in.payload_reach_m);
  }
  return excess;
}

double SpeedScaling::required_m(double horizon, const ScalingInput& in) const {
  return approach_distance_m(separation_, std::max(in.data_age_s, 0.0) + horizon) +
         effective_tracking_uncertainty_m(separation_, in.reported_uncertainty_m) +
         separation_.robot_uncertainty_m;
}

double SpeedScaling::plan_extension_to_us(const ScalingInput& in, const Rollout& r) const {
  double h = 0;
  const double a = std::max(plan_advance_s(min_pct_, in, &h), plan_advance_s(100, in, &h));
  return r.plan_last_us + a * 1e6;
}

double SpeedScaling::least_required_m(const ScalingInput& in) const {
  return required_m(std::max(in.stop_horizon_s, rollout_.min_horizon_s), in);  // H >= H_stop
}

ScaledCheck SpeedScaling::check(std::uint8_t pct, const ScalingInput& in, const RobotState& s,
                                const Rollout& r, const SeparationResult& sep,
                                const SeparationPrefix& prefix) const {
  pct = std::clamp<std::uint8_t>(pct, 1, 100);
  ScaledCheck c;
  c.gap_m = -std::numeric_limits<double>::infinity();
  if (r.source == RolloutSource::kPlan) {
    c.advance_s = plan_advance_s(pct, in, &c.horizon_s);
    c.required_m = required_m(c.horizon_s, in);
    const double need_us = r.plan_last_us + c.advance_s * 1e6;
    std::size_t k = 0;
    while (k < r.interval_count && r.posture_time_us[k + 1] < need_us) ++k;  // <= 32 steps
    // Beyond the extension (the plan ends, or it was not extended so far), or beyond where the
    // search stopped below every requirement: not shown to pass.
    if (k >= r.interval_count || k >= prefix.complete) return c;
    c.gap_m = prefix.min_through[k];
  } else {
    if (r.stop_interval_count == 0) return c;
    // The stop roll-out's gap, exact unless the search stopped below the floor (then it is
    // above the true gap and below every requirement: every lambda fails, as it must).
    c.gap_m = sep.min_gap_m - worst_case_excess_m(pct, in, s, r, &c.horizon_s);
    c.required_m = required_m(c.horizon_s, in);
  }
  c.pass = c.gap_m >= c.required_m;
  return c;
}

void SpeedScaling::search(const ScalingInput& in, const RobotState& s, const Rollout& r,
                          const SeparationResult& sep, const SeparationPrefix& prefix,
                          ScalingResult* out) const {
  out->probes = 0;
  const auto probe = [&](std::uint8_t pct) {
    ++out->probes;
    return check(pct, in, s, r, sep, prefix);
  };
  const auto take = [&](const ScaledCheck& c, std::uint8_t pct) {
    out->allowed_pct = pct;
    out->gap_m = c.gap_m;
    out->required_m = c.required_m;
    out->horizon_s = c.horizon_s;
  };
  out->floor_clearance_m = -std::numeric_limits<double>::infinity();
  const ScaledCheck full = probe(100);
  if (full.pass) {
    out->floor_clearance_m = full.gap_m - full.required_m;
    return take(full, 100);
  }
  const ScaledCheck least = min_pct_ < 100 ? probe(min_pct_) : full;
  if (!least.pass) return take(least, 0);
  out->floor_clearance_m = least.gap_m - least.required_m;
  // lo passes, hi does not; the result always passed its probe.
  std::uint8_t lo = min_pct_, hi = 100;
  ScaledCheck best = least;
  for (std::size_t it = 0; it < kScalingMaxIterations && hi - lo > 1; ++it) {
    const auto mid = static_cast<std::uint8_t>((lo + hi) / 2);
    const ScaledCheck c = probe(mid);
    if (c.pass) {
      lo = mid;
      best = c;
    } else {
      hi = mid;
    }
  }
  take(best, lo);
}

FractionCommand::FractionCommand(const SpeedScalingConfig& config) : config_(config) {
  min_pct_ = static_cast<std::uint8_t>(
      std::clamp(std::ceil(config.min_fraction * 100.0 - 1e-9), 1.0, 100.0));
}

std::uint8_t FractionCommand::update(std::uint8_t allowed_pct, std::uint64_t now_us) {
  const double dt =
      have_time_ && now_us > last_us_ ? static_cast<double>(now_us - last_us_) * 1e-6 : 0.0;
  have_time_ = true;
  last_us_ = now_us;
  if (allowed_pct == 0) {
    fraction_ = 0;
    rising_ = false;
    pct_ = 0;
    return 0;
  }
  const double allowed = static_cast<double>(std::min<std::uint8_t>(allowed_pct, 100)) / 100.0;
  // After a STOP (its hold time has debounced it) the robot starts from standstill under the
  // controller's own ramp: at what is allowed.
  if (fraction_ <= 0) fraction_ = allowed;
  if (allowed < fraction_) {
    fraction_ = allowed;  // at once
    rising_ = false;
  } else {
    // A rise starts only past the hysteresis (or to full speed), then goes on at the rate
    // limit until it reaches what is allowed.
    if (!rising_ && (allowed >= fraction_ + config_.hysteresis - 1e-9 ||
                     (allowed_pct >= 100 && fraction_ < 1.0))) {
      rising_ = true;
    }
    if (rising_) {
      fraction_ = std::min(allowed, fraction_ + config_.rise_per_s * dt);
      if (fraction_ >= allowed) rising_ = false;
    }
  }
  const double pct = std::floor(fraction_ * 100.0 + 1e-9);
  pct_ = static_cast<std::uint8_t>(
      std::clamp(pct, static_cast<double>(min_pct_), static_cast<double>(allowed_pct)));
  return pct_;
}

}  // namespace hybridcell::safety
