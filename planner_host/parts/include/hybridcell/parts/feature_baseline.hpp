// The feature-based baseline of the general part set (issue 24): the pipeline a new user would
// reach for first, in PCL. Per candidate: FPFH descriptors on a voxelised cloud with normals,
// SampleConsensusPrerejective (RANSAC over descriptor matches, pre-rejecting by edge lengths),
// then point-to-point ICP; the candidate with the lowest error wins. Rigid (no scale).
// Scores are the same trimmed, noise-weighted MSE as identify_cluster, so the comparison is of
// the registration, not of the scoring. One PCL translation unit (feature_baseline.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hybridcell/parts/identify.hpp"

namespace hybridcell::parts {

struct FeatureBaselineConfig {
  double voxel_m = 0.005;             // descriptor cloud spacing (scan and model)
  double normal_radius_m = 0.012;     // normal estimation neighbourhood
  double feature_radius_m = 0.03;     // FPFH neighbourhood
  int ransac_iterations = 4000;       // SampleConsensusPrerejective iterations per candidate
  double inlier_distance_m = 0.0075;  // RANSAC inlier gate (1.5 voxels)
  double inlier_fraction = 0.25;      // a hypothesis needs this share of scan points as inliers
  int icp_iterations = 30;            // point-to-point ICP after RANSAC
  double icp_correspondence_m = 0.01;
  std::size_t model_samples = 6000;      // model points with face normals, area-uniform
  std::size_t max_cluster_points = 400;  // scoring stride-down, as identify_cluster
  double accept_mse_m2 = 0.09e-4;  // same threshold as IdentifyConfig (misfit, noise-compensated)
  double min_margin = 0.0;         // "lowest error wins": no margin unless set
  std::uint64_t seed = 11;
};

// Models (FPFH descriptors, normals, k-d trees) are prepared once in the constructor.
// models[i] and meshes[i] describe the same part (meshes give the surface normals' orientation).
class FeatureBaseline {
 public:
  FeatureBaseline(const std::vector<PartModel>& models,
                  const std::vector<const TriangleMesh*>& meshes,
                  const FeatureBaselineConfig& config);
  ~FeatureBaseline();
  FeatureBaseline(const FeatureBaseline&) = delete;
  FeatureBaseline& operator=(const FeatureBaseline&) = delete;

  // Same contract as identify_cluster (ranking by MSE, misfit against the threshold; scale 1).
  // Cost: |models| x (ransac_iterations + icp_iterations) correspondence rounds. Never throws.
  [[nodiscard]] Identification identify(const Points& cluster, const Eigen::Vector3d& sensor_origin,
                                        const KinectNoiseModel& noise) const;

 private:
  struct Impl;
  Impl* impl_;  // owned
};

}  // namespace hybridcell::parts
