// Distance between two 3-D segments, for the simulators: sim/humans' occlusion rays and
// sim/verify's ground-truth capsule gaps. Deliberately not safety_mcu's geometry: the verifier
// is the independent check of the safety core. Header-only; no allocation.
#pragma once

#include <algorithm>

#include <Eigen/Core>

namespace hybridcell::humans {

// Distance between segments [p0, p1] and [q0, q1]: closest points with clamped parameters,
// a segment shorter than 1e-6 m taken as a point (Ericson, Real-Time Collision Detection, 5.1.9).
inline double segment_distance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                               const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  constexpr double kEps = 1e-12;  // squared length
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= kEps && e <= kEps) return r.norm();
  if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

}  // namespace hybridcell::humans
