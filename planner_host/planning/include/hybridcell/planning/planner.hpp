// Precedence constraints from disassembly layers (Kaipa et al. 2018, sec. 4.1, after Morato,
// Kaipa, Gupta 2013): keep the base (largest part) aside, group the rest by spatial k-means
// into k part sets, peel off removable part sets layer by layer, increase k when peeling halts,
// then recurse into each part set in the context of the assembly at the moment its layer is
// removed, so that parts can be placed one by one, as the hybrid cell places them.
// A refinement pass then drops every layer-order constraint that geometry does not need.
// Cost: O(rounds x sets) removal tests per k tried, plus O(parts^2) cheap path replays in the
// refinement. Bounded by PlannerConfig::time_budget_s; parts left when it runs out are kUnknown.
#pragma once

#include "hybridcell/planning/geometry.hpp"
#include "hybridcell/planning/manifest.hpp"
#include "hybridcell/planning/removal.hpp"
#include "hybridcell/planning/support.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hybridcell::planning {

struct PlannerConfig {
  unsigned seed{1};
  double time_budget_s{120.0};
  int initial_k{3};
  bool refine{true};
  RemovalConfig removal;
  double contact_tolerance_m{0.0005};
  bool strict_geometry{false};  // geometry warnings refuse the plan too (plan_assembly --strict)
  // Gravity (support.hpp): a part goes in only after parts it rests on; a part resting on
  // nothing in its assembled pose, and not declared held, is a geometry error.
  bool use_gravity{true};
  SupportConfig support;  // contact_gap_m: config_from sets 2x the contact tolerance
};
[[nodiscard]] PlannerConfig config_from(const Manifest& manifest);

struct Progress {
  const char* phase;  // "layers", "recursion", "refinement"
  int k;
  int layer;
  int sets_tried;
  double elapsed_s;
  double budget_left_s;
};
using ProgressFn = std::function<void(const Progress&)>;

enum class PlanStatus {
  kComplete,
  kUnknown,          // some part has no removal path found in the budget (not proven impossible)
  kInvalidGeometry,  // geometry errors (or warnings, when strict): PlanResult::issues says which
};

struct PlanResult {
  PlanStatus status{PlanStatus::kUnknown};
  std::string message;
  int base{-1};            // manifest index
  std::vector<int> parts;  // planned manifest indices (in product, not base)
  int k_used{0};
  // Top level: disassembly layers (0 = removed first) of part sets (manifest indices).
  std::vector<std::vector<std::vector<int>>> set_layers;
  // Part level: disassembly layers after the recursion (0 = removed first).
  std::vector<std::vector<int>> layers;
  // Per manifest index: the removal path proven in `context` (empty for the base/unplanned).
  std::vector<RemovalResult> removal;
  // Per manifest index: the parts that may already be in when this part goes in.
  std::vector<std::vector<int>> context;
  // Per manifest index: the parts it must rest on when it goes in (a minimal stable set besides
  // the base; empty for the base, held parts, or use_gravity off). Each is in `before`.
  std::vector<std::vector<int>> rests_on;
  // Assembly precedence: (a, b) means a must be in before b. Base precedes all; a part's
  // rests_on precede it.
  std::vector<std::pair<int, int>> before;
  std::vector<int> unknown;  // parts no removal was found for
  // Mesh and assembly geometry findings (model::check_meshes, check_overlaps), warnings too.
  std::vector<GeometryIssue> issues;
  // Phase figures.
  double layers_s{0}, recursion_s{0}, refine_s{0};
  long removal_tests{0};
  long narrow_phase_tests{0};
};

class Planner {
 public:
  // Builds the collision scene from the manifest's parts (the manifest is borrowed and must
  // outlive the planner) and checks the geometry (geometry_issues()). Throws ManifestError if
  // the manifest has no in-product part or a mesh is unusable. Not thread-safe: one plan() or
  // replay() at a time.
  Planner(const Manifest& manifest, PlannerConfig config);
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  // kInvalidGeometry without planning when model::refuses(geometry_issues(), strict_geometry).
  [[nodiscard]] PlanResult plan(const ProgressFn& progress = {});

  // What the constructor found wrong with the meshes and the assembled pose, manifest order.
  [[nodiscard]] const std::vector<GeometryIssue>& geometry_issues() const;

  // Replays a full assembly sequence (manifest indices, base first or omitted) part by part:
  // each part must be removable (directional or via its planned path) from the parts placed
  // so far and, with gravity, find its rests_on placed. Returns -1 if feasible, else the
  // position of the first step that fails.
  [[nodiscard]] int replay(const std::vector<int>& sequence, const PlanResult& plan);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Spatial k-means on points (deterministic for a seed: k-means++ seeding with a fixed
// generator, at most 100 Lloyd iterations). Returns a cluster id per point; empty clusters
// are dropped and ids renumbered densely in order of first appearance.
[[nodiscard]] std::vector<int> kmeans(const std::vector<Eigen::Vector3d>& points, int k,
                                      unsigned seed);

}  // namespace hybridcell::planning
