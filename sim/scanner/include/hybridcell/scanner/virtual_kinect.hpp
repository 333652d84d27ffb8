// Virtual Kinect v1 depth scanner: z-buffer rendering of triangle meshes (parts, table, clutter)
// into a 640 x 480 depth frame, then the sensor's faults: axial noise from the noise model,
// lateral pixel jitter, 1/8-pixel disparity quantisation, range and grazing-angle dropouts and
// flying pixels at depth edges. Partial views and occlusion follow from the z-buffer.
// Single-threaded; render() allocates the frame. Deterministic for a given seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hybridcell/parts/depth_image.hpp"
#include "hybridcell/parts/mesh.hpp"
#include "hybridcell/parts/noise_model.hpp"

namespace hybridcell::scanner {

struct SceneObject {
  const parts::TriangleMesh* mesh = nullptr;  // not owned; must outlive render()
  parts::Similarity pose;                     // mesh frame -> world
  int label = 0;                              // reported per pixel (0 = table, >0 parts)
};

struct ScannerConfig {
  parts::Intrinsics intrinsics;
  parts::KinectNoiseModel noise;
  double min_range_m = 0.4, max_range_m = 4.0;
  double max_incidence_deg = 78;     // steeper surfaces return nothing (speckle pattern lost)
  double flying_pixel_probability = 0.3;  // per depth-edge pixel
  double edge_jump_m = 0.03;         // depth jump that marks an edge
  bool add_noise = true;             // false: ideal depth (tests, ground truth)
};

struct Scan {
  parts::DepthImage depth;           // noisy depth, world pose of the camera
  std::vector<int> labels;           // per pixel, -1 where nothing was hit
  parts::Points points;              // valid pixels in world frame, m
  std::vector<int> point_labels;     // label of the surface each point came from
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();
};

class VirtualKinect {
 public:
  explicit VirtualKinect(ScannerConfig config) : config_(config) {}
  [[nodiscard]] Scan render(const std::vector<SceneObject>& objects, const Eigen::Isometry3d& camera_to_world,
                            std::uint64_t seed) const;
  [[nodiscard]] const ScannerConfig& config() const { return config_; }

 private:
  ScannerConfig config_;
};

// Pose that rests `mesh` on the plane z = table_z after rotating it by `base` (a stable
// orientation) and by `yaw_rad` about world z, with its footprint centred at xy.
[[nodiscard]] parts::Similarity rest_on_table(const parts::TriangleMesh& mesh, const Eigen::Matrix3d& base,
                                              double yaw_rad, const Eigen::Vector2d& xy, double table_z);

// Binary PCD v0.7 (x y z float) with VIEWPOINT = sensor origin, as bytes (the scan channel sends
// these) or to a file. write_pcd returns "" or an error message.
[[nodiscard]] std::string pcd_bytes(const parts::Points& points, const Eigen::Vector3d& sensor_origin);
[[nodiscard]] std::string write_pcd(const std::string& path, const parts::Points& points,
                                    const Eigen::Vector3d& sensor_origin);

}  // namespace hybridcell::scanner
