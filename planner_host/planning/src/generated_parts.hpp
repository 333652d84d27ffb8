// Building blocks of the generated assemblies (gearbox.cpp, twist_locks.cpp): poses, boxes
// between two corners and part entries with their meshes in memory. Metres. Internal header.
#pragma once

#include <string>
#include <utility>

#include "hybridcell/planning/manifest.hpp"

namespace hybridcell::planning::generated {

inline Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translate(Eigen::Vector3d(x, y, z));
  return p;
}

// A box between two corners, in the part's own frame.
inline Mesh block(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d c = 0.5 * (lo + hi);
  return make_box(0.5 * (hi - lo), at(c.x(), c.y(), c.z()));
}

inline PartSpec part(const std::string& name, const std::string& file, Mesh mesh,
                     const Eigen::Isometry3d& pose) {
  PartSpec p;
  p.name = name;
  p.mesh_file = file;
  p.mesh = std::move(mesh);
  p.pose = pose;
  return p;
}

}  // namespace hybridcell::planning::generated
