// The simulated human's ground truth, as the verifier reads it: the true (unpadded) body as
// capsules between true joint positions, one text line per sample.
//
//   truth t=<CLOCK_MONOTONIC s, %.6f> person=<id> capsules=<ax,ay,az,bx,by,bz,r;...>
//
// Cell frame, metres. Blank lines and lines starting with '#' are ignored; any other line that
// is not a complete truth line is an error naming the line. Within one person, t must increase.
// The writer and body_capsules() allocate nothing beyond the caller's string; the parser
// allocates (a log is read once, after the run).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "hybridcell/humans/retarget.hpp"

namespace hybridcell::verify {

struct BodyCapsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // segment end points, m, cell frame
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius_m = 0;
};

// 19 bones of the Kinect tree (the wrist-hand bones extended to the fingertips) + the head.
inline constexpr std::size_t kBodyCapsules = 20;
using BodyCapsules = std::array<BodyCapsule, kBodyCapsules>;

// The true body of a 1.75 m worker (the stature sim/humans retargets to) from a pose:
// radii are P50 segment girths of adult men / 2 pi (DIN 33402-2, table in docs/reliability.md
// "Ground-truth checks"), not padded. Non-finite joints give non-finite capsules.
BodyCapsules body_capsules(const humans::Pose& pose);

struct TruthSample {
  double t_s = 0;  // CLOCK_MONOTONIC
  std::uint32_t person = 0;
  std::vector<BodyCapsule> capsules;  // 1..kMaxCapsulesPerLine
};
inline constexpr std::size_t kMaxCapsulesPerLine = 64;

// Appends one line (with '\n') to `*out`. `count` capsules from `capsules`.
void append_truth_line(double t_s, std::uint32_t person, const BodyCapsule* capsules,
                       std::size_t count, std::string* out);

// Parses one line. False with `*error` saying what is wrong (no line number: the caller adds it).
[[nodiscard]] bool parse_truth_line(std::string_view line, TruthSample* out, std::string* error);

struct TruthLog {
  std::vector<TruthSample> samples;  // in file order
};

// Parses a whole log. False with `*error` = "line N: ..." for the first bad line, a time that
// does not increase for a person, or a log without any sample.
[[nodiscard]] bool parse_truth_log(std::string_view text, TruthLog* out, std::string* error);
[[nodiscard]] bool load_truth_log(const std::string& path, TruthLog* out, std::string* error);

}  // namespace hybridcell::verify
