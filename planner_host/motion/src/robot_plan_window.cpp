#include "hybridcell/motion/robot_plan_window.hpp"

#include <algorithm>
#include <cmath>

namespace hybridcell::motion {

bool robot_plan_window(const TimedPath& path, double progress_s, std::uint64_t now_us,
                       std::uint32_t plan_id, const PlanWindowConfig& config,
                       protocol::RobotPlan* out) {
  *out = protocol::RobotPlan{};
  out->plan_id = plan_id;
  out->start_time_us = now_us;
  if (path.empty() || !std::isfinite(progress_s) || path.joint_count < 1 ||
      path.joint_count > protocol::kMaxJoints || config.max_points < 2 ||
      config.max_points > protocol::kMaxWaypoints || !(config.horizon_s > 0) ||
      !std::isfinite(config.horizon_s) || !(config.lead_s >= 0) || config.lead_s > 1.0) {
    return false;
  }
  out->joint_count = static_cast<std::uint8_t>(path.joint_count);
  const double progress = std::clamp(progress_s, 0.0, path.duration_s());
  const double end = std::min(progress + config.horizon_s, path.duration_s());
  // At (or past) the end the robot holds: one waypoint, the final posture.
  const double start = end - progress < 1e-6 ? progress : std::max(0.0, progress - config.lead_s);
  const auto lead_us = static_cast<std::uint64_t>(std::llround((progress - start) * 1e6));
  out->start_time_us = now_us > lead_us ? now_us - lead_us : 0;
  // Past the end (or on a single-sample path) the robot holds the final posture.
  const std::size_t count = end - start < 1e-6 ? 1 : config.max_points;
  JointArray q{};
  for (std::size_t w = 0; w < count; ++w) {
    const double t = count == 1 ? start
                                : start + (end - start) * static_cast<double>(w) /
                                              static_cast<double>(count - 1);
    (void)path.sample(t, &q);
    protocol::Waypoint& wp = out->waypoints[w];
    wp.t_offset_us = static_cast<std::uint32_t>(std::llround((t - start) * 1e6));
    for (std::size_t j = 0; j < path.joint_count; ++j) wp.q[j] = static_cast<float>(q[j]);
  }
  out->waypoint_count = static_cast<std::uint8_t>(count);
  return true;
}

double progress_from_q(const TimedPath& path, const JointArray& q, double hint_s, double back_s,
                       double ahead_s, double* distance_rad) {
  const double hint = std::clamp(std::isfinite(hint_s) ? hint_s : 0.0, 0.0, path.duration_s());
  if (distance_rad != nullptr) *distance_rad = INFINITY;
  if (path.empty()) return hint;
  const double lo = std::max(0.0, hint - std::max(back_s, 0.0));
  const double hi = std::min(path.duration_s(), hint + std::max(ahead_s, 0.0));
  // Nearest point on each segment in the window (max-norm minimised approximately by the
  // Euclidean projection, then measured in max-norm).
  double best_t = hint, best_d = INFINITY;
  const auto first = static_cast<std::size_t>(
      std::max<std::ptrdiff_t>(0, (std::lower_bound(path.t_s.begin(), path.t_s.end(), lo) -
                                   path.t_s.begin()) - 1));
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
    if (d < best_d - 1e-12) {
      best_d = d;
      best_t = t;
    }
  }
  if (distance_rad != nullptr) *distance_rad = best_d;
  return best_t;
}

}  // namespace hybridcell::motion
