// Mesh primitives and the STL writer for the planner's generators and tests. The mesh type and
// its measures are the assembly model's (hybridcell/model/mesh.hpp); planning uses them under the
// names below. Units: metres.
#pragma once

#include "hybridcell/model/mesh.hpp"

#include <string>

namespace hybridcell::planning {

using model::area_of;
using model::Bounds;
using model::bounds_of;
using model::Mesh;
using model::surface_centroid;
using model::Triangle;
using model::volume_of;

// Primitives, all closed and outward-oriented, axis along +z from z0 to z1 (m).
// A tube with r_inner == 0 is a solid cylinder. segments >= 3.
[[nodiscard]] Mesh make_tube(double r_inner, double r_outer, double z0, double z1, int segments);
// Box with the given half extents (m), placed by pose.
[[nodiscard]] Mesh make_box(const Eigen::Vector3d& half_extents, const Eigen::Isometry3d& pose);
// count radial blades (boxes) from r0 to r1, thickness (tangential, m), height (axial, m),
// centred at z_mid, each twisted by pitch_rad about its radial axis. Blade k starts at
// angle 2*pi*k/count + phase_rad.
[[nodiscard]] Mesh make_blades(int count, double r0, double r1, double thickness, double height,
                               double z_mid, double pitch_rad, double phase_rad);

// Binary STL writer; returns false (and leaves an error text) on any I/O failure.
[[nodiscard]] bool write_stl(const Mesh& mesh, const std::string& path, std::string& error);

}  // namespace hybridcell::planning
