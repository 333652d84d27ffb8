#include "hybridcell/model/mesh.hpp"

#include <algorithm>
#include <cmath>

namespace hybridcell::model {

void Mesh::append(const Mesh& other) {
  const auto offset = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const Triangle& t : other.triangles) {
    triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  }
}

void Mesh::transform(const Eigen::Isometry3d& pose) {
  for (Eigen::Vector3d& v : vertices) v = pose * v;
}

Bounds bounds_of(const Mesh& mesh, const Eigen::Isometry3d& pose) {
  Bounds b;
  for (const Eigen::Vector3d& v : mesh.vertices) b.add(pose * v);
  return b;
}

double volume_of(const Mesh& mesh) {
  double six_v = 0.0;
  for (const Triangle& t : mesh.triangles) {
    six_v += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  }
  return six_v / 6.0;
}

double area_of(const Mesh& mesh) {
  double a = 0.0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d& p = mesh.vertices[t[0]];
    a += 0.5 * (mesh.vertices[t[1]] - p).cross(mesh.vertices[t[2]] - p).norm();
  }
  return a;
}

Eigen::Vector3d volume_centroid(const Mesh& mesh) {
  // Signed tetrahedra from the origin to each triangle: volume-weighted tetrahedron centroids.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double six_v = 0.0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d& p = mesh.vertices[t[0]];
    const Eigen::Vector3d& q = mesh.vertices[t[1]];
    const Eigen::Vector3d& r = mesh.vertices[t[2]];
    const double w = p.dot(q.cross(r));
    sum += w * (p + q + r) / 4.0;
    six_v += w;
  }
  const Bounds b = bounds_of(mesh, Eigen::Isometry3d::Identity());
  if (!b.valid() || std::abs(six_v) <= 1e-12 * std::max(b.size().prod(), 1e-300))
    return surface_centroid(mesh);
  return sum / six_v;
}

Eigen::Vector3d surface_centroid(const Mesh& mesh) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d& p = mesh.vertices[t[0]];
    const Eigen::Vector3d& q = mesh.vertices[t[1]];
    const Eigen::Vector3d& r = mesh.vertices[t[2]];
    const double a = 0.5 * (q - p).cross(r - p).norm();
    sum += a * (p + q + r) / 3.0;
    area += a;
  }
  return area > 0.0 ? Eigen::Vector3d(sum / area) : Eigen::Vector3d::Zero();
}

}  // namespace hybridcell::model
