// libFuzzer target: arbitrary text as a robot description file (config/robots/*.robot).
// A model the parser accepts must be one the safety core can use: finite, in range, and
// accepted again by finalize_robot_model; forward kinematics on it stays finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "hybridcell/safety/kinematics.hpp"
#include "hybridcell/safety/robot_model.hpp"

using namespace hybridcell::safety;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  RobotModel model;
  std::string error;
  if (!parse_robot_model(text, &model, &error)) {
    if (error.empty()) __builtin_trap();  // every refusal names its reason
    return 0;
  }
  if (model.joint_count < 1 || model.joint_count > kMaxRobotJoints) __builtin_trap();
  if (!std::isfinite(model.reach_m) || model.reach_m < 0) __builtin_trap();
  if (!finalize_robot_model(&model, &error)) __builtin_trap();
  JointVector q{};
  for (std::size_t j = 0; j < model.joint_count; ++j) q[j] = model.joints[j].max_rad;
  RobotPose pose;
  forward_kinematics(model, q, &pose);
  if (!pose.tool_point.allFinite()) __builtin_trap();
  return 0;
}
