#include "extrinsic_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Eigenvalues>

namespace hybridcell::tracking {
namespace {

std::string metres(double v) {
  char b[32];
  (void)std::snprintf(b, sizeof b, "%.2f m", v);
  return b;
}

// Standard deviations of a point cloud along its principal axes, smallest first.
Eigen::Vector3d spread(const std::vector<Eigen::Vector3d>& p) {
  if (p.size() < 2) return Eigen::Vector3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& x : p) mean += x;
  mean /= static_cast<double>(p.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& x : p) cov += (x - mean) * (x - mean).transpose();
  cov /= static_cast<double>(p.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  return es.eigenvalues().cwiseMax(0).cwiseSqrt();
}

// Why the matches cannot determine the pair, or "" when they can.
std::string degeneracy(const PairData& p, int frames, const ExtrinsicConfig& c) {
  if (frames < c.min_shared_frames) {
    return std::to_string(frames) + " shared frames with one person (need " +
           std::to_string(c.min_shared_frames) + ")";
  }
  std::vector<Eigen::Vector3d> hips;
  std::vector<Eigen::Vector3d> all;
  for (const JointMatch& m : p.matches) {
    all.push_back(m.in_a);
    if (m.joint == hw::index(hw::Joint::kHipCenter)) hips.push_back(m.in_a);
  }
  const double travel = 4 * spread(hips).maxCoeff();
  if (travel < c.min_travel_m) {
    return "degenerate motion: the person's path spans " + metres(travel) + " (need " +
           metres(c.min_travel_m) + "; walk across the shared view)";
  }
  const double thickness = spread(all).minCoeff();
  if (thickness < c.min_thickness_m) {
    return "degenerate motion: the matched joints lie in a plane (" + metres(thickness) + " thick)";
  }
  return "";
}

std::size_t count_inliers(PairData* p, const Eigen::Isometry3d& a_from_b, double inlier_m) {
  std::size_t n = 0;
  for (std::size_t m = 0; m < p->matches.size(); ++m) {
    const bool in = (p->matches[m].in_a - a_from_b * p->matches[m].in_b).norm() < inlier_m;
    p->inlier[m] = in ? 1 : 0;
    n += in ? 1 : 0;
  }
  return n;
}

// RANSAC (Fischler and Bolles 1981) on 3-match samples, then Kabsch on the inliers, thrice.
void ransac(PairData* p, const ExtrinsicConfig& c, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, p->matches.size() - 1);
  p->inlier.assign(p->matches.size(), 0);
  Eigen::Isometry3d best = Eigen::Isometry3d::Identity();
  std::size_t best_n = 0;
  std::vector<Eigen::Vector3d> a(3), b(3);
  const std::vector<double> ones3(3, 1.0);
  for (int it = 0; it < c.ransac_iterations; ++it) {
    for (int k = 0; k < 3; ++k) {
      const JointMatch& m = p->matches[pick(rng)];
      a[static_cast<std::size_t>(k)] = m.in_a;
      b[static_cast<std::size_t>(k)] = m.in_b;
    }
    // Nearly collinear samples fix no rotation about their line.
    if ((b[1] - b[0]).cross(b[2] - b[0]).norm() < 0.02) continue;
    const Eigen::Isometry3d t = fit_rigid(a, b, ones3);
    const std::size_t n = count_inliers(p, t, c.inlier_m);
    if (n > best_n) {
      best_n = n;
      best = t;
    }
  }
  for (int round = 0; round < 3 && best_n >= 3; ++round) {
    p->inliers = count_inliers(p, best, c.inlier_m);
    a.clear();
    b.clear();
    for (std::size_t m = 0; m < p->matches.size(); ++m) {
      if (!p->inlier[m]) continue;
      a.push_back(p->matches[m].in_a);
      b.push_back(p->matches[m].in_b);
    }
    best = fit_rigid(a, b, std::vector<double>(a.size(), 1.0));
  }
  p->inliers = count_inliers(p, best, c.inlier_m);
  p->a_from_b = best;
}

std::vector<hw::SkeletonFrame> frames_of(const std::vector<hw::SkeletonFrame>& frames,
                                         std::uint16_t id) {
  std::vector<hw::SkeletonFrame> out;
  for (const hw::SkeletonFrame& f : frames) {
    if (f.sensor_id == id) out.push_back(f);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& x, const auto& y) {
    return x.capture_time_us < y.capture_time_us;
  });
  return out;
}

}  // namespace

std::vector<PairData> estimate_pairs(const std::vector<hw::SkeletonFrame>& frames,
                                     const Calibration& initial, const ExtrinsicConfig& config) {
  std::vector<std::vector<hw::SkeletonFrame>> by_sensor;
  for (const SensorPose& s : initial.sensors) by_sensor.push_back(frames_of(frames, s.sensor_id));
  std::vector<PairData> pairs;
  for (std::size_t ia = 0; ia < by_sensor.size(); ++ia) {
    for (std::size_t ib = ia + 1; ib < by_sensor.size(); ++ib) {
      PairData p;
      p.ia = ia;
      p.ib = ib;
      p.summary.a = initial.sensors[ia].sensor_id;
      p.summary.b = initial.sensors[ib].sensor_id;
      p.summary.shared_frames =
          match_joints(by_sensor[ia], by_sensor[ib], nullptr, config.match, &p.matches);
      p.summary.matches = p.matches.size();
      p.summary.problem = degeneracy(p, p.summary.shared_frames, config);
      if (p.summary.problem.empty()) {
        ransac(&p, config, config.seed * 7919 + ia * 131 + ib);
        const double share = static_cast<double>(p.inliers) / static_cast<double>(p.matches.size());
        if (share < config.min_inlier_share) {
          p.summary.problem = "only " + std::to_string(static_cast<int>(share * 100)) +
                              " % of the joint matches agree on one pose (need " +
                              std::to_string(static_cast<int>(config.min_inlier_share * 100)) +
                              " %; two people in view, or a sensor moved during the recording?)";
        }
      }
      p.used = p.summary.problem.empty();
      p.summary.used = p.used;
      p.summary.inliers = p.inliers;
      if (!p.used) p.inliers = 0;
      pairs.push_back(std::move(p));
    }
  }
  return pairs;
}

std::string unreachable_message(const Calibration& initial, const std::vector<PairData>& pairs,
                                std::size_t sensor) {
  const SensorPose& s = initial.sensors[sensor];
  std::string msg = "sensor " + std::to_string(s.sensor_id) + " (" + s.name +
                    ") cannot be located from the recording:";
  const char* sep = " ";
  for (const PairData& p : pairs) {
    if (p.ia != sensor && p.ib != sensor) continue;
    const std::uint16_t other = initial.sensors[p.ia == sensor ? p.ib : p.ia].sensor_id;
    msg += sep + std::string("with sensor ") + std::to_string(other) + ": " +
           (p.used ? "located itself only from sensors not linked to the reference"
                   : p.summary.problem);
    sep = "; ";
  }
  return msg;
}

}  // namespace hybridcell::tracking
