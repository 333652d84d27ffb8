#include "hybridcell/motion/timed_path.hpp"

#include <algorithm>
#include <cmath>

namespace hybridcell::motion {
namespace {

// Rest-to-rest profile of a path parameter over [0, length]: accelerate at `accel` to v_peak,
// cruise, brake at `accel`; triangular (v_peak < v_max, no cruise) when the cruise speed is
// never reached.
struct Trapezoid {
  double length = 0, accel = 0, t_acc = 0, v_peak = 0, t_cruise = 0, duration = 0;

  Trapezoid(double span, double v_max, double a) : length(span), accel(a) {
    t_acc = v_max / accel;
    v_peak = v_max;
    if (v_max * t_acc >= length) {
      t_acc = std::sqrt(length / accel);
      v_peak = accel * t_acc;
    } else {
      t_cruise = (length - v_max * t_acc) / v_max;
    }
    duration = 2 * t_acc + t_cruise;
  }

  // Parameter and its rate at t in [0, duration].
  void at(double t, double* s, double* sd) const {
    if (t < t_acc) {
      *s = 0.5 * accel * t * t;
      *sd = accel * t;
    } else if (t < t_acc + t_cruise) {
      *s = 0.5 * accel * t_acc * t_acc + v_peak * (t - t_acc);
      *sd = v_peak;
    } else {
      const double r = duration - t;
      *s = length - 0.5 * accel * r * r;
      *sd = accel * r;
    }
  }
};

}  // namespace

bool TimedPath::sample(double t, JointArray* q_out, JointArray* qd_out) const {
  if (t_s.empty()) return false;
  if (!(t > t_s.front())) t = t_s.front();  // NaN lands here too
  if (t >= t_s.back()) {
    *q_out = q.back();
    if (qd_out != nullptr) *qd_out = qd.back();
    return true;
  }
  const auto it = std::upper_bound(t_s.begin(), t_s.end(), t);
  const auto i = static_cast<std::size_t>(it - t_s.begin());  // 1..size-1
  const double u = (t - t_s[i - 1]) / (t_s[i] - t_s[i - 1]);
  for (std::size_t j = 0; j < joint_count; ++j) {
    (*q_out)[j] = q[i - 1][j] + u * (q[i][j] - q[i - 1][j]);
    if (qd_out != nullptr) (*qd_out)[j] = qd[i - 1][j] + u * (qd[i][j] - qd[i - 1][j]);
  }
  return true;
}

void TimedPath::append(const TimedPath& other) {
  if (other.empty()) return;
  if (empty()) {
    *this = other;
    return;
  }
  const double t0 = t_s.back();
  std::size_t first = 0;
  double gap = 0;
  for (std::size_t j = 0; j < joint_count; ++j)
    gap = std::max(gap, std::abs(other.q[0][j] - q.back()[j]));
  if (gap < 1e-9) first = 1;
  for (std::size_t i = first; i < other.t_s.size(); ++i) {
    // A repeated posture still needs a strictly later time stamp.
    t_s.push_back(std::max(t0 + other.t_s[i], t_s.back() + 1e-6));
    q.push_back(other.q[i]);
    qd.push_back(other.qd[i]);
  }
}

bool time_polyline(const safety::RobotModel& robot, const std::vector<JointArray>& vertices,
                   const TimingConfig& config, TimedPath* out) {
  *out = TimedPath{};
  const std::size_t n = robot.joint_count;
  if (vertices.empty() || !(config.speed_fraction > 0 && config.speed_fraction <= 1) ||
      !(config.accel_fraction > 0 && config.accel_fraction <= 1) ||
      !(config.sample_s > 1e-4 && config.sample_s <= 1.0)) {
    return false;
  }
  for (const JointArray& v : vertices) {
    for (std::size_t j = 0; j < n; ++j) {
      if (!std::isfinite(v[j])) return false;
    }
  }
  out->joint_count = n;
  out->t_s.push_back(0.0);
  out->q.push_back(vertices[0]);
  out->qd.push_back(JointArray{});
  double t0 = 0;
  for (std::size_t i = 1; i < vertices.size(); ++i) {
    const JointArray& a = vertices[i - 1];
    const JointArray& b = vertices[i];
    double v_s = 1e300, a_s = 1e300, dmax = 0;
    for (std::size_t j = 0; j < n; ++j) {
      const double d = std::abs(b[j] - a[j]);
      dmax = std::max(dmax, d);
      if (d < 1e-12) continue;
      const safety::JointModel& jm = robot.joints[j];
      v_s = std::min(v_s, config.speed_fraction * jm.max_speed_rad_s / d);
      a_s = std::min(
          a_s, config.accel_fraction * std::min(jm.max_accel_rad_s2, jm.max_decel_rad_s2) / d);
    }
    if (dmax < 1e-12) continue;
    // Path parameter s in [0, 1] along the segment.
    const Trapezoid profile(1.0, v_s, a_s);
    const double T = profile.duration;
    const auto steps = static_cast<std::size_t>(std::ceil(T / config.sample_s));
    for (std::size_t k = 1; k <= steps; ++k) {
      const double t = T * static_cast<double>(k) / static_cast<double>(steps);
      double s, sd;
      profile.at(t, &s, &sd);
      if (k == steps) s = 1.0, sd = 0.0;
      JointArray q{}, qd{};
      for (std::size_t j = 0; j < n; ++j) {
        q[j] = a[j] + s * (b[j] - a[j]);
        qd[j] = sd * (b[j] - a[j]);
      }
      out->t_s.push_back(t0 + t);
      out->q.push_back(q);
      out->qd.push_back(qd);
    }
    t0 += T;
  }
  return true;
}

bool time_dense_polyline(const safety::RobotModel& robot, const std::vector<JointArray>& vertices,
                         const TimingConfig& config, TimedPath* out) {
  // Validates like time_polyline; a two-vertex line is exactly its single segment.
  if (!time_polyline(robot, {vertices.empty() ? JointArray{} : vertices.front()}, config, out) ||
      vertices.empty()) {
    return false;
  }
  if (vertices.size() <= 2) return time_polyline(robot, vertices, config, out);
  const std::size_t n = robot.joint_count;
  const std::size_t pieces = vertices.size() - 1;
  // Parameter u in [0, pieces]; piece k spans u in [k, k+1] with dq/du = v[k+1] - v[k].
  // Joint acceleration = u'' d_k + u'^2 (change of d between pieces): half of each joint's
  // bound goes to each term.
  double v_u = 1e300, a_u = 1e300;
  for (std::size_t k = 0; k < pieces; ++k) {
    for (std::size_t j = 0; j < n; ++j) {
      if (!std::isfinite(vertices[k + 1][j])) return false;
      const safety::JointModel& jm = robot.joints[j];
      const double a_j = config.accel_fraction * std::min(jm.max_accel_rad_s2, jm.max_decel_rad_s2);
      const double d = vertices[k + 1][j] - vertices[k][j];
      if (k + 1 < pieces) {
        const double bend = std::abs(vertices[k + 2][j] - vertices[k + 1][j] - d);
        if (bend > 1e-12) v_u = std::min(v_u, std::sqrt(0.5 * a_j / bend));
      }
      if (std::abs(d) < 1e-12) continue;
      v_u = std::min(v_u, config.speed_fraction * jm.max_speed_rad_s / std::abs(d));
      a_u = std::min(a_u, 0.5 * a_j / std::abs(d));
    }
  }
  if (a_u > 1e299) return true;  // no motion at all: the single start sample
  const double U = static_cast<double>(pieces);
  const Trapezoid profile(U, v_u, a_u);
  const double T = profile.duration;
  const auto steps = static_cast<std::size_t>(std::ceil(T / config.sample_s));
  for (std::size_t s = 1; s <= steps; ++s) {
    const double t = T * static_cast<double>(s) / static_cast<double>(steps);
    double u, ud;
    profile.at(t, &u, &ud);
    if (s == steps) u = U, ud = 0.0;
    const auto k = std::min(static_cast<std::size_t>(u), pieces - 1);
    const double f = u - static_cast<double>(k);
    JointArray q{}, qd{};
    for (std::size_t j = 0; j < n; ++j) {
      const double d = vertices[k + 1][j] - vertices[k][j];
      q[j] = vertices[k][j] + f * d;
      qd[j] = ud * d;
    }
    out->t_s.push_back(t);
    out->q.push_back(q);
    out->qd.push_back(qd);
  }
  return true;
}

}  // namespace hybridcell::motion
