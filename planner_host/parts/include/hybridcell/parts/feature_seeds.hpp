// The global stage of identification (issue 24, docs/parts.md "Global stage"): FPFH descriptors
// (PCL) on the scan and on every candidate, matched with SampleConsensusPrerejective (RANSAC over
// descriptor matches, pre-rejecting samples whose edge lengths disagree). Each candidate's
// hypothesis is a start for Iterative-WEOPA (identify_cluster's `seeds`), which stays the
// refinement; the principled and random restarts still run after it, so a wrong or missing
// hypothesis costs only its own start. Rigid (scale 1): WEOPA estimates the scale from there.
// Descriptors of the models are computed once in the constructor; a query computes the scan's
// once and runs one RANSAC per candidate. PCL stays inside hc_parts_pcl (fpfh_features.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "hybridcell/parts/identify.hpp"

namespace hybridcell::parts {

struct FeatureSeedConfig {
  double voxel_m = 0.005;             // descriptor cloud spacing (scan and model), m
  double normal_radius_m = 0.012;     // scan normal neighbourhood, m
  double feature_radius_m = 0.03;     // FPFH neighbourhood, m
  int ransac_iterations = 1000;       // per candidate (the baseline uses 4000: it has no restarts)
  double inlier_distance_m = 0.0075;  // RANSAC inlier gate (1.5 voxels)
  double inlier_fraction = 0.25;      // a hypothesis needs this share of scan points as inliers
  std::size_t model_samples = 6000;   // model points with face normals, area-uniform
  // PCL's RANSAC draws from std::rand(); it is seeded with this before each candidate so a query
  // is deterministic (process-wide state: not for concurrent use with other std::rand users).
  unsigned seed = 24;
};

// One candidate's hypothesis. found = false: RANSAC did not converge (too few descriptors or no
// consensus); scan_to_model is then identity and must not be used.
struct FeatureHypothesis {
  Similarity scan_to_model;
  double inlier_fraction = 0;
  bool found = false;
};

class FeatureSeeder {
 public:
  // models[i] and meshes[i] describe the same part; the mesh gives the normals' orientation.
  // Cost: model_samples points and their FPFH per model (tens of ms each).
  FeatureSeeder(const std::vector<PartModel>& models,
                const std::vector<const TriangleMesh*>& meshes, const FeatureSeedConfig& config);
  ~FeatureSeeder();
  FeatureSeeder(const FeatureSeeder&) = delete;
  FeatureSeeder& operator=(const FeatureSeeder&) = delete;

  // One hypothesis per model, in the constructor's order. A cluster under 10 points, or one too
  // sparse for descriptors, gives every entry found = false. Never throws.
  [[nodiscard]] std::vector<FeatureHypothesis> hypotheses(
      const Points& cluster, const Eigen::Vector3d& sensor_origin) const;
  // hypotheses() as identify_cluster's seeds: the found poses, one list per model.
  [[nodiscard]] std::vector<std::vector<Similarity>> seeds(
      const Points& cluster, const Eigen::Vector3d& sensor_origin) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hybridcell::parts
