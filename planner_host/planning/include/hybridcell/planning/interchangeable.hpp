// Identical parts (issue 23): four clips cut from one drawing are one kind of part, so the
// operator may pick any of them, and look-alike hints between them are noise. Identity is
// decided by geometry: the same mesh file, or meshes of the same shape within a relative
// tolerance (volume, area and the principal moments of the surface, all pose-free), with equal
// manifest features.
#pragma once

#include "hybridcell/planning/manifest.hpp"

#include <string>
#include <vector>

namespace hybridcell::planning {

// Relative tolerance on volume, area and principal surface moments for "the same shape".
inline constexpr double kSameShapeTolerance = 1e-3;

// True if parts a and b (manifest indices) are interchangeable as above. Cost O(triangles).
[[nodiscard]] bool identical_parts(const Manifest& manifest, int a, int b);

// Groups of two or more interchangeable product parts, each in manifest order, groups ordered
// by their first part. Parts not in the product are never grouped. Cost O(parts^2 triangles).
[[nodiscard]] std::vector<std::vector<int>> interchangeable_groups(const Manifest& manifest);

// The kind a group shares, from the names: their common prefix without trailing digits,
// spaces, '_' or '-' ("clip_1", "clip_2" -> "clip"), else their common last word ("FRONT
// BEARING", "REAR BEARING" -> "BEARING"), else "part". `plural` appends "s" or "es" (upper
// case for an upper-case noun: "CLIPS").
[[nodiscard]] std::string group_noun(const Manifest& manifest, const std::vector<int>& group,
                                     bool plural);

}  // namespace hybridcell::planning
