#include "hybridcell/planning/mesh.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>

namespace hybridcell::planning {

namespace {

void add_quad(Mesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
  m.triangles.push_back({a, b, c});
  m.triangles.push_back({a, c, d});
}

}  // namespace

Mesh make_tube(double r_inner, double r_outer, double z0, double z1, int segments) {
  Mesh m;
  const auto n = static_cast<std::uint32_t>(segments);
  const bool solid = r_inner <= 0.0;
  // Ring vertices: outer bottom, outer top, inner bottom, inner top (or the two axis points).
  for (std::uint32_t i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    const double c = std::cos(a);
    const double s = std::sin(a);
    m.vertices.emplace_back(r_outer * c, r_outer * s, z0);
    m.vertices.emplace_back(r_outer * c, r_outer * s, z1);
    if (!solid) {
      m.vertices.emplace_back(r_inner * c, r_inner * s, z0);
      m.vertices.emplace_back(r_inner * c, r_inner * s, z1);
    }
  }
  const std::uint32_t stride = solid ? 2 : 4;
  const auto ob = [&](std::uint32_t i) { return (i % n) * stride; };
  const auto ot = [&](std::uint32_t i) { return (i % n) * stride + 1; };
  const auto ib = [&](std::uint32_t i) { return (i % n) * stride + 2; };
  const auto it = [&](std::uint32_t i) { return (i % n) * stride + 3; };
  std::uint32_t cb = 0;
  std::uint32_t ct = 0;
  if (solid) {
    cb = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.emplace_back(0.0, 0.0, z0);
    ct = cb + 1;
    m.vertices.emplace_back(0.0, 0.0, z1);
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    add_quad(m, ob(i), ob(i + 1), ot(i + 1), ot(i));  // outer wall faces outwards
    if (solid) {
      m.triangles.push_back({ct, ot(i), ot(i + 1)});
      m.triangles.push_back({cb, ob(i + 1), ob(i)});
    } else {
      add_quad(m, ib(i), it(i), it(i + 1), ib(i + 1));  // inner wall faces the axis
      add_quad(m, ot(i), ot(i + 1), it(i + 1), it(i));  // top cap
      add_quad(m, ob(i), ib(i), ib(i + 1), ob(i + 1));  // bottom cap
    }
  }
  return m;
}

Mesh make_box(const Eigen::Vector3d& h, const Eigen::Isometry3d& pose) {
  Mesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                            (i & 4) ? h.z() : -h.z());
  }
  add_quad(m, 0, 2, 3, 1);  // -z
  add_quad(m, 4, 5, 7, 6);  // +z
  add_quad(m, 0, 1, 5, 4);  // -y
  add_quad(m, 2, 6, 7, 3);  // +y
  add_quad(m, 0, 4, 6, 2);  // -x
  add_quad(m, 1, 3, 7, 5);  // +x
  m.transform(pose);
  return m;
}

Mesh make_blades(int count, double r0, double r1, double thickness, double height, double z_mid,
                 double pitch_rad, double phase_rad) {
  Mesh m;
  const Eigen::Vector3d half(0.5 * (r1 - r0), 0.5 * thickness, 0.5 * height);
  for (int k = 0; k < count; ++k) {
    const double a = 2.0 * std::numbers::pi * k / count + phase_rad;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.rotate(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
    pose.translate(Eigen::Vector3d(0.5 * (r0 + r1), 0.0, z_mid));
    pose.rotate(Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitX()));
    m.append(make_box(half, pose));
  }
  return m;
}

bool write_stl(const Mesh& mesh, const std::string& path, std::string& error) {
  std::ofstream out(path, std::ios::binary);
  if (!out) {
    error = "cannot open " + path + " for writing";
    return false;
  }
  char header[80] = {};
  std::strncpy(header, "hybridcell binary STL, metres", sizeof header - 1);
  out.write(header, sizeof header);
  const auto count = static_cast<std::uint32_t>(mesh.triangles.size());
  out.write(reinterpret_cast<const char*>(&count), sizeof count);
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d& p = mesh.vertices[t[0]];
    const Eigen::Vector3d& q = mesh.vertices[t[1]];
    const Eigen::Vector3d& r = mesh.vertices[t[2]];
    const Eigen::Vector3d n = (q - p).cross(r - p).normalized();
    float data[12];
    for (int i = 0; i < 3; ++i) {
      data[i] = static_cast<float>(n[i]);
      data[3 + i] = static_cast<float>(p[i]);
      data[6 + i] = static_cast<float>(q[i]);
      data[9 + i] = static_cast<float>(r[i]);
    }
    out.write(reinterpret_cast<const char*>(data), sizeof data);
    const std::uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), sizeof attr);
  }
  if (!out) {
    error = "write failed for " + path;
    return false;
  }
  return true;
}

}  // namespace hybridcell::planning
