// Body interpolation, capsule gaps (body_geometry.hpp, safety_checks.hpp).
#include "body_geometry.hpp"

#include <algorithm>
#include <cmath>

#include "hybridcell/humans/segment_distance.hpp"
#include "hybridcell/safety/geometry.hpp"
#include "hybridcell/verify/safety_checks.hpp"

namespace hybridcell::verify {

void Body::close() {
  if (pieces.empty()) return;
  Eigen::Vector3d lo = pieces.front().mid, hi = lo;
  for (const Piece& p : pieces) {
    lo = lo.cwiseMin(p.mid);
    hi = hi.cwiseMax(p.mid);
  }
  centre = 0.5 * (lo + hi);
  reach = 0;
  for (const Piece& p : pieces) reach = std::max(reach, (p.mid - centre).norm() + p.reach);
}

Cover body_at(const PersonTruth& p, double t, double max_gap_s, Body* out) {
  const auto& s = p.samples;
  if (s.empty() || t < s.front()->t_s || t > s.back()->t_s) return Cover::kOutside;
  const auto it = std::lower_bound(s.begin(), s.end(), t,
                                   [](const TruthSample* x, double v) { return x->t_s < v; });
  const TruthSample* hi = *it;
  const TruthSample* lo = it == s.begin() ? hi : *(it - 1);
  if (hi->t_s - lo->t_s > max_gap_s) return Cover::kGap;
  const double span = hi->t_s - lo->t_s;
  const double w = span > 0 ? (t - lo->t_s) / span : 0.0;
  const bool same = lo->capsules.size() == hi->capsules.size();
  const TruthSample* only = w < 0.5 ? lo : hi;
  const std::size_t n = same ? lo->capsules.size() : only->capsules.size();
  for (std::size_t k = 0; k < n; ++k) {
    Piece pc;
    if (same) {
      const BodyCapsule& c0 = lo->capsules[k];
      const BodyCapsule& c1 = hi->capsules[k];
      pc.a = c0.a + w * (c1.a - c0.a);
      pc.b = c0.b + w * (c1.b - c0.b);
      pc.r = std::max(c0.radius_m, c1.radius_m);
    } else {
      pc.a = only->capsules[k].a;
      pc.b = only->capsules[k].b;
      pc.r = only->capsules[k].radius_m;
    }
    pc.mid = 0.5 * (pc.a + pc.b);
    pc.reach = 0.5 * (pc.b - pc.a).norm() + pc.r;
    out->pieces.push_back(pc);
  }
  return Cover::kOk;
}

double body_robot_gap(const Body& body, const safety::RobotPose& pose, double bound,
                      std::uint32_t links) {
  double best = bound;
  for (std::size_t l = 0; l < pose.capsule_count; ++l) {
    if ((links >> l & 1u) == 0) continue;
    const safety::Capsule& c = pose.capsules[l];
    if (safety::point_segment_distance(body.centre, c.a, c.b) - body.reach - c.radius >= best) {
      continue;
    }
    for (const Piece& p : body.pieces) {
      const double lb = safety::point_segment_distance(p.mid, c.a, c.b) - p.reach - c.radius;
      if (lb >= best) continue;
      best = std::min(best, capsule_gap(p.a, p.b, p.r, c.a, c.b, c.radius));
    }
  }
  return best;
}

double capsule_gap(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double ra,
                   const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, double rb) {
  return humans::segment_distance(p0, p1, q0, q1) - ra - rb;
}

}  // namespace hybridcell::verify
