#include "hybridcell/planning/synthetic.hpp"

#include "generated_parts.hpp"

#include <vector>

namespace hybridcell::planning {

namespace {

using generated::at;
using generated::block;
using generated::part;

// Heights (m). The base's top is kFloor; the frame's legs stand on it and carry the slotted top
// plate from kPlateLo to kPlateHi; the key's crossbar rests on the base, its shaft rises through
// the slot.
constexpr double kFloor = 0.01;
constexpr double kPlateLo = 0.06, kPlateHi = 0.07;
constexpr double kBarTop = 0.02;
constexpr double kShaftTop = 0.10;
constexpr double kFrameHalf = 0.05;      // the frame's footprint, +-x and +-y
constexpr double kSlotHalfX = 0.035;     // the slot, along x ...
constexpr double kSlotHalfY = 0.012;     // ... and across (the crossbar passes within 16 deg)
constexpr double kBarHalfLong = 0.025;   // the crossbar fits the slot's length ...
constexpr double kBarHalfShort = 0.005;  // ... and its width, only when turned along x
constexpr double kShaftHalf = 0.005;     // turns inside the slot (half-diagonal 7.1 mm < 12 mm)
constexpr double kPitch = 0.13;          // lock to lock

Mesh frame_mesh() {
  Mesh m;
  // Four legs at the corners, then the top plate as four blocks around the slot.
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      const Eigen::Vector3d c(sx * (kFrameHalf - 0.005), sy * (kFrameHalf - 0.005), 0);
      m.append(
          block({c.x() - 0.005, c.y() - 0.005, kFloor}, {c.x() + 0.005, c.y() + 0.005, kPlateLo}));
    }
  }
  m.append(block({-kFrameHalf, -kFrameHalf, kPlateLo}, {kFrameHalf, -kSlotHalfY, kPlateHi}));
  m.append(block({-kFrameHalf, kSlotHalfY, kPlateLo}, {kFrameHalf, kFrameHalf, kPlateHi}));
  m.append(block({-kFrameHalf, -kSlotHalfY, kPlateLo}, {-kSlotHalfX, kSlotHalfY, kPlateHi}));
  m.append(block({kSlotHalfX, -kSlotHalfY, kPlateLo}, {kFrameHalf, kSlotHalfY, kPlateHi}));
  return m;
}

// The key as assembled: the crossbar across the slot (along y), under the plate.
Mesh key_mesh() {
  Mesh m = block({-kBarHalfShort, -kBarHalfLong, kFloor}, {kBarHalfShort, kBarHalfLong, kBarTop});
  m.append(block({-kShaftHalf, -kShaftHalf, kBarTop}, {kShaftHalf, kShaftHalf, kShaftTop}));
  return m;
}

}  // namespace

Manifest make_twist_lock_assembly(int locks) {
  const int columns = locks < 8 ? locks : 8;
  const int rows = (locks + columns - 1) / columns;
  Manifest m;
  m.name = "twist locks (" + std::to_string(locks + 1) + " parts, issue 23)";
  m.base = "RACK";
  const double half_x = 0.5 * columns * kPitch, half_y = 0.5 * rows * kPitch;
  // The rack: the base plate with every lock's frame on it, one part, so a key can only leave
  // through its slot (a separate frame would simply be lifted off with its key hooked under it).
  Mesh rack = block({-half_x, -half_y, 0}, {half_x, half_y, kFloor});
  std::vector<Eigen::Vector2d> centres;
  for (int i = 0; i < locks; ++i) {
    const int column = i % columns, row = i / columns;  // whole rows first
    centres.emplace_back(-half_x + kPitch * (0.5 + column), -half_y + kPitch * (0.5 + row));
    Mesh frame = frame_mesh();
    frame.transform(at(centres.back().x(), centres.back().y(), 0));
    rack.append(frame);
  }
  m.parts.push_back(part("RACK", "meshes/rack.stl", rack, at(0, 0, 0)));
  const Mesh key = key_mesh();
  for (int i = 0; i < locks; ++i) {
    m.parts.push_back(part(
        "KEY " + std::to_string(i + 1), "meshes/key.stl", key,
        at(centres[static_cast<std::size_t>(i)].x(), centres[static_cast<std::size_t>(i)].y(), 0)));
  }
  return m;
}

}  // namespace hybridcell::planning
