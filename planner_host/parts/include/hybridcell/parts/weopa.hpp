// Iterative-WEOPA (paper section 5.1, algorithms 1 and 2): weighted extended orthogonal
// Procrustes registration estimating scale s, rotation R and translation t that map a scanned
// cluster X onto a part's model cloud Y, min sum_i w_i |s R x_i + t - y_i|^2, with y_i the nearest
// model point (k-d tree). Each step is a Newton step when the full Hessian is positive definite and
// a Gauss-Newton step otherwise. Algorithm 2 restarts from principled starts (centroids, principal
// axes) and then random (R0, t0, s0) until a configured number of restarts found no new minimum.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "hybridcell/parts/cloud.hpp"
#include "hybridcell/parts/kdtree.hpp"

namespace hybridcell::parts {

struct WeopaConfig {
  int max_iterations = 30;               // algorithm 1 steps per start (bound)
  double convergence_relative = 1e-5;    // stop when the error changes by less than this fraction
  double trim_fraction = 0.1;            // worst correspondences ignored (clutter, flying pixels)
  double max_rotation_step_rad = 0.35;   // trust region of one step
  double max_log_scale_step = 0.05;
  double min_scale = 0.5, max_scale = 2.0;  // scan -> model scale clamp
  bool estimate_scale = true;            // false: rigid (R, t) only
};

struct IterativeWeopaConfig {
  WeopaConfig fit;
  int max_restarts_without_new_minimum = 30;  // paper: 150 (minimum found within 35, section 5.1)
  int max_restarts = 600;                // hard bound on starts per model
  double new_minimum_relative = 0.02;    // a start is a new minimum when it beats the best by 2 %
  std::size_t coarse_points = 64;        // restarts run on this many scan points ...
  int coarse_iterations = 8;             // ... for this many steps; the best are then refined
  int refine_best = 3;                   // distinct coarse minima refined ...
  std::size_t refine_points = 1u << 20;  // ... on this many scan points (default: all) ...
  int refine_iterations = 30;            // ... for this many steps; the best one then on all points
                                         // (fewer points picked worse basins on the tests' bracket;
                                         // 10-20 steps let the tests' shaft fit the BRACKET at scale 1)
  double random_translation = 0.3;       // random t0 spread, fraction of the model radius
  double random_scale_spread = 0.08;     // s0 uniform in 1 +- this
  std::uint64_t seed = 7;
};

struct WeopaResult {
  Similarity transform;      // scan -> model frame
  double mse_m2 = 0;         // weighted mean squared correspondence distance over inliers
  double rms_unweighted_m = 0;
  int iterations = 0;        // algorithm 1 steps of the returned fit
  int newton_steps = 0, gauss_newton_steps = 0;
  int starts = 0;            // algorithm 2: starts tried
  int minima = 0;            // algorithm 2: new minima stored
  bool valid = false;        // false: empty scan or model
};

// Model cloud with its k-d tree and principal axes; build once per part (O(n log n)).
struct ModelCloud {
  KdTree tree;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: principal axes, largest first
  double radius = 0;                                   // m, max distance from centroid
};
[[nodiscard]] ModelCloud make_model_cloud(Points samples);

// Algorithm 1 from one start. weights: one per scan point (> 0) or empty for uniform.
// Cost O(iterations * |scan| * log |model|); allocates O(|scan|).
[[nodiscard]] WeopaResult fit_weopa(const Points& scan, const std::vector<double>& weights,
                                    const KdTree& model, const Similarity& start, const WeopaConfig& config);

// Algorithm 2. Deterministic for a given config.seed.
[[nodiscard]] WeopaResult iterative_weopa(const Points& scan, const std::vector<double>& weights,
                                          const ModelCloud& model, const IterativeWeopaConfig& config);

// Algorithm 2 in two halves, so that identification can compare candidates between them:
// coarse_search runs the restarts (subset, few steps) and keeps the refine_best distinct minima;
// refine_search fits them on more points and returns the best fit on all points.
// iterative_weopa(...) == refine_search(..., coarse_search(...)).
struct CoarseSearch {
  std::vector<Similarity> minima;  // distinct, best coarse error first
  double best_error_m2 = std::numeric_limits<double>::infinity();  // coarse MSE of minima[0]
  int starts = 0, new_minima = 0;
};
[[nodiscard]] CoarseSearch coarse_search(const Points& scan, const std::vector<double>& weights,
                                         const ModelCloud& model, const IterativeWeopaConfig& config);

// coarse_search as a resumable object: the principled starts and the random restarts can run at
// different times, so identification can look at every candidate's principled starts before it
// decides whose random restarts are worth their cost. coarse_search(...) is exactly
// run_principled(); run_random(); result(). Keeps references to scan, weights, model and config:
// they must outlive it. Not thread-safe; one object per candidate.
class RestartSearch {
 public:
  RestartSearch(const Points& scan, const std::vector<double>& weights, const ModelCloud& model,
                const IterativeWeopaConfig& config);
  // Extra starts from a global stage (feature_seeds.hpp), scan -> model; run on the coarse
  // subset like any start. Call before run_principled(): they count toward the stopping rule.
  void run_seeds(const std::vector<Similarity>& seeds);
  void run_principled();  // the principled starts (no-op after the first call)
  void run_random();      // random restarts until the stopping rule or max_restarts (bound)
  [[nodiscard]] double best_error_m2() const { return best_error_; }  // +inf before any start
  [[nodiscard]] int starts() const { return starts_; }
  [[nodiscard]] CoarseSearch result() const;

 private:
  struct Minimum { double error; Similarity t; };
  void run_one(const Similarity& s0);
  const Points& scan_;
  const ModelCloud& model_;
  const IterativeWeopaConfig& config_;
  Points coarse_;
  std::vector<double> coarse_w_;
  WeopaConfig coarse_cfg_;
  std::vector<Minimum> minima_;
  double best_error_ = std::numeric_limits<double>::infinity();
  int stale_ = 0, starts_ = 0, new_minima_ = 0;
  bool principled_done_ = false, random_done_ = false;
};
[[nodiscard]] WeopaResult refine_search(const Points& scan, const std::vector<double>& weights,
                                        const ModelCloud& model, const CoarseSearch& coarse,
                                        const IterativeWeopaConfig& config);

// Principled starts: centroid alignment with identity rotation and the 4 proper principal-axis
// alignments. Used by Iterative-WEOPA and, for a fair comparison, by the PCL ICP/GICP baselines.
[[nodiscard]] std::vector<Similarity> principled_starts(const Points& scan, const ModelCloud& model);

}  // namespace hybridcell::parts
