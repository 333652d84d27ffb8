#include "hybridcell/scanner/virtual_kinect.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace hybridcell::scanner {
namespace {

struct Buffers {
  std::vector<double> z;       // camera-frame depth of the nearest surface
  std::vector<double> cosine;  // |cos| of the incidence angle
  std::vector<int> label;
};

void raster_triangle(const Eigen::Vector3d (&c)[3], int label, const parts::Intrinsics& k, Buffers& b) {
  constexpr double kNear = 0.05;
  if (c[0].z() < kNear || c[1].z() < kNear || c[2].z() < kNear) return;
  const Eigen::Vector3d n = (c[1] - c[0]).cross(c[2] - c[0]);
  if (n.squaredNorm() <= 0) return;
  double px[3], py[3];
  for (int i = 0; i < 3; ++i) {
    px[i] = k.fx * c[i].x() / c[i].z() + k.cx;
    py[i] = k.fy * c[i].y() / c[i].z() + k.cy;
  }
  const double area = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
  if (std::abs(area) < 1e-12) return;
  const int u0 = std::max(0, static_cast<int>(std::floor(std::min({px[0], px[1], px[2]}))));
  const int u1 = std::min(k.width - 1, static_cast<int>(std::ceil(std::max({px[0], px[1], px[2]}))));
  const int v0 = std::max(0, static_cast<int>(std::floor(std::min({py[0], py[1], py[2]}))));
  const int v1 = std::min(k.height - 1, static_cast<int>(std::ceil(std::max({py[0], py[1], py[2]}))));
  const Eigen::Vector3d nn = n.normalized();
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const double x = u, y = v;
      const double w0 = ((px[1] - x) * (py[2] - y) - (px[2] - x) * (py[1] - y)) / area;
      const double w1 = ((px[2] - x) * (py[0] - y) - (px[0] - x) * (py[2] - y)) / area;
      const double w2 = 1.0 - w0 - w1;
      if (w0 < 0 || w1 < 0 || w2 < 0) continue;
      // Perspective-correct depth: 1/z is affine in screen space.
      const double z = 1.0 / (w0 / c[0].z() + w1 / c[1].z() + w2 / c[2].z());
      const std::size_t idx = static_cast<std::size_t>(v * k.width + u);
      if (z >= b.z[idx]) continue;
      const Eigen::Vector3d ray = Eigen::Vector3d((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1.0).normalized();
      b.z[idx] = z;
      b.cosine[idx] = std::abs(nn.dot(ray));
      b.label[idx] = label;
    }
}

}  // namespace

Scan VirtualKinect::render(const std::vector<SceneObject>& objects, const Eigen::Isometry3d& camera_to_world,
                           std::uint64_t seed) const {
  const parts::Intrinsics& k = config_.intrinsics;
  const auto npix = static_cast<std::size_t>(k.width * k.height);
  Buffers b{std::vector<double>(npix, std::numeric_limits<double>::infinity()), std::vector<double>(npix, 0.0),
            std::vector<int>(npix, -1)};
  const Eigen::Isometry3d world_to_camera = camera_to_world.inverse();
  for (const auto& o : objects) {
    if (o.mesh == nullptr) continue;
    for (const auto& f : o.mesh->triangles) {
      Eigen::Vector3d c[3];
      for (int i = 0; i < 3; ++i) c[i] = world_to_camera * o.pose.apply(o.mesh->vertices[f[static_cast<std::size_t>(i)]]);
      raster_triangle(c, o.label, k, b);
    }
  }
  Scan s;
  s.depth.intrinsics = k;
  s.depth.camera_to_world = camera_to_world;
  s.depth.depth_m.assign(npix, 0.0F);
  s.labels.assign(npix, -1);
  s.sensor_origin = camera_to_world.translation();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double min_cos = std::cos(config_.max_incidence_deg * M_PI / 180.0);
  const parts::KinectNoiseModel& nm = config_.noise;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const std::size_t idx = static_cast<std::size_t>(v * k.width + u);
      double z = b.z[idx];
      if (!std::isfinite(z) || z < config_.min_range_m || z > config_.max_range_m || b.cosine[idx] < min_cos) continue;
      double du = 0, dv = 0;
      if (config_.add_noise) {
        // Flying pixels: the sensor's correlation window straddles a depth edge.
        if (u + 1 < k.width && v + 1 < k.height) {
          const double zr = b.z[idx + 1], zd = b.z[idx + static_cast<std::size_t>(k.width)];
          const double other = std::abs(zr - z) > std::abs(zd - z) ? zr : zd;
          if (std::isfinite(other) && std::abs(other - z) > config_.edge_jump_m &&
              uni(rng) < config_.flying_pixel_probability)
            z += uni(rng) * (other - z);
        }
        z += nm.axial_sigma(z) * gauss(rng);
        const double fb = nm.focal_px * nm.baseline_m;
        const double disparity = std::round(fb / z / nm.disparity_step_px) * nm.disparity_step_px;
        if (!(disparity > 0)) continue;
        z = fb / disparity;
        du = nm.lateral_px * gauss(rng);
        dv = nm.lateral_px * gauss(rng);
      }
      s.depth.depth_m[idx] = static_cast<float>(z);
      s.labels[idx] = b.label[idx];
      const Eigen::Vector3d pc((u + du - k.cx) * z / k.fx, (v + dv - k.cy) * z / k.fy, z);
      s.points.push_back(camera_to_world * pc);
      s.point_labels.push_back(b.label[idx]);
    }
  return s;
}

parts::Similarity rest_on_table(const parts::TriangleMesh& mesh, const Eigen::Matrix3d& base, double yaw_rad,
                                const Eigen::Vector2d& xy, double table_z) {
  parts::Similarity p;
  p.rotation = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * base;
  parts::Points rotated;
  rotated.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) rotated.push_back(p.rotation * v);
  const parts::Box box = parts::bounding_box(rotated);
  p.translation = Eigen::Vector3d(xy.x() - box.center().x(), xy.y() - box.center().y(), table_z - box.min.z());
  return p;
}

}  // namespace hybridcell::scanner
