// Removal tests: can a group of parts leave the assembly formed by the obstacles?
// Two stages (Morato, Kaipa, Gupta 2013): a straight-line sweep along the axes and the
// moving parts' dominant face normals (the directions in which flat contacts can separate),
// then OMPL RRT-Connect, first over translations, then over SE(3), with FCL collision checks.
// "Touching is not colliding" comes from the scene's contact tolerance.
// A sampling planner can prove a path exists, never that none does: a failed search is
// kUnknown, and callers must never read it as "cannot be removed".
#pragma once

#include "hybridcell/planning/collision.hpp"

#include <string>
#include <vector>

namespace hybridcell::planning {

enum class RemovalOutcome { kRemovable, kUnknown };
enum class RemovalMethod { kNone, kDirectional, kTranslationRrt, kSe3Rrt };
[[nodiscard]] const char* to_string(RemovalMethod method);

struct RemovalConfig {
  double step_m{0.002};       // collision-check spacing along every path
  double margin_m{0.02};      // how far past the obstacles' box a path must end
  double test_budget_s{0.3};  // per OMPL stage; 0 disables motion planning
  bool use_motion_planning{true};
  // Against gravity (unit, world): tried first of all straight directions, so that where several
  // are free the part is lifted out, and its reversed path (the insertion) drops along gravity.
  Eigen::Vector3d up{Eigen::Vector3d::UnitZ()};
};

struct RemovalResult {
  RemovalOutcome outcome{RemovalOutcome::kUnknown};
  RemovalMethod method{RemovalMethod::kNone};
  // Waypoints from the assembled pose (identity) to a pose clear of the obstacles; straight
  // segments between them are collision-free at step_m resolution. Empty when kUnknown.
  std::vector<Displacement> path;
  std::string note;  // why kUnknown ("blocked in 14 directions, RRT budget spent", ...)
};

// Stage one only. Cost: directions x (path length / step) collision queries at most.
[[nodiscard]] RemovalResult directional_removal(CollisionScene& scene,
                                                const std::vector<int>& moving,
                                                const std::vector<int>& obstacles,
                                                const RemovalConfig& config);
// Stage two only (OMPL; translation then SE(3)), each stage bounded by test_budget_s.
[[nodiscard]] RemovalResult rrt_removal(CollisionScene& scene, const std::vector<int>& moving,
                                        const std::vector<int>& obstacles,
                                        const RemovalConfig& config);
// Both stages.
[[nodiscard]] RemovalResult test_removal(CollisionScene& scene, const std::vector<int>& moving,
                                         const std::vector<int>& obstacles,
                                         const RemovalConfig& config);

// Replays a removal path against the obstacles at step_m resolution (rotations are
// interpolated by slerp about the moving group's assembled box centre). True if free.
[[nodiscard]] bool path_is_free(CollisionScene& scene, const std::vector<int>& moving,
                                const std::vector<Displacement>& path,
                                const std::vector<int>& obstacles, double step_m);

// Seeds OMPL's process-wide generator; effective only before the first OMPL query.
void seed_motion_planner(unsigned seed);

}  // namespace hybridcell::planning
