// Area-uniform surface sampling of the assembly's part meshes (the model point cloud the
// registration matches against), and primitive meshes for scenes and tests. The mesh type and its
// loader are the assembly model's (hybridcell/model/mesh.hpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hybridcell/model/mesh.hpp"
#include "hybridcell/parts/cloud.hpp"

namespace hybridcell::parts {

// vertices in m, in the part's own frame; triangles index into vertices.
using TriangleMesh = model::Mesh;

// n points spread uniformly by area over the surface; deterministic for a given seed.
// Cost O(triangles + n log triangles). Empty mesh gives no points.
[[nodiscard]] Points sample_surface(const TriangleMesh& mesh, std::size_t n, std::uint64_t seed);

// m^2 (model::area_of).
[[nodiscard]] inline double surface_area(const TriangleMesh& mesh) { return model::area_of(mesh); }

struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  [[nodiscard]] Eigen::Vector3d center() const { return 0.5 * (min + max); }
  [[nodiscard]] Eigen::Vector3d size() const { return max - min; }
};
[[nodiscard]] Box bounding_box(const Points& pts);

// Appends `other` transformed by `pose` (used to assemble scenes and test meshes).
void append_mesh(TriangleMesh& into, const TriangleMesh& other, const Similarity& pose);

// Primitive meshes for clutter, tables and tests. Sizes in metres, centred on the origin
// (cylinder: axis +z, base at z = 0).
[[nodiscard]] TriangleMesh make_box(const Eigen::Vector3d& size);
[[nodiscard]] TriangleMesh make_cylinder(double radius, double height, int segments);

}  // namespace hybridcell::parts
