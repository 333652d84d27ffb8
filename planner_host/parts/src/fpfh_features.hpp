// PCL pieces shared by the FPFH global stage (feature_seeds.hpp) and the feature baseline
// (feature_baseline.hpp), so both describe and match clouds the same way. Internal to
// hc_parts_pcl: PCL types do not leave the library.
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>

#include "hybridcell/parts/cloud.hpp"
#include "hybridcell/parts/mesh.hpp"

namespace hybridcell::parts::fpfh_detail {

using PointN = pcl::PointNormal;
using CloudN = pcl::PointCloud<PointN>;
using Features = pcl::PointCloud<pcl::FPFHSignature33>;

// n area-uniform samples of the mesh with outward face normals (deterministic for a seed).
CloudN::Ptr sample_with_normals(const TriangleMesh& mesh, std::size_t n, std::uint64_t seed);
// Voxel-grid average with renormalised normals; cells whose normals cancelled are dropped.
CloudN::Ptr voxelise(const CloudN::Ptr& in, double leaf_m);
// FPFH descriptors of every point of `cloud` (its own normals), radius radius_m.
Features::Ptr fpfh(const CloudN::Ptr& cloud, double radius_m);
// The scan cluster with normals estimated over normal_radius_m and turned toward the sensor;
// points without a normal (too few neighbours) are dropped.
CloudN::Ptr scan_with_normals(const Points& cluster, const Eigen::Vector3d& sensor_origin,
                              double normal_radius_m);

struct RansacParams {
  int iterations = 4000;
  double inlier_distance_m = 0.0075;
  double inlier_fraction = 0.25;
  unsigned seed = 0;  // 0: PCL's own (time-seeded) generator is left alone
};
// SampleConsensusPrerejective of source onto target over FPFH matches (3 samples, 3 nearest
// descriptors, edge-length similarity 0.85). Returns false when it did not converge or the
// transform is not finite; *source_to_target then unchanged. *inliers (may be null): the
// inlier fraction of the source.
bool ransac_align(const CloudN::Ptr& source, const Features::Ptr& source_features,
                  const CloudN::Ptr& target, const Features::Ptr& target_features,
                  const RansacParams& params, Eigen::Matrix4f* source_to_target, double* inliers);

}  // namespace hybridcell::parts::fpfh_detail
