// The part of the cell configuration (config/cell/*.json, format "hybridcell-cell/1", owned by
// planner_host/cell) that robot motion needs: where the robot stands, its home posture, the table,
// the fixture and control point 2. Unknown keys are ignored. Units: metres, degrees in *_deg keys,
// radians in *_rad keys; cell frame, z up.
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "hybridcell/hw/motion_job.hpp"
#include "hybridcell/safety/robot_model.hpp"

namespace hybridcell::motion {

struct CellLayout {
  std::string manifest_path;  // resolved against the config file's folder
  std::string robot_path;     // same
  Eigen::Vector3d base_position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d base_rpy_deg = Eigen::Vector3d::Zero();
  hw::JointArray home_q_rad{};
  std::size_t home_joint_count = 0;
  Eigen::Vector3d table_center_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d table_size_m = Eigen::Vector3d::Zero();          // full extents
  Eigen::Isometry3d fixture_pose = Eigen::Isometry3d::Identity();  // product frame in the cell
  Eigen::Vector3d cp2_place_m = Eigen::Vector3d::Zero();           // where the human puts parts
};

// Reads the cell config. Returns false and sets *error (naming the file and the key path, e.g.
// "robot.base_position_m: expected 3 numbers") on a missing file, bad JSON or a bad value.
[[nodiscard]] bool load_cell_layout(const std::string& path, CellLayout* out, std::string* error);

// Places the robot model in the cell (base_position / base_rotation from the layout).
void apply_base(const CellLayout& layout, safety::RobotModel* robot);

}  // namespace hybridcell::motion
