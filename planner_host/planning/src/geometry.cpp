#include "hybridcell/planning/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace hybridcell::planning {

namespace {

bool box_inside(const Bounds& inner, const Bounds& outer) {
  return (outer.min.array() <= inner.min.array()).all() &&
         (inner.max.array() <= outer.max.array()).all();
}

bool boxes_overlap(const Bounds& a, const Bounds& b) {
  return (a.min.array() <= b.max.array()).all() && (b.min.array() <= a.max.array()).all();
}

// True if part `inner` lies within part `outer`'s closed mesh. Its surface does not cross
// outer's (checked by the caller), so points just inside it are all inside outer or all not,
// and stepping in by the contact tolerance keeps them off a face both share (a shaft standing
// on a floor), where the winding number is undefined. Up to 16 triangles, spread over the list.
bool lies_inside(const Manifest& m, int inner, int outer) {
  constexpr std::size_t kSamples = 16;
  const PartSpec& pi = m.parts[static_cast<std::size_t>(inner)];
  const PartSpec& po = m.parts[static_cast<std::size_t>(outer)];
  const Eigen::Isometry3d to_outer = po.pose.inverse() * pi.pose;
  const std::size_t n = pi.mesh.triangles.size();
  const std::size_t stride = std::max<std::size_t>(1, n / kSamples);
  int tested = 0;
  for (std::size_t t = 0; t < n; t += stride) {
    const Triangle& tri = pi.mesh.triangles[t];
    const Eigen::Vector3d& a = pi.mesh.vertices[tri[0]];
    const Eigen::Vector3d& b = pi.mesh.vertices[tri[1]];
    const Eigen::Vector3d& c = pi.mesh.vertices[tri[2]];
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    if (!(normal.norm() > 0.0)) continue;
    const Eigen::Vector3d p = (a + b + c) / 3.0 - m.contact_tolerance_m * normal.normalized();
    if (std::abs(winding_number(po.mesh, to_outer * p)) < 0.5) return false;
    ++tested;
  }
  return tested > 0;
}

}  // namespace

double winding_number(const Mesh& mesh, const Eigen::Vector3d& p) {
  // Sum of the signed solid angles of the triangles seen from p (Van Oosterom and Strackee
  // 1983), over 4 pi.
  double omega = 0.0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]] - p;
    const Eigen::Vector3d b = mesh.vertices[t[1]] - p;
    const Eigen::Vector3d c = mesh.vertices[t[2]] - p;
    const double la = a.norm();
    const double lb = b.norm();
    const double lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    omega += 2.0 * std::atan2(num, den);
  }
  return omega / (4.0 * std::numbers::pi);
}

std::vector<GeometryIssue> check_overlaps(const Manifest& m, CollisionScene& scene) {
  std::vector<GeometryIssue> out;
  const auto n = static_cast<int>(m.parts.size());
  const auto part = [&](int i) -> const PartSpec& { return m.parts[static_cast<std::size_t>(i)]; };
  for (int i = 0; i < n; ++i) {
    if (!part(i).in_product) continue;
    for (int j = i + 1; j < n; ++j) {
      if (!part(j).in_product) continue;
      const Bounds& bi = scene.assembled_bounds(i);
      const Bounds& bj = scene.assembled_bounds(j);
      if (!boxes_overlap(bi, bj)) continue;
      const std::string other_j = "part '" + part(j).name + "' (" + part(j).mesh_file + ")";
      if (scene.collides({i}, Displacement::Identity(), {j})) {
        std::ostringstream tol;
        tol << m.contact_tolerance_m * 1000.0 << " mm";
        out.push_back({IssueSeverity::kError, "overlap", part(i).name, part(i).mesh_file,
                       model::issue_prefix(m, part(i)) + "overlaps " + other_j +
                           " in the assembled pose by more than the contact tolerance (" +
                           tol.str() + ")"});
        continue;
      }
      int inner = -1;
      int outer = -1;
      if (box_inside(bi, bj) && lies_inside(m, i, j)) {
        inner = i;
        outer = j;
      } else if (box_inside(bj, bi) && lies_inside(m, j, i)) {
        inner = j;
        outer = i;
      }
      if (inner < 0) continue;
      out.push_back({IssueSeverity::kError, "inside", part(inner).name, part(inner).mesh_file,
                     model::issue_prefix(m, part(inner)) + "lies entirely inside part '" +
                         part(outer).name + "' (" + part(outer).mesh_file +
                         ") in the assembled pose"});
    }
  }
  return out;
}

}  // namespace hybridcell::planning
