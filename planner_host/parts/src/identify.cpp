#include "hybridcell/parts/identify.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

namespace hybridcell::parts {
namespace {
constexpr double kExpectedNoiseFraction = 0.35;

}

PartModel make_part_model(const std::string& name, const TriangleMesh& mesh, std::size_t samples,
                          const Symmetry& symmetry) {
  PartModel m;
  m.name = name;
  m.symmetry = symmetry;
  Points pts = sample_surface(mesh, samples, 0x9e3779b97f4a7c15ULL ^ std::hash<std::string>{}(name));
  // Parts are modelled around their axis; the bounding-box centre lies on it.
  if (symmetry.kind != SymmetryKind::kNone && symmetry.center.isZero()) m.symmetry.center = bounding_box(pts).center();
  m.cloud = make_model_cloud(std::move(pts));
  return m;
}

// The twist landscape is shallow and noisy beyond 1 m: the two best twists are polished, not one.
WeopaResult twist_sweep(const Points& cluster, const std::vector<double>& w, const PartModel& m,
                        const WeopaResult& fit, const WeopaConfig& rigid, int steps, bool* corrected) {
  if (corrected != nullptr) *corrected = false;
  if (steps < 2 || m.symmetry.kind != SymmetryKind::kCyclic || m.symmetry.order < 2) return fit;
  WeopaConfig probe = rigid;
  probe.max_iterations = 0;  // the error at the start pose only
  const double period = 2.0 * M_PI / m.symmetry.order;
  struct Try {
    double error = 0;
    Similarity t;
  };
  Try best[2] = {{std::numeric_limits<double>::infinity(), {}}, {std::numeric_limits<double>::infinity(), {}}};
  for (int j = 1; j < steps; ++j) {
    // Twist in the model frame: x -> R (T(x) - c) + c about the symmetry centre c.
    const Eigen::Matrix3d r(Eigen::AngleAxisd(period * j / steps, m.symmetry.axis));
    Similarity t = fit.transform;
    t.rotation = r * fit.transform.rotation;
    t.translation = r * (fit.transform.translation - m.symmetry.center) + m.symmetry.center;
    const double e = fit_weopa(cluster, w, m.cloud.tree, t, probe).mse_m2;
    if (e < best[0].error) { best[1] = best[0]; best[0] = {e, t}; }
    else if (e < best[1].error) best[1] = {e, t};
  }
  WeopaResult out = fit;
  for (const Try& b : best) {
    if (!(b.error < 1.5 * fit.mse_m2)) continue;  // no twist comes near: skip the polish
    const WeopaResult twisted = fit_weopa(cluster, w, m.cloud.tree, b.t, rigid);
    if (twisted.mse_m2 < out.mse_m2) {
      out = twisted;
      if (corrected != nullptr) *corrected = true;
    }
  }
  return out;
}

std::vector<double> noise_weights(const Points& cluster, const Eigen::Vector3d& sensor_origin,
                                  const KinectNoiseModel& noise, double* mean_variance_m2) {
  std::vector<double> w(cluster.size());
  double sum = 0, var = 0;
  for (std::size_t i = 0; i < cluster.size(); ++i) {
    const double z = (cluster[i] - sensor_origin).norm();
    w[i] = noise.weight(z);
    sum += w[i];
    var += 1.0 / w[i];
  }
  if (sum > 0)
    for (auto& x : w) x *= static_cast<double>(w.size()) / sum;
  if (mean_variance_m2 != nullptr) *mean_variance_m2 = cluster.empty() ? 0 : var / static_cast<double>(cluster.size());
  return w;
}

namespace {

// The cluster's silhouette as sorted 2-D cell keys on the plane normal to the view ray through
// its centroid; built once per cluster, tested against each candidate's posed model.
class Silhouette {
 public:
  Silhouette(const Points& cluster, const Eigen::Vector3d& sensor_origin, double cell_m) : cell_m_(cell_m) {
    if (cluster.empty() || !(cell_m > 0)) return;
    c_ = centroid(cluster);
    Eigen::Vector3d d = c_ - sensor_origin;
    if (!(d.norm() > 1e-9)) return;
    d.normalize();
    u_ = d.unitOrthogonal();
    v_ = d.cross(u_);
    cells_.reserve(cluster.size());
    for (const Eigen::Vector3d& p : cluster) cells_.push_back(key(p, 0, 0));
    std::sort(cells_.begin(), cells_.end());
    cells_.erase(std::unique(cells_.begin(), cells_.end()), cells_.end());
  }
  // At most 2000 model points tested, each against its cell and the 8 around it.
  [[nodiscard]] double coverage(const Points& model, const Similarity& model_to_scan) const {
    if (cells_.empty() || model.empty()) return 0.0;
    const std::size_t stride = std::max<std::size_t>(1, model.size() / 2000);
    std::size_t tested = 0, inside = 0;
    for (std::size_t i = 0; i < model.size(); i += stride) {
      const Eigen::Vector3d p = model_to_scan.apply(model[i]);
      ++tested;
      bool hit = false;
      for (long du = -1; du <= 1 && !hit; ++du)
        for (long dv = -1; dv <= 1 && !hit; ++dv) hit = std::binary_search(cells_.begin(), cells_.end(), key(p, du, dv));
      if (hit) ++inside;
    }
    return static_cast<double>(inside) / static_cast<double>(tested);
  }

