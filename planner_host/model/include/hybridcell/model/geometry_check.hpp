// Geometry checks on a loaded assembly: what in a part's mesh makes the planner's volumes,
// contact tolerance or units wrong without any error (issue 23). The planner adds the checks
// that need collision queries (overlap and containment in the assembled pose, support under
// gravity; planning/geometry.hpp). Plain functions on const data; safe from any thread.
#pragma once

#include "hybridcell/model/assembly.hpp"

#include <string>
#include <vector>

namespace hybridcell::model {

enum class IssueSeverity {
  kWarning,  // the plan may still be right; plan_assembly --strict refuses it
  kError,    // the planner refuses the assembly (volumes, tolerances or support are meaningless)
};
[[nodiscard]] const char* to_string(IssueSeverity severity);  // "warning", "error"

struct GeometryIssue {
  IssueSeverity severity{IssueSeverity::kWarning};
  // "open-mesh", "non-manifold", "inconsistent-orientation", "inside-out", "zero-volume",
  // "degenerate-triangles", "implausible-size" (here); "overlap", "inside", "unsupported",
  // "support-cycle" (planning).
  std::string kind;
  std::string part;     // the part's name
  std::string file;     // the part's mesh file as the manifest writes it
  std::string message;  // "<manifest>: part '<name>' (<mesh file>): <problem and its fix>"
};

// Plausible part sizes (largest bounding-box edge, m) for a robot cell; outside them the
// manifest's "units" is probably wrong (a 250 mm part read as 250 m, or 0.25 mm).
inline constexpr double kLargestPlausiblePartM = 5.0;
inline constexpr double kSmallestPlausiblePartM = 0.0005;

// Checks one part's mesh (part frame, metres); assembly.units (as declared) is used only in the
// size message, assembly.source in every message. Reports:
//   open-mesh (warning): edges bordering a single triangle (holes; volume is unreliable);
//   non-manifold (warning): edges shared by more than two triangles, unevenly by direction
//     (closed solids touching along an edge use it half each way: not reported);
//   inconsistent-orientation (warning): neighbouring triangles wound opposite ways;
//   inside-out (warning): negative enclosed volume (triangles face inwards);
//   zero-volume (error): no enclosed volume (a sheet, or a double-sided surface);
//   degenerate-triangles (warning; error when every triangle is degenerate): triangles whose
//     area is below 1e-7 x their longest edge squared;
//   implausible-size (warning): largest extent outside the plausible sizes above.
// Cost: O(triangles log triangles).
[[nodiscard]] std::vector<GeometryIssue> check_part_mesh(const Assembly& assembly,
                                                         const Part& part);

// check_part_mesh for every part, in manifest order.
[[nodiscard]] std::vector<GeometryIssue> check_meshes(const Assembly& assembly);

// "<manifest>: part '<name>' (<mesh file>): " — the prefix every geometry message starts with.
[[nodiscard]] std::string issue_prefix(const Assembly& assembly, const Part& part);

// True if any issue is an error, or any issue at all when `strict`.
[[nodiscard]] bool refuses(const std::vector<GeometryIssue>& issues, bool strict);

}  // namespace hybridcell::model
