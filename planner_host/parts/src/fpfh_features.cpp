// FPFH descriptors and RANSAC matching (fpfh_features.hpp) and the global stage built on them
// (feature_seeds.hpp). The one PCL translation unit that computes features.
#include "fpfh_features.hpp"

#include <pcl/features/fpfh.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/registration/sample_consensus_prerejective.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cstdlib>
#include <random>

#include "hybridcell/parts/feature_seeds.hpp"

namespace hybridcell::parts {
namespace fpfh_detail {

CloudN::Ptr sample_with_normals(const TriangleMesh& mesh, std::size_t n, std::uint64_t seed) {
  auto cloud = std::make_shared<CloudN>();
  std::vector<double> cumulative;
  double total = 0;
  for (const auto& t : mesh.triangles) {
    total += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                       .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]])
                       .norm();
    cumulative.push_back(total);
  }
  if (total <= 0) return cloud;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(
        std::lower_bound(cumulative.begin(), cumulative.end(), uni(rng) * total) -
        cumulative.begin());
    const auto& t = mesh.triangles[std::min(k, mesh.triangles.size() - 1)];
    const Eigen::Vector3d a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    double u = uni(rng), v = uni(rng);
    if (u + v > 1) u = 1 - u, v = 1 - v;
    const Eigen::Vector3d p = a + u * (b - a) + v * (c - a);
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    if (!(cross.norm() > 0)) continue;  // sliver: no normal (drawn with zero probability by area)
    PointN q;
    q.getVector3fMap() = p.cast<float>();
    q.getNormalVector3fMap() = cross.normalized().cast<float>();
    cloud->push_back(q);
  }
  return cloud;
}

CloudN::Ptr voxelise(const CloudN::Ptr& in, double leaf_m) {
  pcl::VoxelGrid<PointN> grid;
  grid.setInputCloud(in);
  const auto leaf = static_cast<float>(leaf_m);
  grid.setLeafSize(leaf, leaf, leaf);
  auto out = std::make_shared<CloudN>();
  grid.filter(*out);
  for (auto& p : *out) p.getNormalVector3fMap().normalize();
  out->erase(std::remove_if(out->begin(), out->end(),
                            [](const PointN& p) { return !p.getNormalVector3fMap().allFinite(); }),
             out->end());
  return out;
}

Features::Ptr fpfh(const CloudN::Ptr& cloud, double radius_m) {
  pcl::FPFHEstimation<PointN, PointN, pcl::FPFHSignature33> est;
  est.setInputCloud(cloud);
  est.setInputNormals(cloud);
  est.setSearchMethod(std::make_shared<pcl::search::KdTree<PointN>>());
  est.setRadiusSearch(radius_m);
  auto f = std::make_shared<Features>();
  est.compute(*f);
  return f;
}

CloudN::Ptr scan_with_normals(const Points& cluster, const Eigen::Vector3d& sensor_origin,
                              double normal_radius_m) {
  auto scan = std::make_shared<CloudN>();
  for (const auto& p : cluster) {
    PointN q;
    q.getVector3fMap() = p.cast<float>();
    scan->push_back(q);
  }
  pcl::NormalEstimation<PointN, PointN> ne;
  ne.setInputCloud(scan);
  ne.setSearchMethod(std::make_shared<pcl::search::KdTree<PointN>>());
  ne.setRadiusSearch(normal_radius_m);
  const Eigen::Vector3f o = sensor_origin.cast<float>();
  ne.setViewPoint(o.x(), o.y(), o.z());
  ne.compute(*scan);
  scan->erase(std::remove_if(scan->begin(), scan->end(),
                             [](const PointN& p) { return !std::isfinite(p.normal_x); }),
              scan->end());
  return scan;
}

