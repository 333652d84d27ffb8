// The true body at an instant and its gap to posed links. Internal to hc_verify.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "hybridcell/safety/kinematics.hpp"
#include "hybridcell/verify/truth_log.hpp"

namespace hybridcell::verify {

struct PersonTruth {
  std::vector<const TruthSample*> samples;  // increasing t
};

// A body capsule with its bounding sphere, for culling.
struct Piece {
  Eigen::Vector3d a, b, mid;
  double r = 0, reach = 0;
};

// All pieces of the bodies at one instant and a sphere around all of them.
struct Body {
  std::vector<Piece> pieces;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double reach = 0;
  void clear() { pieces.clear(); }
  void close();  // computes centre and reach from pieces
};

enum class Cover { kOk, kOutside, kGap };

// Appends the person's body at t, linearly interpolated between the bracketing samples.
Cover body_at(const PersonTruth& p, double t, double max_gap_s, Body* out);

// Smallest gap between the body and the posed links whose bit is set in `links`; `bound`: only
// values below it matter (the result is `bound` when none is lower).
double body_robot_gap(const Body& body, const safety::RobotPose& pose, double bound,
                      std::uint32_t links = ~0u);

}  // namespace hybridcell::verify
