#include "hybridcell/motion/robot_plan_window.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hybridcell::motion {

namespace {

struct RateModel {
  double r0 = 1.0, target = 1.0, k = 0.0;  // start rate, final rate, ramp per second
  double ramp_s = 0.0, ramp_path_s = 0.0;  // wall and path time until the target is reached
};

RateModel rate_model(const PlanWindowConfig& c) {
  RateModel m;
  if (c.ramp_per_s > 0 && std::isfinite(c.ramp_per_s)) {
    m.target = std::clamp(std::isfinite(c.rate_target) ? c.rate_target : 1.0, 0.1, 1.0);
    m.r0 = std::clamp(c.path_rate, 0.0, m.target);
    m.k = c.ramp_per_s;
    m.ramp_s = (m.target - m.r0) / m.k;
    m.ramp_path_s = m.r0 * m.ramp_s + 0.5 * m.k * m.ramp_s * m.ramp_s;
  } else {
    m.r0 = m.target = std::clamp(c.path_rate, 0.1, 1.0);
  }
  return m;
}

}  // namespace

double window_path_advance(const PlanWindowConfig& config, double wall_s) {
  const RateModel m = rate_model(config);
  const double t = std::max(0.0, wall_s);
  if (m.k == 0.0 || t >= m.ramp_s) return m.ramp_path_s + m.target * (t - m.ramp_s);
  return m.r0 * t + 0.5 * m.k * t * t;
}

double window_wall_time(const PlanWindowConfig& config, double path_advance_s) {
  const RateModel m = rate_model(config);
  const double s = std::max(0.0, path_advance_s);
  if (m.k == 0.0 || s >= m.ramp_path_s) return m.ramp_s + (s - m.ramp_path_s) / m.target;
  return (-m.r0 + std::sqrt(m.r0 * m.r0 + 2.0 * m.k * s)) / m.k;
}

bool robot_plan_window(const TimedPath& path, double progress_s, std::uint64_t now_us,
                       std::uint32_t plan_id, const PlanWindowConfig& config,
                       protocol::RobotPlan* out) {
  *out = protocol::RobotPlan{};
  out->plan_id = plan_id;
  out->start_time_us = now_us;
  if (path.empty() || !std::isfinite(progress_s) || path.joint_count < 1 ||
      path.joint_count > protocol::kMaxJoints || config.max_points < 2 ||
      config.max_points > protocol::kMaxWaypoints || !(config.horizon_s > 0) ||
      !std::isfinite(config.horizon_s) || !(config.lead_s >= 0) || config.lead_s > 1.0 ||
      !std::isfinite(config.path_rate) || std::isnan(config.end_s)) {
    return false;
  }
  out->joint_count = static_cast<std::uint8_t>(path.joint_count);
  const double path_end = std::clamp(config.end_s, 0.0, path.duration_s());
  const double progress = std::clamp(progress_s, 0.0, path_end);
  // Before now the robot moved at (at least 0.1 x) its present rate; after now, the model.
  const double rate = std::clamp(config.path_rate, 0.1, 1.0);
  const double end = std::min(progress + window_path_advance(config, config.horizon_s), path_end);
  // At (or past) the end the robot holds: one waypoint, the final posture.
  const double start = end - progress < 1e-6 ? progress : std::max(0.0, progress - config.lead_s);
  const double lead_wall_s = (progress - start) / rate;
  const auto lead_us = static_cast<std::uint64_t>(std::llround(lead_wall_s * 1e6));
  out->start_time_us = now_us > lead_us ? now_us - lead_us : 0;
  // A window that reaches the path's end closes with an explicit hold of the final posture
  // (safety_mcu reads nothing into a plan beyond its last waypoint); past the end (or on a
  // single-sample path) the window is that hold alone.
  const bool ends = end >= path_end - 1e-9;
  const std::size_t count = end - start < 1e-6 ? 1 : config.max_points - (ends ? 1 : 0);
  JointArray q{};
  for (std::size_t w = 0; w < count; ++w) {
    const double t = count == 1 ? start
                                : start + (end - start) * static_cast<double>(w) /
                                              static_cast<double>(count - 1);
    (void)path.sample(t, &q);
    protocol::Waypoint& wp = out->waypoints[w];
    const double wall = t < progress ? (t - start) / rate
                                     : lead_wall_s + window_wall_time(config, t - progress);
    wp.t_offset_us = static_cast<std::uint32_t>(std::llround(wall * 1e6));
    for (std::size_t j = 0; j < path.joint_count; ++j) wp.q[j] = static_cast<float>(q[j]);
  }
  std::size_t n = count;
  if (ends) {
    protocol::Waypoint& hold = out->waypoints[n];
    hold = out->waypoints[n - 1];
    hold.t_offset_us += static_cast<std::uint32_t>(std::llround(kFinalHoldS * 1e6));
    ++n;
  }
  out->waypoint_count = static_cast<std::uint8_t>(n);
  return true;
}

