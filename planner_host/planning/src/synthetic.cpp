#include "hybridcell/planning/synthetic.hpp"

#include <algorithm>
#include <stdexcept>

namespace hybridcell::planning {

namespace {

constexpr int kSegments = 24;
constexpr double kPitch = 0.1;  // tower spacing, m
constexpr double kRing = 0.01;  // ring height, m

PartSpec spec(const std::string& name, Mesh mesh, const Eigen::Vector3d& at) {
  PartSpec p;
  p.name = name;
  p.mesh_file = "(generated)";
  p.mesh = std::move(mesh);
  p.pose = Eigen::Isometry3d::Identity();
  p.pose.translate(at);
  return p;
}

}  // namespace

Manifest make_tower_assembly(int parts) {
  if (parts < 4) throw std::invalid_argument("make_tower_assembly: needs at least 4 parts");
  // A tower pair is 9 parts (2 x peg, ring, ring, cap + a bridge); leftovers become extra rings.
  const int rest = parts - 1;
  const int pairs = std::max(0, rest / 9);
  int towers = 2 * pairs;
  int extra = rest - 9 * pairs;
  if (towers == 0) {  // too small for a pair: one tower with peg, cap and rings
    towers = 1;
    extra = rest - 2;
  }
  std::vector<int> rings(static_cast<std::size_t>(towers), pairs > 0 ? 2 : 0);
  for (int i = 0; i < extra; ++i) ++rings[static_cast<std::size_t>(i % towers)];
  const int columns = std::max(1, (towers + 1) / 2 * 2 > 8 ? 8 : towers);
  Manifest m;
  m.name = "generated towers (" + std::to_string(parts) + " parts)";
  const int rows = (towers + columns - 1) / columns;
  const double width = columns * kPitch;
  const double depth = rows * kPitch;
  m.parts.push_back(
      spec("BASE",
           make_box(Eigen::Vector3d(0.5 * width, 0.5 * depth, 0.005),
                    Eigen::Isometry3d(Eigen::Translation3d(0.5 * width - 0.5 * kPitch,
                                                           0.5 * depth - 0.5 * kPitch, 0.005))),
           Eigen::Vector3d::Zero()));
  m.base = "BASE";
  const auto height = [&](int t) {
    return std::max(1, rings[static_cast<std::size_t>(t)]) * kRing;
  };
  std::vector<double> cap_top(static_cast<std::size_t>(towers));
  for (int t = 0; t < towers; ++t) {
    const Eigen::Vector3d at((t % columns) * kPitch, (t / columns) * kPitch, 0.01);
    const int r = rings[static_cast<std::size_t>(t)];
    const double h = height(t);
    // A bridge must lie on both its caps (gravity, issue 23): the lower tower's cap is thicker.
    const int partner = t / 2 < pairs ? (t ^ 1) : t;
    const double top = 0.01 + std::max(0.0, height(partner) - h);
    const std::string id = "T" + std::to_string(t + 1);
    m.parts.push_back(spec(id + " PEG", make_tube(0.0, 0.01, 0.0, h, kSegments), at));
    for (int i = 0; i < r; ++i) {
      m.parts.push_back(spec(id + " RING " + std::to_string(i + 1),
                             make_tube(0.012, 0.03, 0.0, kRing, kSegments),
                             at + Eigen::Vector3d(0, 0, i * kRing)));
    }
    // The cap's skirt hangs around the top ring, so the cap comes off upwards only.
    Mesh cap = make_tube(0.0, 0.036, 0.0, top, kSegments);
    cap.append(make_tube(0.031, 0.036, -std::min(h, 0.008), 0.0, kSegments));
    m.parts.push_back(spec(id + " CAP", cap, at + Eigen::Vector3d(0, 0, h)));
    cap_top[static_cast<std::size_t>(t)] = 0.01 + h + top;
  }
  for (int pr = 0; pr < pairs; ++pr) {
    const int a = 2 * pr;
    const int b = 2 * pr + 1;
    const Eigen::Vector3d pa((a % columns) * kPitch, (a / columns) * kPitch, 0.0);
    const Eigen::Vector3d pb((b % columns) * kPitch, (b / columns) * kPitch, 0.0);
    const double z =
        std::max(cap_top[static_cast<std::size_t>(a)], cap_top[static_cast<std::size_t>(b)]);
    const Eigen::Vector3d mid = 0.5 * (pa + pb);
    const Eigen::Vector3d half(0.5 * (pb - pa).norm() + 0.03, 0.015, 0.005);
    m.parts.push_back(spec("BRIDGE " + std::to_string(pr + 1),
                           make_box(half, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.005))),
                           Eigen::Vector3d(mid.x(), mid.y(), z)));
  }
  return m;
}

}  // namespace hybridcell::planning
