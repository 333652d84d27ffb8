#include "hybridcell/safety/body_plausibility.hpp"

#include <Eigen/Core>
#include <algorithm>

namespace hybridcell::safety {
namespace {

Eigen::Vector3d centre_of(const protocol::Sphere& s) { return Eigen::Vector3d(s.x, s.y, s.z); }

bool judged(protocol::TrackingState s) {
  return s == protocol::TrackingState::kTracked || s == protocol::TrackingState::kOccluded;
}

// Index of the previous snapshot's person with tracker id `id`, or -1.
int previous_index(const HumanSnapshot& prev, std::uint16_t id) {
  for (std::size_t h = 0; h < prev.human_count; ++h) {
    if (prev.id[h] == id) return static_cast<int>(h);
  }
  return -1;
}

}  // namespace

const char* to_string(BodyVerdict v) {
  switch (v) {
    case BodyVerdict::kPlausible: return "plausible";
    case BodyVerdict::kTooFewSpheres: return "too few spheres";
    case BodyVerdict::kTooLarge: return "larger than a body";
    case BodyVerdict::kTooFast: return "faster than a human";
  }
  return "?";
}

BodyVerdict judge_bodies(const protocol::HumanSpheres& msg, const HumanSnapshot* previous,
                         double received_interval_s, const BodyPlausibilityConfig& config) {
  const std::size_t humans = std::min<std::size_t>(msg.human_count, protocol::kMaxHumans);
  for (std::size_t h = 0; h < humans; ++h) {
    const protocol::Human& hu = msg.humans[h];
    if (!judged(hu.state)) continue;
    const std::size_t n = std::min<std::size_t>(hu.sphere_count, protocol::kMaxSpheresPerHuman);
    if (n < config.min_spheres || n == 0) return BodyVerdict::kTooFewSpheres;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) mean += centre_of(hu.spheres[i]);
    mean /= static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) {
      // `!(<=)` so that a NaN (never accepted by the checker, but cheap to refuse) counts.
      if (!((centre_of(hu.spheres[i]) - mean).norm() <= config.max_body_radius_m)) {
        return BodyVerdict::kTooLarge;
      }
    }
    if (previous == nullptr) continue;
    const int p = previous_index(*previous, hu.id);
    if (p < 0 || !judged(previous->state[static_cast<std::size_t>(p)])) continue;
    const double capture_dt_s =
        msg.capture_time_us > previous->capture_time_us
            ? static_cast<double>(msg.capture_time_us - previous->capture_time_us) * 1e-6
            : 0.0;
    const double dt_s = std::max(capture_dt_s, std::max(received_interval_s, 0.0));
    const double reach = config.max_speed_m_s * dt_s + config.noise_m;
    const std::size_t common =
        std::min(n, previous->sphere_count[static_cast<std::size_t>(p)]);
    for (std::size_t i = 0; i < common; ++i) {
      const double moved =
          (centre_of(hu.spheres[i]) - previous->centre[static_cast<std::size_t>(p)][i]).norm();
      if (!(moved <= reach)) return BodyVerdict::kTooFast;
    }
  }
  return BodyVerdict::kPlausible;
}

}  // namespace hybridcell::safety
