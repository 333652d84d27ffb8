// Joint correspondences between two unsynchronised skeleton sensors: each TRACKED joint of a
// frame of sensor A paired with the same joint of the same person seen by sensor B, B's position
// interpolated linearly to A's capture time between B's two frames around it. The raw material
// of the extrinsic calibration (extrinsic_calibration.hpp) and of its check
// (calibration_monitor.hpp).
//
// Units: m in each sensor's own frame, µs in the common time base. Allocates (appends to a
// vector); meant for calibration and monitoring, not for the fusion cycle.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "hybridcell/hw/skeleton.hpp"

namespace hybridcell::tracking {

struct JointMatch {
  Eigen::Vector3d in_a = Eigen::Vector3d::Zero();  // joint in sensor A's frame
  Eigen::Vector3d in_b = Eigen::Vector3d::Zero();  // the same joint in B's frame, at A's time
  std::uint64_t t_us = 0;                          // A's capture time
  std::uint8_t joint = 0;                          // hw::Joint index
};

struct MatchConfig {
  // B's frames around A's capture time may be at most this far apart (two 30 Hz periods and
  // jitter): over one dropped frame the interpolation error of a swinging foot stays ~1 cm.
  double max_bracket_s = 0.07;
  // With `a_from_b` given, A's body pairs with B's interpolated body whose joints lie within this
  // median distance (and nearest); without it only frames with exactly one body on both sides
  // pair, since before calibration nothing tells two people apart.
  double max_pair_m = 0.5;
};

// Appends the matches of every frame of `a` with the frames of `b` (both one sensor's frames,
// sorted by capture time). Returns how many frames of `a` contributed. Cost O(|a| + |b|) frames.
int match_joints(const std::vector<hw::SkeletonFrame>& a, const std::vector<hw::SkeletonFrame>& b,
                 const Eigen::Isometry3d* a_from_b, const MatchConfig& config,
                 std::vector<JointMatch>* out);

}  // namespace hybridcell::tracking
