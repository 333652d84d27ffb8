// Triangle meshes of the assembly's CAD parts: the one mesh type planning, part registration and
// the simulators share, and the one mesh loader (assimp, in src/mesh_io.cpp only).
// Units: metres. Meshes are plain values (owned vectors); nothing here is thread-unsafe beyond
// the usual "do not mutate while others read".
#pragma once

#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hybridcell::model {

using Triangle = std::array<std::uint32_t, 3>;

struct Mesh {
  std::vector<Eigen::Vector3d> vertices;  // m, in the part's own frame
  std::vector<Triangle> triangles;  // indices into vertices, counter-clockwise seen from outside

  [[nodiscard]] bool empty() const { return triangles.empty(); }
  // Appends another mesh (vertex indices are shifted). Cost O(size of other).
  void append(const Mesh& other);
  // Applies a rigid transform to every vertex.
  void transform(const Eigen::Isometry3d& pose);
};

// Axis-aligned bounds of a mesh (m). For an empty mesh min > max.
struct Bounds {
  Eigen::Vector3d min{Eigen::Vector3d::Constant(1e300)};
  Eigen::Vector3d max{Eigen::Vector3d::Constant(-1e300)};
  void add(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  [[nodiscard]] bool valid() const { return (min.array() <= max.array()).all(); }
  [[nodiscard]] Eigen::Vector3d centre() const { return 0.5 * (min + max); }
  [[nodiscard]] Eigen::Vector3d size() const { return max - min; }
};

[[nodiscard]] Bounds bounds_of(const Mesh& mesh, const Eigen::Isometry3d& pose);
// Enclosed volume (m^3) by the divergence theorem; meaningful for closed, outward-oriented
// meshes. Overlapping closed pieces are counted once each.
[[nodiscard]] double volume_of(const Mesh& mesh);
[[nodiscard]] double area_of(const Mesh& mesh);  // m^2
// Centroid of the enclosed volume (the centre of mass of a uniform solid), m, for a closed,
// outward-oriented mesh; the surface centroid where the enclosed volume is ~0.
[[nodiscard]] Eigen::Vector3d volume_centroid(const Mesh& mesh);
// Area-weighted centroid of the surface, m; zero for a mesh without area. On the axis of any
// cyclic symmetry, unlike the bounding-box centre of an odd blade count.
[[nodiscard]] Eigen::Vector3d surface_centroid(const Mesh& mesh);

// Reads one mesh file (STL binary or ASCII, OBJ, PLY, ... whatever assimp reads): triangulated,
// all sub-meshes with their node transforms merged, corners at equal positions joined (so faces
// share vertices), triangles that collapse in the join dropped, then scaled by unit_scale to
// metres (0.001 for millimetre files). Never throws. Returns false, leaves *out untouched and sets
// *error to "<path>: <problem>" on: a unit_scale that is not a positive finite number, a missing
// file ("no such mesh file"), a file assimp cannot read ("cannot read mesh (<assimp's reason>)"),
// a non-finite vertex ("vertex <i> is not finite"), or no triangle with area ("mesh has no
// triangles with area"). On true, every vertex is finite and every index is in range.
// Cost: the file's size, plus O(v log v) for the join.
[[nodiscard]] bool load_mesh(const std::string& path, double unit_scale, Mesh* out,
                             std::string* error);

}  // namespace hybridcell::model
