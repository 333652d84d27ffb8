// Half-turn probe of a refined pose (identify.hpp, flip_probe): the pose ambiguity that the
// restart search leaves, made explicit.
#include <limits>

#include "hybridcell/parts/identify.hpp"

namespace hybridcell::parts {
namespace {

// Same pose modulo the part's symmetry: 5 deg / 1 cm, the bench's pose tolerance. Poses here map
// scan -> model, the symmetry acts on the model (part) frame, so the inverses are compared.
bool same_pose(const Similarity& a, const Similarity& b, const Symmetry& sym) {
  const Similarity ia = a.inverse(), ib = b.inverse();
  return rotation_error_rad(ia.rotation, ib.rotation, sym) < 5.0 * M_PI / 180.0 &&
         translation_error_m(ia, ib, sym) < 0.01;
}

}  // namespace

FlipProbe flip_probe(const Points& cluster, const std::vector<double>& weights, const PartModel& m,
                     const WeopaResult& fit, const WeopaConfig& rigid) {
  FlipProbe out;
  out.best = fit;
  std::vector<WeopaResult> tried = {fit};
  for (int a = 0; a < 3; ++a) {
    // Half turn in the model frame about principal axis a through the model centroid c:
    // x -> R (T(x) - c) + c.
    const Eigen::Matrix3d r(Eigen::AngleAxisd(M_PI, m.cloud.axes.col(a)));
    Similarity t = fit.transform;
    t.rotation = r * fit.transform.rotation;
    t.translation = r * (fit.transform.translation - m.cloud.centroid) + m.cloud.centroid;
    if (same_pose(t, fit.transform, m.symmetry))
      continue;  // a symmetry of the part: no alternative
    tried.push_back(fit_weopa(cluster, weights, m.cloud.tree, t, rigid));
  }
  for (const WeopaResult& r : tried)
    if (r.valid && r.mse_m2 < out.best.mse_m2) out.best = r;
  out.corrected = !same_pose(out.best.transform, fit.transform, m.symmetry);
  for (const WeopaResult& r : tried)
    if (r.valid && !same_pose(r.transform, out.best.transform, m.symmetry))
      out.alternative_mse_m2 = std::min(out.alternative_mse_m2, r.mse_m2);
  return out;
}

}  // namespace hybridcell::parts