bool ransac_align(const CloudN::Ptr& source, const Features::Ptr& source_features,
                  const CloudN::Ptr& target, const Features::Ptr& target_features,
                  const RansacParams& params, Eigen::Matrix4f* source_to_target, double* inliers) {
  if (source->size() < 3 || target->size() < 3) return false;
  if (params.seed != 0) std::srand(params.seed);
  pcl::SampleConsensusPrerejective<PointN, PointN, pcl::FPFHSignature33> sac;
  sac.setInputSource(source);
  sac.setSourceFeatures(source_features);
  sac.setInputTarget(target);
  sac.setTargetFeatures(target_features);
  sac.setMaximumIterations(params.iterations);
  sac.setNumberOfSamples(3);
  sac.setCorrespondenceRandomness(3);
  sac.setSimilarityThreshold(0.85F);
  sac.setMaxCorrespondenceDistance(params.inlier_distance_m);
  sac.setInlierFraction(static_cast<float>(params.inlier_fraction));
  CloudN aligned;
  sac.align(aligned);
  if (!sac.hasConverged() || !sac.getFinalTransformation().allFinite()) return false;
  *source_to_target = sac.getFinalTransformation();
  if (inliers != nullptr)
    *inliers = static_cast<double>(sac.getInliers().size()) / static_cast<double>(source->size());
  return true;
}

}  // namespace fpfh_detail

using namespace fpfh_detail;

struct FeatureSeeder::Impl {
  struct Model {
    CloudN::Ptr sparse;
    Features::Ptr features;
  };
  FeatureSeedConfig config;
  std::vector<Model> models;
};

FeatureSeeder::FeatureSeeder(const std::vector<PartModel>& models,
                             const std::vector<const TriangleMesh*>& meshes,
                             const FeatureSeedConfig& config)
    : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
  for (std::size_t i = 0; i < models.size(); ++i) {
    Impl::Model m;
    // A model without a mesh gets no descriptors: its hypothesis is always "not found".
    m.sparse =
        i < meshes.size() && meshes[i] != nullptr
            ? voxelise(sample_with_normals(*meshes[i], config.model_samples, config.seed + i),
                       config.voxel_m)
            : std::make_shared<CloudN>();
    m.features =
        m.sparse->empty() ? std::make_shared<Features>() : fpfh(m.sparse, config.feature_radius_m);
    impl_->models.push_back(std::move(m));
  }
}

FeatureSeeder::~FeatureSeeder() = default;

std::vector<FeatureHypothesis> FeatureSeeder::hypotheses(
    const Points& cluster, const Eigen::Vector3d& sensor_origin) const {
  const FeatureSeedConfig& cfg = impl_->config;
  std::vector<FeatureHypothesis> out(impl_->models.size());
  if (cluster.size() < 10) return out;
  const CloudN::Ptr sparse =
      voxelise(scan_with_normals(cluster, sensor_origin, cfg.normal_radius_m), cfg.voxel_m);
  if (sparse->size() < 3) return out;
  const Features::Ptr features = fpfh(sparse, cfg.feature_radius_m);
  RansacParams params;
  params.iterations = cfg.ransac_iterations;
  params.inlier_distance_m = cfg.inlier_distance_m;
  params.inlier_fraction = cfg.inlier_fraction;
  params.seed = cfg.seed;
  for (std::size_t k = 0; k < impl_->models.size(); ++k) {
    const Impl::Model& m = impl_->models[k];
    Eigen::Matrix4f t = Eigen::Matrix4f::Identity();
    FeatureHypothesis& h = out[k];
    h.found = ransac_align(sparse, features, m.sparse, m.features, params, &t, &h.inlier_fraction);
    if (!h.found) continue;
    h.scan_to_model.rotation = t.topLeftCorner<3, 3>().cast<double>();
    h.scan_to_model.translation = t.topRightCorner<3, 1>().cast<double>();
  }
  return out;
}

std::vector<std::vector<Similarity>> FeatureSeeder::seeds(
    const Points& cluster, const Eigen::Vector3d& sensor_origin) const {
  const std::vector<FeatureHypothesis> h = hypotheses(cluster, sensor_origin);
  std::vector<std::vector<Similarity>> out(h.size());
  for (std::size_t k = 0; k < h.size(); ++k)
    if (h[k].found) out[k].push_back(h[k].scan_to_model);
  return out;
}

}  // namespace hybridcell::parts
