// Algorithm 2 of the paper: restarts of algorithm 1 until no new minimum for a configured count.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>
#include <random>

#include "hybridcell/parts/weopa.hpp"

namespace hybridcell::parts {
namespace {

Eigen::Matrix3d principal_axes(const Points& pts, const Eigen::Vector3d& c) {
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Matrix3d a = es.eigenvectors().rowwise().reverse();
  if (a.determinant() < 0) a.col(2) *= -1;
  return a;
}

Similarity aligned(const Eigen::Matrix3d& r, const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  Similarity s;
  s.rotation = r;
  s.translation = to - r * from;
  return s;
}

// Evenly strided subset of about n points: deterministic and spread over the cluster.
void subset(const Points& scan, const std::vector<double>& weights, std::size_t n, Points& out,
            std::vector<double>& out_w) {
  const std::size_t stride = std::max<std::size_t>(1, scan.size() / std::max<std::size_t>(1, n));
  for (std::size_t i = 0; i < scan.size(); i += stride) {
    out.push_back(scan[i]);
    if (!weights.empty()) out_w.push_back(weights[i]);
  }
}

bool distinct(const Similarity& a, const Similarity& b, double radius) {
  const double angle = Eigen::AngleAxisd(a.rotation.transpose() * b.rotation).angle();
  return angle > 0.2 || (a.translation - b.translation).norm() > 0.1 * radius;
}

}  // namespace

std::vector<Similarity> principled_starts(const Points& scan, const ModelCloud& model) {
  std::vector<Similarity> starts;
  const Eigen::Vector3d c = centroid(scan);
  starts.push_back(aligned(Eigen::Matrix3d::Identity(), c, model.centroid));
  const Eigen::Matrix3d a = principal_axes(scan, c);
  for (int flip = 0; flip < 4; ++flip) {
    Eigen::Vector3d d(flip & 1 ? -1 : 1, flip & 2 ? -1 : 1, 1);
    d.z() = d.x() * d.y();  // keep det = +1
    starts.push_back(aligned(model.axes * d.asDiagonal() * a.transpose(), c, model.centroid));
  }
  return starts;
}

RestartSearch::RestartSearch(const Points& scan, const std::vector<double>& weights, const ModelCloud& model,
                             const IterativeWeopaConfig& config)
    : scan_(scan), model_(model), config_(config), coarse_cfg_(config.fit) {
  subset(scan, weights, config.coarse_points, coarse_, coarse_w_);
  coarse_cfg_.max_iterations = config.coarse_iterations;
}

void RestartSearch::run_one(const Similarity& s0) {
  ++starts_;
  const WeopaResult fit = fit_weopa(coarse_, coarse_w_, model_.tree, s0, coarse_cfg_);
  if (fit.mse_m2 < best_error_ * (1.0 - config_.new_minimum_relative)) {
    best_error_ = fit.mse_m2;
    stale_ = 0;
    ++new_minima_;
  } else {
    ++stale_;
  }
  minima_.push_back({fit.mse_m2, fit.transform});
}

void RestartSearch::run_seeds(const std::vector<Similarity>& seeds) {
  if (scan_.empty() || model_.tree.empty()) return;
  for (const Similarity& s0 : seeds) {
    if (starts_ >= config_.max_restarts) break;
    run_one(s0);
  }
}

void RestartSearch::run_principled() {
  if (principled_done_ || scan_.empty() || model_.tree.empty()) return;
  principled_done_ = true;
  for (const Similarity& s0 : principled_starts(scan_, model_)) {
    if (starts_ >= config_.max_restarts) break;
    run_one(s0);
  }
}

void RestartSearch::run_random() {
  run_principled();
  if (random_done_ || scan_.empty() || model_.tree.empty()) return;
  random_done_ = true;
  std::mt19937_64 rng(config_.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const Eigen::Vector3d c = centroid(scan_);
  // The paper's rule: stop after a configured number of starts without a new minimum (the
  // principled starts count); max_restarts bounds the loop whatever the errors do.
  while (starts_ < config_.max_restarts && stale_ < config_.max_restarts_without_new_minimum) {
    // Random proper rotation from a uniform unit quaternion; t0 about the centroid match.
    Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
    q.normalize();
    const Eigen::Vector3d jitter(uni(rng), uni(rng), uni(rng));
    Similarity s0 = aligned(q.toRotationMatrix(), c, model_.centroid + config_.random_translation * model_.radius * jitter);
    if (config_.fit.estimate_scale) s0.scale = 1.0 + config_.random_scale_spread * uni(rng);
    s0.translation = model_.centroid + config_.random_translation * model_.radius * jitter - s0.scale * (s0.rotation * c);
    run_one(s0);
  }
}

CoarseSearch RestartSearch::result() const {
  CoarseSearch out;
  std::vector<Minimum> sorted = minima_;
  std::sort(sorted.begin(), sorted.end(), [](const Minimum& x, const Minimum& y) { return x.error < y.error; });
  for (const auto& m : sorted) {
    if (static_cast<int>(out.minima.size()) >= config_.refine_best) break;
    bool fresh = true;
    for (const auto& ch : out.minima) fresh = fresh && distinct(ch, m.t, model_.radius);
    if (fresh) out.minima.push_back(m.t);
  }
  if (!sorted.empty()) out.best_error_m2 = sorted.front().error;
  out.starts = starts_;
  out.new_minima = new_minima_;
  return out;
}

CoarseSearch coarse_search(const Points& scan, const std::vector<double>& weights, const ModelCloud& model,
                           const IterativeWeopaConfig& config) {
  RestartSearch search(scan, weights, model, config);
  search.run_principled();
  search.run_random();
  return search.result();
}

WeopaResult refine_search(const Points& scan, const std::vector<double>& weights, const ModelCloud& model,
                          const CoarseSearch& coarse, const IterativeWeopaConfig& config) {
  WeopaResult best;
  if (scan.empty() || model.tree.empty() || coarse.minima.empty()) return best;
  Points medium;
  std::vector<double> medium_w;
  subset(scan, weights, config.refine_points, medium, medium_w);
  // Coarse to fine: the candidates compete on a medium subset, only the winner is fitted on
  // every point (the full fit dominated the cost when all candidates got it).
  WeopaConfig medium_cfg = config.fit;
  medium_cfg.max_iterations = config.refine_iterations;
  Similarity winner;
  double winner_error = std::numeric_limits<double>::infinity();
  for (const auto& s0 : coarse.minima) {
    const WeopaResult fit = fit_weopa(medium, medium_w, model.tree, s0, medium_cfg);
    if (fit.mse_m2 < winner_error) { winner_error = fit.mse_m2; winner = fit.transform; }
  }
  best = fit_weopa(scan, weights, model.tree, winner, config.fit);
  best.starts = coarse.starts;
  best.minima = coarse.new_minima;
  return best;
}

WeopaResult iterative_weopa(const Points& scan, const std::vector<double>& weights, const ModelCloud& model,
                            const IterativeWeopaConfig& config) {
  return refine_search(scan, weights, model, coarse_search(scan, weights, model, config), config);
}

}  // namespace hybridcell::parts
