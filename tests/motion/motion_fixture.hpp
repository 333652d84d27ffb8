// The jet-engine cell for the motion tests: the shipped cell config and manifest, with the robot
// base on the 0.8 m pedestal docs/motion.md proposes (the shipped base at z = 0 cannot reach the
// table top). Loading errors fail the test with the loader's message.
#pragma once

#include <memory>
#include <string>

#include "hybridcell/motion/cell_layout.hpp"
#include "hybridcell/motion/cell_scene.hpp"
#include "hybridcell/motion/motion_planner.hpp"
#include "hybridcell/planning/manifest.hpp"

#include <CppUTest/TestHarness.h>

namespace hybridcell::test {

inline constexpr double kPedestalZ = 0.8;

struct MotionCell {
  motion::CellLayout layout;
  safety::RobotModel robot;
  planning::Manifest manifest;
  std::unique_ptr<motion::CellScene> scene;

  MotionCell() {
    std::string err;
    if (!motion::load_cell_layout(HC_SOURCE_DIR "/config/cell/jet_engine_sim.json", &layout,
                                  &err)) {
      FAIL(err.c_str());
    }
    layout.base_position_m.z() = kPedestalZ;
    if (!safety::load_robot_model(layout.robot_path, &robot, &err)) FAIL(err.c_str());
    motion::apply_base(layout, &robot);
    manifest = planning::load_manifest(layout.manifest_path);
    scene = motion::CellScene::create(layout, manifest, robot, {}, &err);
    if (!scene) FAIL(err.c_str());
  }

  // The part standing upright on the table at CP2 (lowest vertex on the table top).
  Eigen::Isometry3d at_cp2(const std::string& part, double yaw_rad = 0.0) const {
    const planning::PartSpec& p = manifest.parts[static_cast<std::size_t>(manifest.find(part))];
    double bottom = 1e300;
    for (const Eigen::Vector3d& v : p.mesh.vertices) bottom = std::min(bottom, v.z());
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = layout.cp2_place_m - bottom * Eigen::Vector3d::UnitZ();
    pose.rotate(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
    return pose;
  }

  motion::TransferRequest request(const std::string& part,
                                  std::vector<std::string> assembled) const {
    motion::TransferRequest r;
    r.q_start = layout.home_q_rad;
    r.part = part;
    r.part_pose_cp2 = at_cp2(part);
    r.assembled = std::move(assembled);
    return r;
  }
};

}  // namespace hybridcell::test
