// The robot description: a serial chain of revolute joints with a capsule around every link,
// joint limits, speed/acceleration bounds and the stopping behaviour the controller documents.
// The same struct drives safety_mcu's roll-out, kuka_sim and the planner host, so all three
// agree on where the robot is. File format: docs/safety.md ("Robot description files").
//
// Chain convention (zero posture = all joint frames parallel to the base frame):
//   frame 0 = robot base, placed in the cell by (base_rotation, base_position);
//   joint i's frame sits at `origin` (m) in frame i-1 and rotates about `axis` (unit, frame i-1
//   = frame i at q_i = 0); the tool point sits at `tool_offset` in the last joint's frame.
// Link capsule k (k = 0..joint_count) spans point k to point k+1 of the chain
// [base origin, joint 1 origin, ..., joint n origin, tool point] with radius link_radius_m[k].
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "hybridcell/safety/robot_io.hpp"
#include "hybridcell/safety/stopping_data.hpp"

namespace hybridcell::safety {

inline constexpr std::size_t kMaxCapsules = kMaxRobotJoints + 1;
inline constexpr std::size_t kStopCategoryCount = 3;  // KUKA STOP 0, STOP 1, STOP 2

using JointVector = std::array<double, kMaxRobotJoints>;

struct JointModel {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // m, in the previous joint's frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // unit vector, same frame
  double min_rad = 0;
  double max_rad = 0;
  double max_speed_rad_s = 0;
  double max_accel_rad_s2 = 0;  // worst-case acceleration during the reaction time
  double max_decel_rad_s2 = 0;  // slowest braking deceleration the stopping data guarantees
};

// Stopping data for one stop category, per joint, at 100 % speed, maximum extension and
// maximum payload (the worst case KUKA's specifications tabulate). Times include the
// controller's own reaction.
struct StopData {
  JointVector time_s{};
  JointVector angle_rad{};
};

struct RobotModel {
  std::string name;
  std::size_t joint_count = 0;  // 1..kMaxRobotJoints
  std::array<JointModel, kMaxRobotJoints> joints{};
  Eigen::Vector3d tool_offset = Eigen::Vector3d::Zero();  // m, in the last joint's frame
  std::array<double, kMaxCapsules> link_radius_m{};       // joint_count + 1 used
  double reaction_time_s = 0;  // controller: stop request received -> braking begins
  std::array<StopData, kStopCategoryCount> stop{};
  // ISO 10218-1 Annex B stopping data (stopping_data.hpp), named by the optional key
  // `stopping_data` (a path relative to the robot file). parse_robot_model keeps the name only;
  // load_robot_model reads the table. The roll-out's braking time is never below it.
  std::string stopping_file;
  StoppingTable stopping{};
  Eigen::Matrix3d base_rotation = Eigen::Matrix3d::Identity();  // base frame in the cell frame
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();      // m, cell frame

  // Derived by parse_robot_model / finalize_robot_model, never read from the file:
  // lever_m[j][k] bounds the distance from joint j's axis to any point of capsule k
  // (0 when joint j does not move capsule k): the sum of the lengths of links j+1..k.
  std::array<std::array<double, kMaxCapsules>, kMaxRobotJoints> lever_m{};
  std::array<double, kMaxCapsules> link_length_m{};
  double reach_m = 0;  // sum of all link lengths from the base origin to the tool point
};

// Checks the numbers of a model built in code and fills its derived fields. Returns false with
// `*error` naming the field when something is absurd (zero axis, min >= max, speed <= 0, ...).
[[nodiscard]] bool finalize_robot_model(RobotModel* model, std::string* error);

// Parses a robot description (text of a .robot file). Returns false and sets `*error` to a
// message that names the bad key and line; `*out` is then unspecified. Allocates; config time.
[[nodiscard]] bool parse_robot_model(std::string_view text, RobotModel* out, std::string* error);

// Reads and parses a .robot file and the stopping data file it names (relative to the robot
// file's folder); errors are prefixed with the path of the file at fault.
[[nodiscard]] bool load_robot_model(const std::string& path, RobotModel* out, std::string* error);

// Rotation matrix from roll, pitch, yaw (rad) about x, y, z, applied in that order (R = Rz Ry Rx).
Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw);

}  // namespace hybridcell::safety
