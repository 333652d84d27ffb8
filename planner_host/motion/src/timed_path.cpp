#include "hybridcell/motion/timed_path.hpp"

#include <algorithm>
#include <cmath>

namespace hybridcell::motion {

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
    // Path parameter s in [0, 1]: accelerate at a_s to v_peak, cruise, brake at a_s.
    double t_acc = v_s / a_s;
    double v_peak = v_s;
    double t_cruise = 0;
    if (v_s * t_acc >= 1.0) {  // never reaches the cruise speed: triangular profile
      t_acc = std::sqrt(1.0 / a_s);
      v_peak = a_s * t_acc;
    } else {
      t_cruise = (1.0 - v_s * t_acc) / v_s;
    }
    const double T = 2 * t_acc + t_cruise;
    const auto steps = static_cast<std::size_t>(std::ceil(T / config.sample_s));
    for (std::size_t k = 1; k <= steps; ++k) {
      const double t = T * static_cast<double>(k) / static_cast<double>(steps);
      double s, sd;
      if (t < t_acc) {
        s = 0.5 * a_s * t * t;
        sd = a_s * t;
      } else if (t < t_acc + t_cruise) {
        s = 0.5 * a_s * t_acc * t_acc + v_peak * (t - t_acc);
        sd = v_peak;
      } else {
        const double r = T - t;
        s = 1.0 - 0.5 * a_s * r * r;
        sd = a_s * r;
      }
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
  double t_acc = v_u / a_u, v_peak = v_u, t_cruise = 0;
  if (v_u * t_acc >= U) {
    t_acc = std::sqrt(U / a_u);
    v_peak = a_u * t_acc;
  } else {
    t_cruise = (U - v_u * t_acc) / v_u;
  }
  const double T = 2 * t_acc + t_cruise;
  const auto steps = static_cast<std::size_t>(std::ceil(T / config.sample_s));
  for (std::size_t s = 1; s <= steps; ++s) {
    const double t = T * static_cast<double>(s) / static_cast<double>(steps);
    double u, ud;
    if (t < t_acc) {
      u = 0.5 * a_u * t * t;
      ud = a_u * t;
    } else if (t < t_acc + t_cruise) {
      u = 0.5 * a_u * t_acc * t_acc + v_peak * (t - t_acc);
      ud = v_peak;
    } else {
      const double r = T - t;
      u = U - 0.5 * a_u * r * r;
      ud = a_u * r;
    }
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
