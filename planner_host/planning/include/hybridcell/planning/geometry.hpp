// Geometry checks that need the collision scene (issue 23): parts that overlap in the assembled
// pose by more than the contact tolerance, and parts lying entirely inside another (which FCL's
// surface test cannot see, and which the removal tests would otherwise report as "no path").
// The mesh checks are the model's (hybridcell/model/geometry_check.hpp).
#pragma once

#include "hybridcell/model/geometry_check.hpp"
#include "hybridcell/planning/collision.hpp"
#include "hybridcell/planning/manifest.hpp"

#include <vector>

namespace hybridcell::planning {

using model::GeometryIssue;
using model::IssueSeverity;

// scene: built from manifest.parts in manifest order (as the Planner builds it). Reports, for
// product parts only, each pair once:
//   overlap (error): the two surfaces intersect deeper than the contact tolerance;
//   inside (error): one part lies entirely within the other's closed mesh (winding number).
// Cost: one collision query per pair of product parts whose boxes overlap, plus O(triangles)
// per pair where one box holds the other.
[[nodiscard]] std::vector<GeometryIssue> check_overlaps(const Manifest& manifest,
                                                        CollisionScene& scene);

// Winding number of a closed mesh (part frame) about point p: ~1 inside, ~0 outside.
// Cost O(triangles).
[[nodiscard]] double winding_number(const Mesh& mesh, const Eigen::Vector3d& p);

}  // namespace hybridcell::planning
