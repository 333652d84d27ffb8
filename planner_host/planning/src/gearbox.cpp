#include "hybridcell/planning/synthetic.hpp"

namespace hybridcell::planning {

namespace {

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translate(Eigen::Vector3d(x, y, z));
  return p;
}

// A box between two corners (m).
Mesh block(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d c = 0.5 * (lo + hi);
  return make_box(0.5 * (hi - lo), at(c.x(), c.y(), c.z()));
}

PartSpec part(const std::string& name, const std::string& file, Mesh mesh,
              const Eigen::Isometry3d& pose) {
  PartSpec p;
  p.name = name;
  p.mesh_file = file;
  p.mesh = std::move(mesh);
  p.pose = pose;
  return p;
}

}  // namespace

Manifest make_gearbox_assembly() {
  constexpr int kSegments = 24;
  constexpr double kFloor = 0.01;  // floor top, m
  constexpr double kWall = 0.08;   // wall top = cover bottom, m
  constexpr double kShaftR = 0.008;
  Manifest m;
  m.name = "gearbox (issue 23)";
  m.base = "HOUSING";
  Mesh housing = block({-0.13, -0.08, 0.0}, {0.13, 0.08, kFloor});
  housing.append(block({-0.13, -0.08, kFloor}, {-0.12, 0.08, kWall}));
  housing.append(block({0.12, -0.08, kFloor}, {0.13, 0.08, kWall}));
  housing.append(block({-0.12, -0.08, kFloor}, {0.12, -0.07, kWall}));
  housing.append(block({-0.12, 0.07, kFloor}, {0.12, 0.08, kWall}));
  m.parts.push_back(part("HOUSING", "meshes/housing.stl", housing, at(0, 0, 0)));
  const Mesh shaft = make_tube(0.0, kShaftR, kFloor, 0.07, kSegments);
  m.parts.push_back(part("SHAFT A", "meshes/shaft_a.stl", shaft, at(-0.05, 0, 0)));
  m.parts.push_back(part("SHAFT B", "meshes/shaft_b.stl", shaft, at(0.05, 0, 0)));
  m.parts.push_back(part("GEAR A", "meshes/gear_a.stl",
                         make_tube(kShaftR, 0.06, kFloor, 0.03, kSegments), at(-0.05, 0, 0)));
  m.parts.push_back(part("GEAR B", "meshes/gear_b.stl",
                         make_tube(kShaftR, 0.03, kFloor, 0.03, kSegments), at(0.05, 0, 0)));
  m.parts.push_back(part("COVER", "meshes/cover.stl",
                         block({-0.13, -0.08, kWall}, {0.13, 0.08, kWall + 0.01}), at(0, 0, 0)));
  const Mesh clip = block({-0.01, -0.01, 0.0}, {0.01, 0.01, 0.01});
  int k = 1;
  for (const double y : {-0.06, 0.06}) {
    for (const double x : {-0.11, 0.11}) {
      m.parts.push_back(
          part("CLIP " + std::to_string(k), "meshes/clip.stl", clip, at(x, y, kWall + 0.01)));
      ++k;
    }
  }
  return m;
}

}  // namespace hybridcell::planning
