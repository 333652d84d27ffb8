#include "hybridcell/humans/virtual_kinect.hpp"

#include <algorithm>
#include <cmath>

#include "hybridcell/humans/segment_distance.hpp"

namespace hybridcell::humans {
namespace {

// Physical half-thickness of each bone for occlusion (not the tracker's conservative radii).
constexpr std::array<double, hw::kBoneCount> kOccluderRadius = {
    0.14, 0.14, 0.06, 0.07, 0.05, 0.04, 0.04, 0.07, 0.05, 0.04, 0.04,
    0.09, 0.08, 0.06, 0.04, 0.09, 0.08, 0.06, 0.04};
constexpr double kHeadRadius = 0.10;
constexpr double kRayMargin = 0.06;  // the last cm before a joint lie inside its own limb

}  // namespace

VirtualKinect::VirtualKinect(const KinectConfig& config)
    : config_(config),
      sensor_from_cell_(config.cell_from_sensor.inverse()),
      rng_(config.seed),
      next_capture_s_(config.phase_s) {}

void VirtualKinect::add_fault(const SensorFault& fault) {
  if (fault_count_ < faults_.size()) faults_[fault_count_++] = fault;
}

bool VirtualKinect::fault_active(FaultKind kind, double t, double* magnitude) const {
  for (std::size_t i = 0; i < fault_count_; ++i) {
    const SensorFault& f = faults_[i];
    if (f.kind == kind && t >= f.from_s && t < f.until_s) {
      if (magnitude != nullptr) *magnitude = f.magnitude_m;
      return true;
    }
  }
  return false;
}

bool VirtualKinect::in_view(const Eigen::Vector3d& local) const {
  if (local.z() < config_.min_range_m || local.z() > config_.max_range_m) return false;
  return std::abs(std::atan2(local.x(), local.z())) <= config_.fov_h_rad / 2 &&
         std::abs(std::atan2(local.y(), local.z())) <= config_.fov_v_rad / 2;
}

bool VirtualKinect::occluded(std::span<const Pose> people, std::size_t person,
                             std::size_t joint) const {
  const Eigen::Vector3d origin = config_.cell_from_sensor.translation();
  const Eigen::Vector3d target = people[person][joint];
  const double length = (target - origin).norm();
  if (length <= kRayMargin) return false;
  const Eigen::Vector3d end = origin + (target - origin) * ((length - kRayMargin) / length);
  for (std::size_t p = 0; p < people.size(); ++p) {
    for (std::size_t b = 0; b < hw::kBoneCount; ++b) {
      const Eigen::Vector3d& a = people[p][hw::index(hw::kBones[b].parent)];
      const Eigen::Vector3d& c = people[p][hw::index(hw::kBones[b].child)];
      const double r = kOccluderRadius[b];
      // A joint inside a body part (its own limb, a hip inside the pelvis) is not hidden by it.
      if (p == person && segment_distance(target, target, a, c) <= r + 0.02) continue;
      if (segment_distance(origin, end, a, c) < r) return true;
    }
    const Eigen::Vector3d& head = people[p][hw::index(hw::Joint::kHead)];
    if (!(p == person && joint == hw::index(hw::Joint::kHead)) &&
        segment_distance(origin, end, head, head) < kHeadRadius) {
      return true;
    }
  }
  return false;
}

std::array<bool, hw::kJointCount> VirtualKinect::visible_joints(std::span<const Pose> people,
                                                                std::size_t person) const {
  std::array<bool, hw::kJointCount> v{};
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    v[j] = in_view(sensor_from_cell_ * people[person][j]) && !occluded(people, person, j);
  }
  return v;
}

Eigen::Vector3d VirtualKinect::random_offset(double min_m, double max_m) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d dir(n(rng_), n(rng_), n(rng_));
  if (dir.norm() < 1e-9) dir = Eigen::Vector3d::UnitX();
  return dir.normalized() * std::uniform_real_distribution<double>(min_m, max_m)(rng_);
}

std::optional<Delivery> VirtualKinect::capture(std::span<const Pose> people) {
  const double t = next_capture_s_;
  next_capture_s_ += 1.0 / config_.rate_hz;
  const std::uint32_t seq = ++seq_;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const bool dropped = u(rng_) < config_.drop_probability;
  if (dropped || fault_active(FaultKind::kDropout, t, nullptr)) return std::nullopt;

  Delivery d;
  d.arrival_s = t + std::max(0.005, config_.latency_s + (2 * u(rng_) - 1) * config_.latency_jitter_s);
  hw::SkeletonFrame& f = d.frame;
  f.sensor_id = config_.sensor_id;
  f.frame_seq = seq;
  f.capture_time_us = static_cast<std::uint64_t>(std::llround(t * 1e6));
  if (fault_active(FaultKind::kFrozen, t, nullptr) && seq > 1) {
    hw::SkeletonFrame frozen = last_frame_;
    frozen.frame_seq = seq;
    frozen.capture_time_us = f.capture_time_us;
    d.frame = frozen;
    return d;
  }
  double wild = 0;
  const bool is_wild = fault_active(FaultKind::kWild, t, &wild);
  double shift = 0;
  const bool is_shifted = fault_active(FaultKind::kShifted, t, &shift);
  const std::size_t n = std::min(people.size(), kMaxPeople);
  for (std::size_t p = 0; p < n; ++p) {
    hw::Body body;
    int visible = 0;
    for (std::size_t j = 0; j < hw::kJointCount; ++j) {
      Eigen::Vector3d local = sensor_from_cell_ * people[p][j];
      if (!in_view(local)) continue;  // stays kNotTracked
      const double range = local.norm();
      const double sigma = config_.noise.sigma_m + config_.noise.per_m2 * range * range;
      Eigen::Vector3d noise(gauss(rng_), gauss(rng_), gauss(rng_));
      local += sigma * noise;
      hw::JointSample& s = body.joints[j];
      if (occluded(people, p, j)) {
        s.state = hw::JointState::kInferred;
        local += random_offset(config_.noise.outlier_min_m, config_.noise.outlier_max_m);
      } else {
        s.state = hw::JointState::kTracked;
        ++visible;
        if (u(rng_) < config_.noise.outlier_probability) {
          local += random_offset(config_.noise.outlier_min_m, config_.noise.outlier_max_m);
        }
      }
      if (is_wild) local += wild * Eigen::Vector3d(gauss(rng_), gauss(rng_), gauss(rng_));
      if (is_shifted) local.x() += shift;
      s.position_m = {local.x(), local.y(), local.z()};
    }
    if (visible < config_.min_visible_joints) continue;
    if (body_id_[p] == 0 || t - last_seen_s_[p] > config_.reacquire_gap_s) {
      body_id_[p] = next_body_id_++;
    }
    last_seen_s_[p] = t;
    body.body_id = body_id_[p];
    f.bodies[f.body_count++] = body;
  }
  last_frame_ = f;
  return d;
}

}  // namespace hybridcell::humans
