// Extrinsic calibration from people: every sensor's pose in the cell frame, estimated from the
// skeletons of one person walking through the sensors' shared views (no checkerboard).
//
// 1. Per sensor pair, joint correspondences over time (joint_matches.hpp; frames with exactly
//    one body on both sides, so that nothing has to be known beforehand).
// 2. Per pair, the rigid motion B→A by Kabsch/Umeyama (without scale) inside RANSAC on 3-match
//    samples, refined on its inliers.
// 3. A global adjustment over all pairs: Gauss–Newton on every joint residual
//    T_a·p_a − T_b·p_b (cell frame), Huber-weighted, started from a spanning tree of the best
//    pairs, with the reference sensor held at its surveyed pose (the anchor to the cell frame).
//
// The initial calibration supplies the sensors' ids, names and the reference's pose; the other
// sensors' initial poses are not needed (they are only compared with the result). Throws
// CalibrationError naming the sensors and the reason when the input cannot determine a sensor:
// too few shared frames, a person who hardly moved (degenerate motion), or too few inliers.
// Units: m, rad, µs. Allocates; an offline tool, cost O(pairs × matches × iterations).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hybridcell/hw/skeleton.hpp"
#include "hybridcell/tracking/calibration.hpp"
#include "hybridcell/tracking/joint_matches.hpp"

namespace hybridcell::tracking {

struct ExtrinsicConfig {
  MatchConfig match;
  int min_shared_frames = 150;    // 5 s of 30 Hz frames seen by both sensors of a pair
  double min_travel_m = 0.5;      // the person's hip path must span this (std. dev. × 4)
  double min_thickness_m = 0.05;  // smallest std. dev. of the matched joints: not planar
  int ransac_iterations = 300;    // 3-match samples per pair
  double inlier_m = 0.15;         // residual of an inlier (two sensors' noise, ~40 mm/axis)
  double min_inlier_share = 0.5;
  // Global adjustment: quadratic below, linear above. Weighting the residuals by the joints'
  // range-dependent noise instead bought nothing over 10 seeds (worst 8.7 mm against 8.4 mm).
  double huber_m = 0.05;
  int max_iterations = 20;       // Gauss–Newton steps
  double converged_step = 1e-7;  // m or rad: stop when no sensor moves more
  std::uint64_t seed = 1;        // RANSAC's samples (reproducible)
};

struct PairEstimate {
  std::uint16_t a = 0, b = 0;
  int shared_frames = 0;
  std::size_t matches = 0, inliers = 0;
  double rms_m = 0;     // inlier residual after the global adjustment
  bool used = false;    // enough shared frames, motion and inliers to enter the adjustment
  std::string problem;  // why not, when !used ("40 shared frames, need 150", ...)
};

struct SensorResidual {
  std::uint16_t sensor_id = 0;
  std::size_t matches = 0;  // inlier joint matches with other sensors
  double rms_m = 0;         // their residual after the adjustment
  double moved_m = 0;       // how far the result lies from the initial calibration
  double moved_rad = 0;
};

struct ExtrinsicResult {
  Calibration calibration;  // in the initial file's sensor order, reference unchanged
  std::vector<SensorResidual> sensors;
  std::vector<PairEstimate> pairs;
  int iterations = 0;
};

// Rigid motion minimising Σ w·|a − (R·b + t)|² (Kabsch 1976 / Umeyama 1991 without scale).
// `a`, `b` and `w` have equal size ≥ 3; degenerate input yields the best rotation SVD gives.
Eigen::Isometry3d fit_rigid(const std::vector<Eigen::Vector3d>& a,
                            const std::vector<Eigen::Vector3d>& b, const std::vector<double>& w);

// `frames`: every sensor's frames, any order (capture times in the common time base).
ExtrinsicResult calibrate_extrinsics(const std::vector<hw::SkeletonFrame>& frames,
                                     const Calibration& initial, std::uint16_t reference_id,
                                     const ExtrinsicConfig& config = {});

// Angle of the rotation between two poses (rad) and the distance of their origins (m).
double rotation_between(const Eigen::Isometry3d& x, const Eigen::Isometry3d& y);
double distance_between(const Eigen::Isometry3d& x, const Eigen::Isometry3d& y);

}  // namespace hybridcell::tracking
