#include "hybridcell/tracking/sphere_model.hpp"

#include <algorithm>
#include <cmath>

namespace hybridcell::tracking {
namespace {

protocol::Sphere sphere(const Eigen::Vector3d& c, double r, double quality) {
  protocol::Sphere s;
  s.x = static_cast<float>(c.x());
  s.y = static_cast<float>(c.y());
  s.z = static_cast<float>(c.z());
  // Rounded up by a float ulp-scale margin so narrowing never shrinks a sphere.
  s.radius = static_cast<float>(r + 1e-6);
  s.quality = static_cast<std::uint8_t>(std::lround(std::clamp(quality, 0.0, 1.0) * 255.0));
  return s;
}

}  // namespace

std::uint16_t uncertainty_mm(double uncertainty_m) {
  // Rounded up, so the message never claims less than the estimate; NaN or <= 0 is "none";
  // beyond what the protocol carries it saturates (make_human_spheres then reports the people
  // lost: an estimate that large is no estimate).
  if (!(uncertainty_m > 0.0)) return 0;
  const double mm = std::ceil(uncertainty_m * 1000.0);
  return static_cast<std::uint16_t>(std::min(mm, double{protocol::kMaxTrackingUncertaintyMm}));
}

void make_spheres(const TrackView& track, const SphereModelConfig& config, protocol::Human* out) {
  out->id = track.id;
  out->state = track.state;
  std::size_t n = 0;
  const auto pad = [&](std::size_t j) {
    return std::min(config.pad_sigmas * track.sigma_m[j], config.max_pad_m);
  };
  for (std::size_t b = 0; b < hw::kBoneCount; ++b) {
    const std::size_t a = hw::index(hw::kBones[b].parent);
    const std::size_t c = hw::index(hw::kBones[b].child);
    const Eigen::Vector3d mid = 0.5 * (track.position[a] + track.position[c]);
    const double half = 0.5 * (track.position[a] - track.position[c]).norm();
    const double quality = (track.visible[a] ? 0.5 : 0.0) + (track.visible[c] ? 0.5 : 0.0);
    out->spheres[n++] =
        sphere(mid, half + config.limb_radius_m[b] + std::max(pad(a), pad(c)), quality);
  }
  for (const auto& [joint, radius] :
       {std::pair{hw::Joint::kHead, config.head_radius_m},
        std::pair{hw::Joint::kHandLeft, config.hand_radius_m},
        std::pair{hw::Joint::kHandRight, config.hand_radius_m}}) {
    const std::size_t j = hw::index(joint);
    out->spheres[n++] = sphere(track.position[j], radius + pad(j), track.visible[j] ? 1.0 : 0.0);
  }
  out->sphere_count = static_cast<std::uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i) {
    protocol::Sphere& s = out->spheres[i];
    if (!(static_cast<double>(s.radius) <= config.max_radius_m)) {
      s.radius = static_cast<float>(config.max_radius_m);
      out->state = protocol::TrackingState::kImplausible;
    }
  }
}

void make_human_spheres(const FusedHumans& fused, const SphereModelConfig& config,
                        protocol::HumanSpheres* out) {
  *out = protocol::HumanSpheres{};
  out->capture_time_us = fused.capture_time_us;
  out->tracking_uncertainty_mm = uncertainty_mm(fused.uncertainty_m);
  const std::size_t n = std::min(fused.count, protocol::kMaxHumans);
  for (std::size_t i = 0; i < n; ++i) make_spheres(fused.tracks[i], config, &out->humans[i]);
  if (fused.count > protocol::kMaxHumans) {
    out->humans[n - 1].state = protocol::TrackingState::kImplausible;
  }
  if (fused.uncertainty_m * 1000.0 > protocol::kMaxTrackingUncertaintyMm) {
    for (std::size_t i = 0; i < n; ++i) out->humans[i].state = protocol::TrackingState::kLost;
  }
  out->human_count = static_cast<std::uint8_t>(n);
}

}  // namespace hybridcell::tracking
