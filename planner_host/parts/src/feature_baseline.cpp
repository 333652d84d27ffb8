// PCL FPFH + SampleConsensusPrerejective + point-to-point ICP (feature_baseline.hpp).
#include <pcl/console/print.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>

#include <algorithm>

#include "fpfh_features.hpp"
#include "hybridcell/parts/baselines.hpp"
#include "hybridcell/parts/feature_baseline.hpp"

namespace hybridcell::parts {

using namespace fpfh_detail;

struct FeatureBaseline::Impl {
  struct Model {
    std::string name;
    const ModelCloud* cloud = nullptr;
    CloudN::Ptr dense, sparse;  // all samples (ICP target), voxelised (RANSAC target)
    Features::Ptr features;
    pcl::search::KdTree<PointN>::Ptr dense_tree;
  };
  FeatureBaselineConfig config;
  std::vector<Model> models;
};

FeatureBaseline::FeatureBaseline(const std::vector<PartModel>& models,
                                 const std::vector<const TriangleMesh*>& meshes,
                                 const FeatureBaselineConfig& config)
    : impl_(new Impl) {
  impl_->config = config;
  for (std::size_t i = 0; i < models.size() && i < meshes.size(); ++i) {
    Impl::Model m;
    m.name = models[i].name;
    m.cloud = &models[i].cloud;
    m.dense = sample_with_normals(*meshes[i], config.model_samples, config.seed + i);
    m.sparse = voxelise(m.dense, config.voxel_m);
    m.features = fpfh(m.sparse, config.feature_radius_m);
    m.dense_tree = std::make_shared<pcl::search::KdTree<PointN>>();
    m.dense_tree->setInputCloud(m.dense);
    impl_->models.push_back(std::move(m));
  }
}

FeatureBaseline::~FeatureBaseline() { delete impl_; }

Identification FeatureBaseline::identify(const Points& cluster_in,
                                         const Eigen::Vector3d& sensor_origin,
                                         const KinectNoiseModel& noise) const {
  Identification id;
  const FeatureBaselineConfig& cfg = impl_->config;
  if (cluster_in.size() < 10 || impl_->models.empty()) {
    id.reason = cluster_in.size() < 10 ? "cluster has fewer than 10 points" : "no candidate parts";
    return id;
  }
  // PCL's ICP reports a wrong candidate's lack of correspondences on stderr for every scan; the
  // scores say the same, so PCL is quiet inside this call (process-wide level, restored after).
  struct Quiet {
    pcl::console::VERBOSITY_LEVEL old = pcl::console::getVerbosityLevel();
    Quiet() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }
    ~Quiet() { pcl::console::setVerbosityLevel(old); }
    Quiet(const Quiet&) = delete;
    Quiet& operator=(const Quiet&) = delete;
  } quiet;
  // Scan normals from the full cluster, oriented toward the sensor.
  const CloudN::Ptr scan = scan_with_normals(cluster_in, sensor_origin, cfg.normal_radius_m);
  const CloudN::Ptr sparse = voxelise(scan, cfg.voxel_m);
  const Features::Ptr features = fpfh(sparse, cfg.feature_radius_m);
  // Scoring cloud: the same stride-down and weights as identify_cluster.
  Points cluster;
  const std::size_t stride =
      std::max<std::size_t>(1, (cluster_in.size() + cfg.max_cluster_points - 1) /
                                   std::max<std::size_t>(1, cfg.max_cluster_points));
  for (std::size_t i = 0; i < cluster_in.size(); i += stride) cluster.push_back(cluster_in[i]);
  double mean_var = 0;
  const std::vector<double> weights = noise_weights(cluster, sensor_origin, noise, &mean_var);
  WeopaConfig score;
  score.max_iterations = 0;
  for (const auto& m : impl_->models) {
    CandidateScore cand;
    cand.name = m.name;
    cand.mse_m2 = std::numeric_limits<double>::infinity();
    // Fallback start when RANSAC finds nothing: the centroids matched, identity rotation.
    Eigen::Matrix4f guess = to_matrix(principled_starts(cluster, *m.cloud).front());
    RansacParams params;
    params.iterations = cfg.ransac_iterations;
    params.inlier_distance_m = cfg.inlier_distance_m;
    params.inlier_fraction = cfg.inlier_fraction;
    // No consensus leaves `guess` at the centroid start.
    (void)ransac_align(sparse, features, m.sparse, m.features, params, &guess, nullptr);
    // Point-to-point (SVD): PCL's point-to-plane solve went to NaN on small, flat clusters.
    pcl::IterativeClosestPoint<PointN, PointN> icp;
    icp.setInputSource(sparse);
    icp.setInputTarget(m.dense);
    icp.setSearchMethodTarget(m.dense_tree, true);
    icp.setMaximumIterations(cfg.icp_iterations);
    icp.setMaxCorrespondenceDistance(cfg.icp_correspondence_m);
    CloudN aligned;
    icp.align(aligned, guess);
    const Eigen::Matrix4f t = icp.hasConverged() && icp.getFinalTransformation().allFinite()
                                  ? icp.getFinalTransformation()
                                  : guess;
    Similarity st;
    st.rotation = t.topLeftCorner<3, 3>().cast<double>();
    st.translation = t.topRightCorner<3, 1>().cast<double>();
    cand.mse_m2 = fit_weopa(cluster, weights, m.cloud->tree, st, score).mse_m2;
    cand.pose = st.inverse();
    cand.misfit_m2 = std::max(0.0, cand.mse_m2 - 0.35 * mean_var);
    cand.starts = 1;
    id.ranking.push_back(cand);
  }
  rank_and_decide(id, cfg.accept_mse_m2, cfg.min_margin);
  return id;
}

}  // namespace hybridcell::parts
