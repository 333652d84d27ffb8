// What sim_world needs from the cell configuration (config/cell/*.json, format
// "hybridcell-cell/1", owned by planner_host/cell): the manifest, the table, the fixture, the two
// control points with their depth sensors, and the skeleton sensors' extrinsics. Keys this
// loader does not know are ignored. Relative paths are resolved against the config's folder.
//
// Units: m, deg in the file (names say so), rad here; cell frame, z up. load_world_config()
// allocates and throws WorldConfigError naming the file and the key path of a bad value.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace hybridcell::world {

class WorldConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DepthSensorPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d look_at_m = Eigen::Vector3d::UnitX();
};

struct ControlPointConfig {
  std::string name;  // "cp1" (bin) or "cp2" (robot intake)
  Eigen::Vector3d region_min_m = Eigen::Vector3d::Zero(), region_max_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d surface_m = Eigen::Vector3d::Zero();  // cp1: bin top; cp2: the place point
  // One or more depth sensors ("sensor": one object, or "sensors": an array of 1..4); every
  // scan of the control point renders each of them, points in the cell frame.
  std::vector<DepthSensorPose> sensors;
  // The sensors' mean position: where the worker keeps out of their way from.
  [[nodiscard]] Eigen::Vector3d sensors_centre() const;
};

struct SkeletonSensorPose {
  int id = 0;
  Eigen::Isometry3d cell_from_sensor = Eigen::Isometry3d::Identity();  // Kinect skeleton axes
};

struct WorldConfig {
  std::string manifest_path;
  Eigen::Vector3d table_center_m = Eigen::Vector3d::Zero(), table_size_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d fixture_m = Eigen::Vector3d::Zero();
  double fixture_yaw_rad = 0;
  Eigen::Vector3d robot_base_m = Eigen::Vector3d::Zero();
  ControlPointConfig cp1, cp2;
  std::vector<SkeletonSensorPose> skeleton_sensors;
};

WorldConfig load_world_config(const std::string& path);

}  // namespace hybridcell::world
