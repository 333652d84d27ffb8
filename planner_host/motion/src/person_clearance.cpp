#include "hybridcell/motion/person_clearance.hpp"

#include <algorithm>
#include <cmath>

#include "hybridcell/safety/geometry.hpp"
#include "hybridcell/safety/kinematics.hpp"

namespace hybridcell::motion {

void PersonPredictor::update(const protocol::HumanSpheres& spheres, std::uint64_t now_us) {
  const double dt = previous_us_ == 0 || now_us <= previous_us_
                        ? -1.0
                        : static_cast<double>(now_us - previous_us_) * 1e-6;
  std::vector<Keyed> next;
  const std::size_t humans = std::min<std::size_t>(spheres.human_count, protocol::kMaxHumans);
  for (std::size_t h = 0; h < humans; ++h) {
    const protocol::Human& person = spheres.humans[h];
    if (person.state == protocol::TrackingState::kLost) continue;
    const std::size_t n = std::min<std::size_t>(person.sphere_count, protocol::kMaxSpheresPerHuman);
    for (std::size_t i = 0; i < n; ++i) {
      const protocol::Sphere& s = person.spheres[i];
      const Eigen::Vector3d c(s.x, s.y, s.z);
      if (!c.allFinite() || !std::isfinite(s.radius) || s.radius < 0) continue;
      Keyed k{person.id, static_cast<std::uint8_t>(i), {c, Eigen::Vector3d::Zero(), s.radius}};
      const auto was = std::find_if(previous_.begin(), previous_.end(), [&](const Keyed& p) {
        return p.human_id == k.human_id && p.index == k.index;
      });
      if (was != previous_.end() && dt > 0 && dt <= config_.max_dt_s) {
        if (dt < config_.min_dt_s) {
          k.sphere.velocity_m_s = was->sphere.velocity_m_s;  // too close to difference
        } else {
          Eigen::Vector3d v = (c - was->sphere.centre_m) / dt;
          const double speed = v.norm();
          if (speed > config_.max_speed_m_s) v *= config_.max_speed_m_s / speed;
          k.sphere.velocity_m_s = v;
        }
      }
      next.push_back(k);
    }
  }
  // Snapshots too close together keep the older reference, so the next difference spans enough
  // time to be meaningful.
  if (dt < 0 || dt >= config_.min_dt_s) {
    previous_ = next;
    previous_us_ = now_us;
  }
  current_.clear();
  for (const Keyed& k : next) current_.push_back(k.sphere);
}

PathClearance path_clearance(const safety::RobotModel& robot, const TimedPath& path, double from_s,
                             double to_s, const std::vector<PersonSphere>& people,
                             const PredictionConfig& prediction, double sample_s) {
  PathClearance out;
  if (people.empty() || path.empty() || !(sample_s > 0)) return out;
  out.any_person = true;
  const double a = std::clamp(from_s, 0.0, path.duration_s());
  const double b = std::clamp(to_s, a, path.duration_s());
  const std::size_t steps = static_cast<std::size_t>(std::ceil((b - a) / sample_s));
  for (std::size_t k = 0; k <= steps; ++k) {
    const double t = std::min(b, a + static_cast<double>(k) * sample_s);
    JointArray q{};
    if (!path.sample(t, &q)) break;
    safety::JointVector jq{};
    for (std::size_t j = 0; j < path.joint_count && j < jq.size(); ++j) jq[j] = q[j];
    safety::RobotPose pose;
    safety::forward_kinematics(robot, jq, &pose);
    const double ahead = std::min(t - a, prediction.horizon_s);
    for (const PersonSphere& s : people) {
      const Eigen::Vector3d c = s.centre_m + s.velocity_m_s * ahead;
      const double r = s.radius_m + prediction.growth_m_per_s * ahead;
      for (std::size_t i = 0; i < pose.capsule_count; ++i) {
        const safety::Capsule& cap = pose.capsules[i];
        const double d = safety::point_segment_distance(c, cap.a, cap.b) - cap.radius - r;
        if (d < out.clearance_m) {
          out.clearance_m = d;
          out.at_path_s = t;
          out.capsule = i;
        }
      }
    }
  }
  return out;
}

bool JobGate::may_start(const PathClearance& clearance, double now_s) {
  const bool clear = !clearance.any_person || clearance.clearance_m >= config_.min_clearance_m;
  if (!waiting_) {
    if (clear) return true;
    waiting_ = true;
    since_s_ = now_s;
    return false;
  }
  if (clear || now_s - since_s_ >= config_.max_wait_s) {
    total_s_ += now_s - since_s_;
    waiting_ = false;
    return true;
  }
  return false;
}

}  // namespace hybridcell::motion
