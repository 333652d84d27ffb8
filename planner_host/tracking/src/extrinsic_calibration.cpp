#include "hybridcell/tracking/extrinsic_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "extrinsic_pairs.hpp"

namespace hybridcell::tracking {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Poses reachable from the reference over used pairs, best pairs first (Prim's algorithm on
// inlier counts): the adjustment's start, so the initial file's other poses are never needed.
void spanning_start(const std::vector<PairData>& pairs, std::size_t ref,
                    std::vector<Eigen::Isometry3d>* pose, std::vector<bool>* known) {
  (*known)[ref] = true;
  for (;;) {
    const PairData* best = nullptr;
    for (const PairData& p : pairs) {
      if (p.used && (*known)[p.ia] != (*known)[p.ib] &&
          (best == nullptr || p.inliers > best->inliers)) {
        best = &p;
      }
    }
    if (best == nullptr) break;
    if ((*known)[best->ia]) {
      (*pose)[best->ib] = (*pose)[best->ia] * best->a_from_b;
      (*known)[best->ib] = true;
    } else {
      (*pose)[best->ia] = (*pose)[best->ib] * best->a_from_b.inverse();
      (*known)[best->ia] = true;
    }
  }
}

// One Gauss–Newton step over every inlier residual T_a·p_a − T_b·p_b; returns the largest
// correction (m or rad). Left perturbation in the cell frame: T ← [Exp(ω), v]·T.
double adjust_once(const std::vector<PairData>& pairs, std::size_t ref, double huber_m,
                   std::vector<Eigen::Isometry3d>* pose) {
  const std::size_t n = pose->size();
  const auto col = [&](std::size_t s) { return 6 * (s < ref ? s : s - 1); };
  const auto dim = static_cast<Eigen::Index>(6 * (n - 1));
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(dim, dim);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(dim);
  for (const PairData& p : pairs) {
    if (!p.used) continue;
    for (std::size_t m = 0; m < p.matches.size(); ++m) {
      if (!p.inlier[m]) continue;
      const Eigen::Vector3d qa = (*pose)[p.ia] * p.matches[m].in_a;
      const Eigen::Vector3d qb = (*pose)[p.ib] * p.matches[m].in_b;
      const Eigen::Vector3d r = qa - qb;
      const double w = r.norm() <= huber_m ? 1.0 : huber_m / r.norm();
      Eigen::Matrix<double, 3, 12> j;
      j << -skew(qa), Eigen::Matrix3d::Identity(), skew(qb), -Eigen::Matrix3d::Identity();
      const std::size_t side[2] = {p.ia, p.ib};
      for (Eigen::Index u = 0; u < 2; ++u) {
        if (side[u] == ref) continue;
        const auto cu = static_cast<Eigen::Index>(col(side[u]));
        g.segment<6>(cu) += w * j.middleCols<6>(6 * u).transpose() * r;
        for (Eigen::Index v = 0; v < 2; ++v) {
          if (side[v] == ref) continue;
          const auto cv = static_cast<Eigen::Index>(col(side[v]));
          h.block<6, 6>(cu, cv) += w * j.middleCols<6>(6 * u).transpose() * j.middleCols<6>(6 * v);
        }
      }
    }
  }
  const Eigen::VectorXd step = h.ldlt().solve(-g);
  double largest = 0;
  for (std::size_t s = 0; s < n; ++s) {
    if (s == ref) continue;
    const auto c = static_cast<Eigen::Index>(col(s));
    const Eigen::Vector3d omega = step.segment<3>(c);
    Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
    if (omega.norm() > 0)
      delta.linear() = Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix();
    delta.translation() = step.segment<3>(c + 3);
    (*pose)[s] = delta * (*pose)[s];
    largest = std::max({largest, omega.norm(), step.segment<3>(c + 3).norm()});
  }
  return largest;
}

}  // namespace

Eigen::Isometry3d fit_rigid(const std::vector<Eigen::Vector3d>& a,
                            const std::vector<Eigen::Vector3d>& b, const std::vector<double>& w) {
  double sw = 0;
  Eigen::Vector3d ca = Eigen::Vector3d::Zero();
  Eigen::Vector3d cb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    sw += w[i];
    ca += w[i] * a[i];
    cb += w[i] * b[i];
  }
  ca /= sw;
  cb /= sw;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) cov += w[i] * (a[i] - ca) * (b[i] - cb).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  // Umeyama's sign correction: a reflection is never a sensor pose.
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = svd.matrixU() * d * svd.matrixV().transpose();
  t.translation() = ca - t.linear() * cb;
  return t;
}