 private:
  // 2-D cell indices packed in 64 bits.
  [[nodiscard]] std::uint64_t key(const Eigen::Vector3d& p, long du, long dv) const {
    const auto iu = static_cast<long>(std::floor(u_.dot(p - c_) / cell_m_)) + du;
    const auto iv = static_cast<long>(std::floor(v_.dot(p - c_) / cell_m_)) + dv;
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(iu)) << 32) | static_cast<std::uint32_t>(iv);
  }
  double cell_m_;
  Eigen::Vector3d c_ = Eigen::Vector3d::Zero(), u_ = Eigen::Vector3d::UnitX(), v_ = Eigen::Vector3d::UnitY();
  std::vector<std::uint64_t> cells_;
};

}  // namespace

double silhouette_coverage(const Points& cluster, const Eigen::Vector3d& sensor_origin, const Points& model,
                           const Similarity& model_to_scan, double cell_m) {
  return Silhouette(cluster, sensor_origin, cell_m).coverage(model, model_to_scan);
}

Identification identify_cluster(const Points& cluster_in, const Eigen::Vector3d& sensor_origin,
                                const std::vector<PartModel>& models, const IdentifyConfig& config,
                                const std::vector<std::vector<Similarity>>& seeds) {
  Identification id;
  if (cluster_in.size() < 10) {
    id.reason = "cluster has fewer than 10 points";
    return id;
  }
  if (models.empty()) {
    id.reason = "no candidate parts";
    return id;
  }
  Points cluster;
  const std::size_t stride = std::max<std::size_t>(1, (cluster_in.size() + config.max_cluster_points - 1) /
                                                          std::max<std::size_t>(1, config.max_cluster_points));
  for (std::size_t i = 0; i < cluster_in.size(); i += stride) cluster.push_back(cluster_in[i]);
  double mean_var = 0;
  const std::vector<double> w = noise_weights(cluster, sensor_origin, config.noise, &mean_var);
  // The nearest-neighbour distance sees only the noise component along the surface normal (mean
  // cos^2 of the incidence ~0.5 over a visible surface) and trimming drops the largest 10 %
  // (~0.7 of a chi-square(1) mean): about 0.35 of the depth variance is sensor noise, not misfit.
  const double expected = kExpectedNoiseFraction * mean_var;
  // Coarse search for every candidate first, then refinement in order of coarse error, so the
  // likely winner is refined first and sets the bound that prunes the others.
  std::vector<CoarseSearch> coarse(models.size());
  std::vector<double> lag(models.size(), 0.0);
  std::vector<bool> skipped(models.size(), false);
  std::vector<std::size_t> order(models.size());
  {
    // Principled starts of every candidate, then random restarts in order of the principled
    // error; a candidate far behind the leader so far skips its restarts (restart_skip_factor).
    std::vector<RestartSearch> searches;
    searches.reserve(models.size());
    for (std::size_t k = 0; k < models.size(); ++k) {
      searches.emplace_back(cluster, w, models[k].cloud, config.weopa);
      if (k < seeds.size()) searches.back().run_seeds(seeds[k]);
      searches.back().run_principled();
      order[k] = k;
    }
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      return searches[x].best_error_m2() < searches[y].best_error_m2();
    });
    double leader = std::numeric_limits<double>::infinity();
    for (const std::size_t k : order) {
      lag[k] = std::isfinite(leader) && leader > 0 ? searches[k].best_error_m2() / leader : 0.0;
      skipped[k] = config.restart_skip_factor > 0 && lag[k] > config.restart_skip_factor;
      if (!skipped[k]) searches[k].run_random();
      coarse[k] = searches[k].result();
      leader = std::min(leader, coarse[k].best_error_m2);
    }
  }
  for (std::size_t k = 0; k < models.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return coarse[x].best_error_m2 < coarse[y].best_error_m2;
  });
  const Eigen::Vector3d c = centroid(cluster);
  std::optional<Silhouette> silhouette;  // of the whole cluster, not the strided one
  if (config.min_silhouette_coverage > 0) silhouette.emplace(cluster_in, sensor_origin, config.silhouette_cell_m);
  double best_mse = std::numeric_limits<double>::infinity();  // best unflagged CAD-size MSE so far
  for (const std::size_t k : order) {
    const PartModel& m = models[k];
    CandidateScore s;
    s.name = m.name;
    s.starts = coarse[k].starts;
    s.coarse_mse_m2 = coarse[k].best_error_m2;
    s.restart_lag = lag[k];
    s.restarts_skipped = skipped[k];
    if (config.prune_factor > 0 && std::isfinite(best_mse) &&
        s.coarse_mse_m2 > config.prune_factor * (1.0 + config.min_margin) * best_mse) {
      s.pruned = true;
      s.mse_m2 = s.coarse_mse_m2 / config.prune_factor;
      s.scaled_mse_m2 = s.mse_m2;
      s.misfit_m2 = std::max(0.0, s.mse_m2 - expected);
      if (!coarse[k].minima.empty()) {
        s.scale = 1.0 / coarse[k].minima.front().scale;
        s.pose = coarse[k].minima.front().inverse();
      }
      s.scale_flag = false;  // unknown, and irrelevant: it ranks behind the winner either way
      id.ranking.push_back(s);
      continue;
    }
    const WeopaResult r = refine_search(cluster, w, m.cloud, coarse[k], config.weopa);
    s.scale = 1.0 / r.transform.scale;
    // The scale is the paper's "different part" flag, not a licence to fit: the candidate is
    // scored at its CAD size (scale fixed to 1 about the cluster centroid, rigid polish), so a
    // look-alike of another size cannot buy a lower MSE by shrinking.
    Similarity rigid = r.transform;
    rigid.scale = 1.0;
    rigid.translation = r.transform.apply(c) - rigid.rotation * c;
    WeopaConfig polish = config.weopa.fit;
    polish.estimate_scale = false;
    WeopaResult rr = fit_weopa(cluster, w, m.cloud.tree, rigid, polish);
    // The sweep lowered an MSE by at most ~10 % (bench: max_twist_gain), so a candidate 1.5x
    // behind the best so far cannot come within the margin through it: not worth its cost.
    if (!(rr.mse_m2 > 1.5 * best_mse)) {
      const double before = rr.mse_m2;
      rr = twist_sweep(cluster, w, m, rr, polish, config.twist_sweep_steps, &s.twist_corrected);
      s.twist_gain = rr.mse_m2 > 0 ? before / rr.mse_m2 : 1.0;
      if (config.min_pose_margin >= 0) {
        const FlipProbe probe = flip_probe(cluster, w, m, rr, polish);
        rr = probe.best;
        s.flip_corrected = probe.corrected;
        s.pose_alternative_mse_m2 = probe.alternative_mse_m2;
      }
    }
    s.mse_m2 = rr.mse_m2;
    s.scaled_mse_m2 = r.mse_m2;
    // The flag needs a scale the view pins down. A flat face seen from one side lets s slide into
    // a poorer basin (we saw s = 0.92 on the right REAR BEARING, its error above the CAD-size
    // fit's): such a scale is no evidence, so it is re-estimated from the CAD-size optimum, where
    // it moves only as far as the data pull it.
    if (std::abs(s.scale - 1.0) > config.scale_tolerance && r.mse_m2 >= rr.mse_m2) {
      const WeopaResult again = fit_weopa(cluster, w, m.cloud.tree, rr.transform, config.weopa.fit);
      s.scale = 1.0 / again.transform.scale;
      s.scaled_mse_m2 = again.mse_m2;
    }
    s.misfit_m2 = std::max(0.0, rr.mse_m2 - expected);
    s.pose = rr.transform.inverse();
    s.scale_flag = std::abs(s.scale - 1.0) > config.scale_tolerance;
    if (silhouette) {
      s.silhouette_coverage = silhouette->coverage(m.cloud.tree.points(), s.pose);
      s.silhouette_flag = s.silhouette_coverage < config.min_silhouette_coverage;
    }
    if (!s.scale_flag && !s.silhouette_flag) best_mse = std::min(best_mse, s.mse_m2);
    id.ranking.push_back(s);
  }
  // The paper's scale flag: a candidate that only fits after rescaling is a different part, so
  // scale-consistent candidates rank before flagged ones; within each group lower MSE first.
  // The silhouette flag is the same verdict for a part larger than the cluster.
  const auto flagged = [](const CandidateScore& a) { return a.scale_flag || a.silhouette_flag; };
  std::sort(id.ranking.begin(), id.ranking.end(), [&](const CandidateScore& a, const CandidateScore& b) {
    if (flagged(a) != flagged(b)) return !flagged(a);
    return a.mse_m2 < b.mse_m2;
  });
  const CandidateScore& best = id.ranking.front();
  if (id.ranking.size() > 1) {
    const CandidateScore& second = id.ranking[1];
    // A flagged runner-up is no competitor: its MSE is not comparable, the margin is maximal.
    id.margin = flagged(second) ? 1.0 : (second.mse_m2 - best.mse_m2) / std::max(best.mse_m2, 1e-12);
  }
  if (std::isfinite(best.pose_alternative_mse_m2)) {
    id.pose_margin = (best.pose_alternative_mse_m2 - best.mse_m2) / std::max(best.mse_m2, 1e-12);
    id.pose_ambiguous = config.min_pose_margin >= 0 && id.pose_margin < config.min_pose_margin;
  }
  if (best.scale_flag) {
    id.reason = "every candidate needs a scale outside 1 +- tolerance (best " + best.name + ": " +
                std::to_string(best.scale) + ")";
  } else if (best.silhouette_flag) {
    id.reason = "every candidate is larger than the cluster's silhouette (best " + best.name + ": " +
                std::to_string(best.silhouette_coverage) + " of its points inside)";
  } else if (best.misfit_m2 > config.accept_mse_m2) {
    id.reason = "best candidate " + best.name + " misfit " + std::to_string(best.misfit_m2 * 1e4) +
                " cm^2 above threshold";
  } else if (id.ranking.size() > 1 && id.margin < config.min_margin) {
    id.reason = "best candidate " + best.name + " not distinct from " + id.ranking[1].name;
  } else if (id.pose_ambiguous) {
    // The part is clear, its pose is not: named, but not "known" (CP2 must not judge a placement).
    id.part = best.name;
    id.reason = "pose of " + best.name + " ambiguous: a distinct pose fits within " +
                std::to_string(100.0 * id.pose_margin) + " % (" +
                std::to_string(best.mse_m2 * 1e4) + " against " +
                std::to_string(best.pose_alternative_mse_m2 * 1e4) + " cm^2)";
  } else {
    id.part = best.name;
    id.known = true;
  }
  return id;
}

}  // namespace hybridcell::parts
