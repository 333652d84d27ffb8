#include "hybridcell/hw/skeleton.hpp"

#include <cmath>

namespace hybridcell::hw {
namespace {

constexpr std::array<const char*, kJointCount> kNames = {
    "HipCenter",     "Spine",      "ShoulderCenter", "Head",      "ShoulderLeft",
    "ElbowLeft",     "WristLeft",  "HandLeft",       "ShoulderRight", "ElbowRight",
    "WristRight",    "HandRight",  "HipLeft",        "KneeLeft",  "AnkleLeft",
    "FootLeft",      "HipRight",   "KneeRight",      "AnkleRight", "FootRight"};

}  // namespace

const char* joint_name(Joint j) {
  const std::size_t i = index(j);
  // cppcheck 2.10 takes the array's const char* element for an integer here (false positive).
  // cppcheck-suppress CastIntegerToAddressAtReturn
  return i < kNames.size() ? kNames[i] : "invalid";
}

std::optional<Joint> joint_from_name(std::string_view name) {
  for (std::size_t i = 0; i < kNames.size(); ++i) {
    if (name == kNames[i]) return static_cast<Joint>(i);
  }
  return std::nullopt;
}

const char* to_string(FrameCheck c) {
  switch (c) {
    case FrameCheck::kOk: return "ok";
    case FrameCheck::kTooManyBodies: return "too many bodies";
    case FrameCheck::kNonFinite: return "non-finite joint position";
    case FrameCheck::kAbsurdPosition: return "joint position beyond sensor range";
    case FrameCheck::kBadState: return "invalid joint state";
    case FrameCheck::kDuplicateBodyId: return "duplicate body id";
  }
  return "invalid";
}

FrameCheck check_frame(const SkeletonFrame& frame, double max_range_m) {
  if (frame.body_count > kMaxBodiesPerFrame) return FrameCheck::kTooManyBodies;
  for (std::size_t b = 0; b < frame.body_count; ++b) {
    const Body& body = frame.bodies[b];
    for (std::size_t o = 0; o < b; ++o) {
      if (frame.bodies[o].body_id == body.body_id) return FrameCheck::kDuplicateBodyId;
    }
    for (const JointSample& j : body.joints) {
      if (static_cast<std::uint8_t>(j.state) > static_cast<std::uint8_t>(JointState::kTracked)) {
        return FrameCheck::kBadState;
      }
      if (j.state == JointState::kNotTracked) continue;
      const auto& p = j.position_m;
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
        return FrameCheck::kNonFinite;
      }
      if (p[0] * p[0] + p[1] * p[1] + p[2] * p[2] > max_range_m * max_range_m) {
        return FrameCheck::kAbsurdPosition;
      }
    }
  }
  return FrameCheck::kOk;
}

}  // namespace hybridcell::hw
