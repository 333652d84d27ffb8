#include "hybridcell/planning/synthetic.hpp"

#include "generated_parts.hpp"

namespace hybridcell::planning {

namespace {

using generated::at;
using generated::block;
using generated::part;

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
