// PCL ICP / GICP baselines (the paper's comparison). The only TU including PCL registration.
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <random>

#include "hybridcell/parts/baselines.hpp"

namespace hybridcell::parts {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

Cloud::Ptr to_pcl(const Points& pts) {
  auto c = std::make_shared<Cloud>();
  c->reserve(pts.size());
  for (const auto& p : pts)
    c->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  return c;
}

}  // namespace

struct BaselineIdentifier::Impl {
  struct Model {
    std::string name;
    const ModelCloud* cloud = nullptr;
    Cloud::Ptr points;
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree;
    std::shared_ptr<pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>::MatricesVector> covariances;
  };
  BaselineConfig config;
  std::vector<Model> models;
};

BaselineIdentifier::BaselineIdentifier(const std::vector<PartModel>& models, const BaselineConfig& config)
    : impl_(new Impl) {
  impl_->config = config;
  for (const auto& m : models) {
    Impl::Model bm;
    bm.name = m.name;
    bm.cloud = &m.cloud;
    bm.points = to_pcl(m.cloud.tree.points());
    bm.tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    bm.tree->setInputCloud(bm.points);
    if (config.method == BaselineMethod::kGicp) {
      // Target covariances computed once, as PCL would (20 neighbours, plane-like).
      bm.covariances = std::make_shared<pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>::MatricesVector>();
      const int k = 20;
      bm.covariances->resize(bm.points->size());
      pcl::Indices nn;
      std::vector<float> d;
      for (std::size_t i = 0; i < bm.points->size(); ++i) {
        bm.tree->nearestKSearch((*bm.points)[i], k, nn, d);
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto j : nn) mean += (*bm.points)[static_cast<std::size_t>(j)].getVector3fMap().cast<double>();
        mean /= static_cast<double>(nn.size());
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (const auto j : nn) {
          const Eigen::Vector3d v = (*bm.points)[static_cast<std::size_t>(j)].getVector3fMap().cast<double>() - mean;
          cov += v * v.transpose();
        }
        // Plane-like covariance (GICP paper): eigenvalues (1, 1, epsilon).
        Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU);
        const Eigen::Vector3d values(1.0, 1.0, 1e-3);
        (*bm.covariances)[i] = svd.matrixU() * values.asDiagonal() * svd.matrixU().transpose();
      }
    }
    impl_->models.push_back(std::move(bm));
  }
}

BaselineIdentifier::~BaselineIdentifier() { delete impl_; }

void rank_and_decide(Identification& id, double accept_mse_m2, double min_margin) {
  if (id.ranking.empty()) return;
  std::sort(id.ranking.begin(), id.ranking.end(),
            [](const CandidateScore& a, const CandidateScore& b) { return a.mse_m2 < b.mse_m2; });
  const CandidateScore& b = id.ranking.front();
  if (id.ranking.size() > 1)
    id.margin = (id.ranking[1].mse_m2 - b.mse_m2) / std::max(b.mse_m2, 1e-12);
  if (b.misfit_m2 > accept_mse_m2) {
    id.reason = "best candidate " + b.name + " misfit above threshold";
  } else if (id.ranking.size() > 1 && id.margin < min_margin) {
    id.reason = "best candidate " + b.name + " not distinct from " + id.ranking[1].name;
  } else {
    id.part = b.name;
    id.known = true;
  }
}

Identification BaselineIdentifier::identify(const Points& cluster_in, const Eigen::Vector3d& sensor_origin,
                                            const KinectNoiseModel& noise) const {
  Identification id;
  const BaselineConfig& cfg = impl_->config;
  if (cluster_in.size() < 10 || impl_->models.empty()) {
    id.reason = cluster_in.size() < 10 ? "cluster has fewer than 10 points" : "no candidate parts";
    return id;
  }
  Points cluster;
  const std::size_t stride = std::max<std::size_t>(1, (cluster_in.size() + cfg.max_cluster_points - 1) /
                                                          std::max<std::size_t>(1, cfg.max_cluster_points));
  for (std::size_t i = 0; i < cluster_in.size(); i += stride) cluster.push_back(cluster_in[i]);
  double mean_var = 0;
  const std::vector<double> weights = noise_weights(cluster, sensor_origin, noise, &mean_var);
  const Cloud::Ptr source = to_pcl(cluster);
  const Eigen::Vector3d c = centroid(cluster);
  for (const auto& m : impl_->models) {
    std::vector<Similarity> starts = principled_starts(cluster, *m.cloud);
    std::mt19937_64 rng(cfg.seed);
    std::normal_distribution<double> gauss(0.0, 1.0);
    for (int k = 0; k < cfg.random_starts; ++k) {
      Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
      Similarity s;
      s.rotation = q.normalized().toRotationMatrix();
      s.translation = m.cloud->centroid - s.rotation * c;
      starts.push_back(s);
    }
    CandidateScore best;
    best.name = m.name;
    best.mse_m2 = std::numeric_limits<double>::infinity();
    for (const auto& s0 : starts) {
      Cloud aligned;
      Eigen::Matrix4f t;
      if (cfg.method == BaselineMethod::kIcp) {
        pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
        icp.setInputSource(source);
        icp.setInputTarget(m.points);
        icp.setSearchMethodTarget(m.tree, true);
        icp.setMaximumIterations(cfg.max_iterations);
        icp.setMaxCorrespondenceDistance(cfg.max_correspondence_m);
        icp.align(aligned, to_matrix(s0));
        t = icp.getFinalTransformation();
      } else {
        pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> g;
        g.setInputSource(source);
        g.setInputTarget(m.points);
        g.setSearchMethodTarget(m.tree, true);
        g.setTargetCovariances(m.covariances);
        g.setMaximumIterations(cfg.max_iterations);
        g.setMaxCorrespondenceDistance(cfg.max_correspondence_m);
        g.align(aligned, to_matrix(s0));
        t = g.getFinalTransformation();
      }
      Similarity st;
      st.rotation = t.topLeftCorner<3, 3>().cast<double>();
      st.translation = t.topRightCorner<3, 1>().cast<double>();
      // Scored exactly like WEOPA (weighted, trimmed MSE against the same k-d tree), so the
      // comparison measures the registration, not the scoring.
      WeopaConfig score;
      score.max_iterations = 0;
      const double mse = fit_weopa(cluster, weights, m.cloud->tree, st, score).mse_m2;
      if (mse < best.mse_m2) {
        best.mse_m2 = mse;
        best.pose = st.inverse();
      }
    }
    best.misfit_m2 = std::max(0.0, best.mse_m2 - 0.35 * mean_var);
    best.starts = static_cast<int>(starts.size());
    id.ranking.push_back(best);
  }
  rank_and_decide(id, cfg.accept_mse_m2, cfg.min_margin);
  return id;
}

}  // namespace hybridcell::parts
