// The paper's comparison: classical ICP and Generalized-ICP (PCL) on the same cluster, model cloud
// and starts as Iterative-WEOPA (principled_starts plus the same number of random restarts).
// Rigid: no scale. One PCL translation unit.
#pragma once

#include <string>
#include <vector>

#include "hybridcell/parts/identify.hpp"

namespace hybridcell::parts {

// The baselines' decision: ranking sorted by MSE, margin (runner-up - best) / best; "known" when
// the best misfit is at most accept_mse_m2 and the margin at least min_margin, else the reason.
void rank_and_decide(Identification& id, double accept_mse_m2, double min_margin);

// A rigid pose as the 4x4 float matrix PCL registration takes as its guess.
[[nodiscard]] inline Eigen::Matrix4f to_matrix(const Similarity& s) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.topLeftCorner<3, 3>() = s.rotation.cast<float>();
  m.topRightCorner<3, 1>() = s.translation.cast<float>();
  return m;
}

enum class BaselineMethod { kIcp, kGicp };

struct BaselineConfig {
  BaselineMethod method = BaselineMethod::kIcp;
  int max_iterations = 30;                 // per start
  double max_correspondence_m = 0.02;
  int random_starts = 3;                   // after the 5 principled starts (PCL ICP is ~10x slower per start)
  std::size_t max_cluster_points = 400;    // same stride-down as identify_cluster
  double accept_mse_m2 = 0.09e-4;          // same threshold and margin as WEOPA's IdentifyConfig
  double min_margin = 0.10;
  std::uint64_t seed = 7;
};

// Holds the PCL copies of the model clouds, their k-d trees and (GICP) target covariances, built
// once, so a query pays only for registration, as Iterative-WEOPA does.
class BaselineIdentifier {
 public:
  BaselineIdentifier(const std::vector<PartModel>& models, const BaselineConfig& config);
  ~BaselineIdentifier();
  BaselineIdentifier(const BaselineIdentifier&) = delete;
  BaselineIdentifier& operator=(const BaselineIdentifier&) = delete;

  // Same contract as identify_cluster: scores are PCL's fitness (mean squared NN distance, m^2),
  // noise-compensated like WEOPA's misfit; scale is always 1. Never throws.
  [[nodiscard]] Identification identify(const Points& cluster, const Eigen::Vector3d& sensor_origin,
                                        const KinectNoiseModel& noise) const;

 private:
  struct Impl;
  Impl* impl_;  // owned
};

}  // namespace hybridcell::parts
