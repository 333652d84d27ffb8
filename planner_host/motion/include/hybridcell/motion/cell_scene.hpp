// The robot's collision world for motion planning: the cell's fixed obstacles (table, fixture),
// the parts already in the assembly at their assembled poses, a part lying at control point 2,
// the part in the gripper (attached to the tool), extra boxes (walls, guards), and the robot's
// links as the capsules of its description file (the gripper as a cylinder, see SceneConfig).
//
// Geometry is FCL (BVH meshes for parts, primitives for the rest). Units: metres, cell frame.
// Not thread-safe: queries reuse FCL storage, so give each planning thread its own scene.
// Cost of in_collision(): one forward kinematics plus a broad-phase AABB test per pair and an
// FCL narrow-phase test for each pair whose boxes overlap (tens of µs for the jet-engine cell).
// Failure modes: the factory and setters return false with a message (unknown part, absurd
// numbers); queries never throw.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "hybridcell/hw/motion_job.hpp"
#include "hybridcell/motion/cell_layout.hpp"
#include "hybridcell/planning/manifest.hpp"
#include "hybridcell/safety/robot_model.hpp"

namespace hybridcell::motion {

using hw::JointArray;

struct SceneConfig {
  // The gripper between the flange and the tool point: a cylinder of this radius that stops
  // finger_length_m short of the tool point (the fingers themselves are thin and not modelled).
  double gripper_radius_m = 0.045;
  double finger_length_m = 0.04;
  // Robot links other than the gripper use the description file's capsule radii (which hold
  // >= 10 mm margin around the housings); `link_padding_m` is added on top.
  double link_padding_m = 0.0;
};

// Which pair collided (for error messages and tests).
struct ContactReport {
  std::string robot_part;  // "link 3", "gripper", "held part MAIN FAN"
  std::string obstacle;    // "table", "fixture", "assembled FRONT SHAFT", "box wall", ...
};

class CellScene {
 public:
  // Builds the scene. `robot` must be finalized and already placed (apply_base). The manifest
  // is the planning module's (meshes loaded). Returns nullptr and sets *error on bad input.
  static std::unique_ptr<CellScene> create(const CellLayout& layout,
                                           const planning::Manifest& manifest,
                                           const safety::RobotModel& robot,
                                           const SceneConfig& config, std::string* error);
  ~CellScene();
  CellScene(const CellScene&) = delete;
  CellScene& operator=(const CellScene&) = delete;

  // The parts already in the assembly (at fixture * assembled pose). Unknown name -> false.
  [[nodiscard]] bool set_assembled(const std::vector<std::string>& parts, std::string* error);
  // A part lying at control point 2 (cell-frame pose) or none (empty name). The gripper may
  // touch it (it is what the gripper takes); the other links may not.
  [[nodiscard]] bool set_part_at_cp2(const std::string& part, const Eigen::Isometry3d& pose,
                                     std::string* error);
  // The part held by the gripper: pose of the part in the tool frame, or none (empty name).
  [[nodiscard]] bool attach(const std::string& part, const Eigen::Isometry3d& tool_T_part,
                            std::string* error);
  // An extra box obstacle (half extents in m, centre pose in the cell frame); returns false for
  // non-positive or non-finite sizes.
  [[nodiscard]] bool add_box(const std::string& name, const Eigen::Isometry3d& pose,
                             const Eigen::Vector3d& half_extents_m, std::string* error);
  void clear_boxes();

  [[nodiscard]] bool holding() const;
  // Largest distance from the tool point to any point of the held part (m); 0 when none.
  [[nodiscard]] double held_extent_m() const;

  // True when the robot at q (or the held part) overlaps any obstacle; fills *why if given.
  // Non-finite q counts as a collision. `tolerant_held`: the held part is tested as its inward
  // copy (2 x the manifest's contact tolerance, the planning module's model), so faces it
  // touches do not count; used only for the lift off CP2 and the final insertion.
  [[nodiscard]] bool in_collision(const JointArray& q, ContactReport* why = nullptr,
                                  bool tolerant_held = false);
  // True when the held part, where the gripper at q holds it, overlaps an assembled part by
  // more than the contact tolerance (touching faces are allowed). No part held -> false.
  [[nodiscard]] bool held_part_overlaps_assembly(const JointArray& q);

  // Tool frame at q: origin at the tool point, x axis = approach direction (flange -> tool).
  [[nodiscard]] Eigen::Isometry3d tool_pose(const JointArray& q) const;
  // Pose of a part in the assembled product, cell frame (fixture * manifest pose).
  [[nodiscard]] bool assembled_pose(const std::string& part, Eigen::Isometry3d* pose) const;
  // Height of the part's mesh along its own +z axis (m): max z of its vertices.
  [[nodiscard]] bool part_top_z(const std::string& part, double* top_m) const;
  [[nodiscard]] bool part_radius(const std::string& part, double* radius_m) const;
  // How far `part` must back off from its assembled pose, against the unit insertion direction
  // `dir`, until no point of it is below (along dir) the top of any part in `assembled` (m;
  // 0 when it already is). The pre-place posture sits at least this far back, so the free
  // motion never has to thread the part into the assembly. Unknown names are skipped.
  [[nodiscard]] double insertion_clearance_m(const std::string& part,
                                             const std::vector<std::string>& assembled,
                                             const Eigen::Vector3d& dir) const;

  const safety::RobotModel& robot() const;
  const CellLayout& layout() const;

 private:
  CellScene();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hybridcell::motion
