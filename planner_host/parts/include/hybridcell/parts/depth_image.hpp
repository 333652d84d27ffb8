// A depth frame with its pinhole intrinsics and camera pose: what the virtual scanner renders,
// what an OpenNI2 device delivers, and what scan refinement (tsdf.hpp) fuses.
#pragma once

#include <vector>

#include "hybridcell/parts/cloud.hpp"

namespace hybridcell::parts {

struct Intrinsics {
  int width = 640, height = 480;         // Kinect v1 depth stream
  double fx = 525.0, fy = 525.0;         // px
  double cx = 319.5, cy = 239.5;         // px
};

struct DepthImage {
  Intrinsics intrinsics;
  std::vector<float> depth_m;            // row-major, width*height; 0 = no measurement
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();  // camera: x right, y down, z forward
  [[nodiscard]] float at(int u, int v) const {
    return depth_m[static_cast<std::size_t>(v) * static_cast<std::size_t>(intrinsics.width) +
                   static_cast<std::size_t>(u)];
  }
};

// Valid pixels back-projected into the world frame.
[[nodiscard]] inline Points back_project(const DepthImage& img) {
  Points out;
  const Intrinsics& k = img.intrinsics;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const double z = img.at(u, v);
      if (!(z > 0)) continue;
      out.push_back(img.camera_to_world * Eigen::Vector3d((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z));
    }
  return out;
}

// Camera pose looking from eye at target; `up` is the world direction that appears up.
[[nodiscard]] inline Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                                               const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(up).normalized();  // image right
  const Eigen::Vector3d y = z.cross(x);                // image down
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = eye;
  return t;
}

}  // namespace hybridcell::parts
