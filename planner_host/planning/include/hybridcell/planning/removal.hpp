// Removal tests: can a group of parts leave the assembly formed by the obstacles?
// Two stages (Morato, Kaipa, Gupta 2013): a straight-line sweep along the axes and the
// moving parts' dominant face normals (the directions in which flat contacts can separate),
// then OMPL RRT-Connect over translations and over SE(3), the two searches interleaved in growing
// slices of iterations (neither can use up the budget before the other starts; a seed repeats),
// with FCL collision checks. The SE(3) metric is unit-free: a rotation by angle a counts as the arc
// radius * a that the moving group's farthest point sweeps, so nearest neighbours, range and check
// spacing mean the same for a part in mm or m. A found path is simplified and shortcut (OMPL
// PathSimplifier) and replayed by path_is_free before it is returned. "Touching is not colliding"
// comes from the scene's contact tolerance. A sampling planner can prove a path exists, never that
// none does: a failed search is kUnknown, and callers must never read it as "cannot be removed".
#pragma once

#include "hybridcell/planning/collision.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hybridcell::planning {

enum class RemovalOutcome { kRemovable, kUnknown };
enum class RemovalMethod { kNone, kDirectional, kTranslationRrt, kSe3Rrt };
[[nodiscard]] const char* to_string(RemovalMethod method);

// Called after every round of the motion planner's slices (a few thousand RRT-Connect iterations
// at most, about a second or less of CPU).
struct RemovalProgress {
  double elapsed_s;  // of this removal test's motion planning
  double budget_s;   // RemovalConfig::test_budget_s
  long states;       // in both searches' trees
};

struct RemovalConfig {
  // Collision-check spacing along every path: no point of the moving group moves more than this
  // between two checks (so a wall thinner than this could be tunnelled through; the manifest's
  // step must stay below the thinnest wall).
  double step_m{0.002};
  double margin_m{0.02};      // how far past the obstacles' box a path must end
  double test_budget_s{0.3};  // wall time of one test's motion planning (both searches); 0: none
  double simplify_budget_s{1.0};  // at most, for simplifying a found path
  std::function<void(const RemovalProgress&)> progress;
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
  // Motion planning only: wall time of the search, waypoints of the raw path before
  // simplification (the path above is the simplified one).
  double search_s{0};
  std::size_t raw_waypoints{0};
};

// Stage one only. Cost: directions x (path length / step) collision queries at most.
[[nodiscard]] RemovalResult directional_removal(CollisionScene& scene,
                                                const std::vector<int>& moving,
                                                const std::vector<int>& obstacles,
                                                const RemovalConfig& config);
// Stage two only (OMPL; translation and SE(3) interleaved), bounded by test_budget_s. A search
// that runs out of budget is kUnknown with a note naming the budget, never "cannot be removed".
[[nodiscard]] RemovalResult rrt_removal(CollisionScene& scene, const std::vector<int>& moving,
                                        const std::vector<int>& obstacles,
                                        const RemovalConfig& config);
// Stage two as a search that can be resumed: each run() continues the same two trees where the
// last stopped, so a caller that deepens its budget (the planner's passes) loses no work. Borrows
// the scene, which must outlive it. Building it costs two OMPL set-ups (no search).
class RemovalSearch {
 public:
  RemovalSearch(CollisionScene& scene, std::vector<int> moving, std::vector<int> obstacles,
                RemovalConfig config);
  ~RemovalSearch();
  RemovalSearch(const RemovalSearch&) = delete;
  RemovalSearch& operator=(const RemovalSearch&) = delete;
  // Searches for up to budget_s more wall time. kRemovable with the simplified path, or
  // kUnknown with a note naming the time searched so far.
  [[nodiscard]] RemovalResult run(double budget_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Both stages.
[[nodiscard]] RemovalResult test_removal(CollisionScene& scene, const std::vector<int>& moving,
                                         const std::vector<int>& obstacles,
                                         const RemovalConfig& config);

// Replays a removal path against the obstacles at step_m resolution (rotations are
// interpolated by slerp about the moving group's assembled box centre). True if free.
[[nodiscard]] bool path_is_free(CollisionScene& scene, const std::vector<int>& moving,
                                const std::vector<Displacement>& path,
                                const std::vector<int>& obstacles, double step_m);

// Total rotation along a path (sum of the angles between consecutive waypoints), degrees.
[[nodiscard]] double path_rotation_deg(const std::vector<Displacement>& path);

// Seeds OMPL's process-wide generator (the generator that seeds every later planner's sampler),
// so searches started after the call repeat for a seed.
void seed_motion_planner(unsigned seed);

}  // namespace hybridcell::planning