double rotation_between(const Eigen::Isometry3d& x, const Eigen::Isometry3d& y) {
  return Eigen::AngleAxisd(x.linear().transpose() * y.linear()).angle();
}

double distance_between(const Eigen::Isometry3d& x, const Eigen::Isometry3d& y) {
  return (x.translation() - y.translation()).norm();
}

ExtrinsicResult calibrate_extrinsics(const std::vector<hw::SkeletonFrame>& frames,
                                     const Calibration& initial, std::uint16_t reference_id,
                                     const ExtrinsicConfig& config) {
  const std::size_t n = initial.sensors.size();
  std::size_t ref = n;
  for (std::size_t i = 0; i < n; ++i) {
    if (initial.sensors[i].sensor_id == reference_id) ref = i;
  }
  if (ref == n) {
    throw CalibrationError("reference sensor " + std::to_string(reference_id) +
                           " is not in the initial calibration");
  }
  if (n < 2) throw CalibrationError("the initial calibration has one sensor: nothing to calibrate");
  std::vector<PairData> pairs = estimate_pairs(frames, initial, config);

  std::vector<Eigen::Isometry3d> pose(n, Eigen::Isometry3d::Identity());
  pose[ref] = initial.sensors[ref].cell_from_sensor;
  std::vector<bool> known(n, false);
  spanning_start(pairs, ref, &pose, &known);
  for (std::size_t s = 0; s < n; ++s) {
    if (!known[s]) throw CalibrationError(unreachable_message(initial, pairs, s));
  }

  ExtrinsicResult result;
  for (result.iterations = 1; result.iterations <= config.max_iterations; ++result.iterations) {
    if (adjust_once(pairs, ref, config.huber_m, &pose) < config.converged_step) break;
  }
  result.iterations = std::min(result.iterations, config.max_iterations);
  result.calibration = initial;
  for (std::size_t s = 0; s < n; ++s) {
    result.calibration.sensors[s].cell_from_sensor = pose[s];
    SensorResidual r;
    r.sensor_id = initial.sensors[s].sensor_id;
    r.moved_m = distance_between(pose[s], initial.sensors[s].cell_from_sensor);
    r.moved_rad = rotation_between(pose[s], initial.sensors[s].cell_from_sensor);
    result.sensors.push_back(r);
  }
  std::vector<double> sq(n, 0);
  for (PairData& p : pairs) {
    double pair_sq = 0;
    for (std::size_t m = 0; p.used && m < p.matches.size(); ++m) {
      if (!p.inlier[m]) continue;
      const double e2 =
          (pose[p.ia] * p.matches[m].in_a - pose[p.ib] * p.matches[m].in_b).squaredNorm();
      pair_sq += e2;
      sq[p.ia] += e2;
      sq[p.ib] += e2;
      ++result.sensors[p.ia].matches;
      ++result.sensors[p.ib].matches;
    }
    PairEstimate e = p.summary;
    e.rms_m = p.inliers > 0 ? std::sqrt(pair_sq / static_cast<double>(p.inliers)) : 0;
    result.pairs.push_back(e);
  }
  for (std::size_t s = 0; s < n; ++s) {
    const auto m = static_cast<double>(result.sensors[s].matches);
    result.sensors[s].rms_m = m > 0 ? std::sqrt(sq[s] / m) : 0;
  }
  return result;
}

}  // namespace hybridcell::tracking
