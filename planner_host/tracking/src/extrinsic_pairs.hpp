// Private to extrinsic_calibration.cpp: per sensor pair, the joint matches, their degeneracy
// checks and the RANSAC + Kabsch estimate of the pair's relative pose.
#pragma once

#include <string>
#include <vector>

#include "hybridcell/tracking/extrinsic_calibration.hpp"

namespace hybridcell::tracking {

struct PairData {
  std::size_t ia = 0, ib = 0;  // indices into the initial calibration
  std::vector<JointMatch> matches;
  std::vector<char> inlier;
  std::size_t inliers = 0;
  Eigen::Isometry3d a_from_b = Eigen::Isometry3d::Identity();
  bool used = false;
  PairEstimate summary;
};

// Every pair of calibrated sensors; frames of unknown sensors are ignored.
std::vector<PairData> estimate_pairs(const std::vector<hw::SkeletonFrame>& frames,
                                     const Calibration& initial, const ExtrinsicConfig& config);

// "sensor 3 (east) cannot be located: with 1: ...; with 2: ..." for a sensor no used pair reaches.
std::string unreachable_message(const Calibration& initial, const std::vector<PairData>& pairs,
                                std::size_t sensor);

}  // namespace hybridcell::tracking
