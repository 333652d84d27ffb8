#include "hybridcell/tracking/sphere_tracker.hpp"

#include <utility>

#include "hybridcell/tracking/sphere_model.hpp"

namespace hybridcell::tracking {

SphereTracker::SphereTracker(Calibration calibration, const TrackerConfig& config)
    : tracker_(std::move(calibration), config.fusion), sphere_config_(config.spheres) {}

const protocol::HumanSpheres& SphereTracker::spheres(std::uint64_t now_us) {
  tracker_.snapshot(now_us, &fused_);
  make_human_spheres(fused_, sphere_config_, &msg_);
  return msg_;
}

}  // namespace hybridcell::tracking
