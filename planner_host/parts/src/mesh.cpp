#include "hybridcell/parts/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace hybridcell::parts {

Points sample_surface(const TriangleMesh& mesh, std::size_t n, std::uint64_t seed) {
  Points out;
  if (mesh.triangles.empty() || n == 0) return out;
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& f = mesh.triangles[i];
    total += 0.5 * (mesh.vertices[f[1]] - mesh.vertices[f[0]]).cross(mesh.vertices[f[2]] - mesh.vertices[f[0]]).norm();
    cumulative[i] = total;
  }
  if (!(total > 0)) return out;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  out.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double r = u(rng) * total;
    const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), r);
    const auto& f = mesh.triangles[static_cast<std::size_t>(std::min<std::ptrdiff_t>(
        it - cumulative.begin(), static_cast<std::ptrdiff_t>(mesh.triangles.size()) - 1))];
    double a = u(rng), b = u(rng);
    if (a + b > 1) { a = 1 - a; b = 1 - b; }  // fold into the triangle: uniform by area
    const auto& v0 = mesh.vertices[f[0]];
    out.push_back(v0 + a * (mesh.vertices[f[1]] - v0) + b * (mesh.vertices[f[2]] - v0));
  }
  return out;
}

Box bounding_box(const Points& pts) {
  Box b;
  if (pts.empty()) return b;
  b.min = b.max = pts.front();
  for (const auto& p : pts) {
    b.min = b.min.cwiseMin(p);
    b.max = b.max.cwiseMax(p);
  }
  return b;
}

void append_mesh(TriangleMesh& into, const TriangleMesh& other, const Similarity& pose) {
  const auto base = static_cast<std::uint32_t>(into.vertices.size());
  for (const auto& v : other.vertices) into.vertices.push_back(pose.apply(v));
  for (const auto& f : other.triangles)
    into.triangles.push_back({f[0] + base, f[1] + base, f[2] + base});
}

TriangleMesh make_box(const Eigen::Vector3d& size) {
  TriangleMesh m;
  const Eigen::Vector3d h = 0.5 * size;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  // Outward-facing quads split into triangles.
  const std::uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  return m;
}

TriangleMesh make_cylinder(double radius, double height, int segments) {
  TriangleMesh m;
  const int n = std::max(segments, 3);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), 0.0);
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), height);
  }
  const auto bottom = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.emplace_back(0, 0, 0);
  m.vertices.emplace_back(0, 0, height);
  for (int i = 0; i < n; ++i) {
    const auto a0 = static_cast<std::uint32_t>(2 * i), a1 = a0 + 1;
    const auto b0 = static_cast<std::uint32_t>(2 * ((i + 1) % n)), b1 = b0 + 1;
    m.triangles.push_back({a0, b0, b1});
    m.triangles.push_back({a0, b1, a1});
    m.triangles.push_back({bottom, b0, a0});
    m.triangles.push_back({bottom + 1, a1, b1});
  }
  return m;
}

}  // namespace hybridcell::parts
