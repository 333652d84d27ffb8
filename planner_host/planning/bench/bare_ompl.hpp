// The benchmark's baseline for the narrow-passage puzzles (issue 23): OMPL RRT-Connect over SE(3)
// with FCL discrete collision checks, set up the way OMPL.app's SE3RigidBodyPlanning does by
// default (default range, default 1 % validity-checking resolution, default SE(3) metric in the
// manifest's declared units (mm or m, as OMPL.app would read the model), no path simplification)
// and none of the planner's tuning. It solves the same problem as the removal stage: the moving
// part from its assembled pose to any of the six poses straight out of the obstacles' box, within
// the same state bounds. Bench only.
#pragma once

#include "hybridcell/planning/manifest.hpp"

#include <vector>

namespace hybridcell::planning::bench {

struct BareRun {
  bool solved{false};
  double wall_s{0};
  std::size_t waypoints{0};  // of the raw RRT-Connect path
};

// Plans manifest part `moving` out of all other parts (raw meshes, no contact tolerance) with
// OMPL seeded by `seed` (OMPL's generator is process-wide: this reseeds it, so call it before or
// after, not during, other OMPL work). Stops after budget_s of wall time (solved = false).
[[nodiscard]] BareRun bare_rrt_connect(const Manifest& manifest, int moving, unsigned seed,
                                       double budget_s);

}  // namespace hybridcell::planning::bench