double progress_from_q(const TimedPath& path, const JointArray& q, double hint_s, double back_s,
                       double ahead_s, double* distance_rad) {
  const double hint = std::clamp(std::isfinite(hint_s) ? hint_s : 0.0, 0.0, path.duration_s());
  if (distance_rad != nullptr) *distance_rad = INFINITY;
  if (path.empty()) return hint;
  const double lo = std::max(0.0, hint - std::max(back_s, 0.0));
  const double hi = std::min(path.duration_s(), hint + std::max(ahead_s, 0.0));
  // Nearest point of each segment in the window (Euclidean projection, measured in max-norm).
  // A pick descends and lifts (a place inserts and retreats) through the same postures, so
  // several path times fit one posture: take the earliest at or after the hint that is within
  // kTie of the best there, and go back before the hint only when that is clearly (kBack)
  // nearer. Both margins sit above the IK tolerance between two passes of one line.
  constexpr double kTie = 2e-3, kBack = 5e-3;
  const auto first = static_cast<std::size_t>(std::max<std::ptrdiff_t>(
      0, (std::lower_bound(path.t_s.begin(), path.t_s.end(), lo) - path.t_s.begin()) - 1));
  const auto visit = [&](auto&& fn) {
    for (std::size_t i = first; i + 1 < path.t_s.size() && path.t_s[i] <= hi; ++i) {
      const JointArray& a = path.q[i];
      const JointArray& b = path.q[i + 1];
      double num = 0, den = 0;
      for (std::size_t j = 0; j < path.joint_count; ++j) {
        num += (q[j] - a[j]) * (b[j] - a[j]);
        den += (b[j] - a[j]) * (b[j] - a[j]);
      }
      const double u = den > 0 ? std::clamp(num / den, 0.0, 1.0) : 0.0;
      const double t = std::clamp(path.t_s[i] + u * (path.t_s[i + 1] - path.t_s[i]), lo, hi);
      JointArray p{};
      (void)path.sample(t, &p);
      double d = 0;
      for (std::size_t j = 0; j < path.joint_count; ++j) d = std::max(d, std::abs(p[j] - q[j]));
      fn(t, d);
    }
  };
  double fwd_min = INFINITY, back_min = INFINITY;
  visit([&](double t, double d) {
    (t >= hint ? fwd_min : back_min) = std::min(t >= hint ? fwd_min : back_min, d);
  });
  double fwd_t = INFINITY, fwd_d = INFINITY, back_t = -std::numeric_limits<double>::infinity(),
         back_d = INFINITY;
  visit([&](double t, double d) {
    if (t >= hint && d <= fwd_min + kTie && t < fwd_t) fwd_t = t, fwd_d = d;
    if (t < hint && d <= back_min + kTie && t > back_t) back_t = t, back_d = d;
  });
  const bool back = back_d + kBack < fwd_d;
  const double best_t = back ? back_t : (std::isfinite(fwd_t) ? fwd_t : hint);
  const double best_d = back ? back_d : fwd_d;
  if (distance_rad != nullptr) *distance_rad = best_d;
  return best_t;
}

}  // namespace hybridcell::motion
