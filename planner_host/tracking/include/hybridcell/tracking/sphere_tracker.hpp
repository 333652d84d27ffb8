// The per-event work of the host's tracker, shared by LiveTracker's thread and track_humans'
// replay: a skeleton frame into the HumanTracker, and the HumanSpheres of every track as of
// `now` (snapshot + sphere model). Time is an argument (µs, common time base). Not thread-safe;
// allocates nothing after construction and never throws after it (bad frames are a FrameStatus).
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridcell/protocol/messages.hpp"
#include "hybridcell/tracking/fusion.hpp"
#include "hybridcell/tracking/tracking_config.hpp"

namespace hybridcell::tracking {

class SphereTracker {
 public:
  // Throws CalibrationError as HumanTracker does.
  SphereTracker(Calibration calibration, const TrackerConfig& config);

  [[nodiscard]] FrameStatus add_frame(const hw::SkeletonFrame& frame, std::uint64_t now_us) {
    return tracker_.add_frame(frame, now_us);
  }
  // The spheres as of `now_us`; valid until the next call. Cost O(tracks x joints).
  const protocol::HumanSpheres& spheres(std::uint64_t now_us);
  // Tracks in the last spheres() (confirmed, lost ones included).
  [[nodiscard]] std::size_t humans() const { return fused_.count; }
  [[nodiscard]] const HumanTracker& tracker() const { return tracker_; }

 private:
  HumanTracker tracker_;
  SphereModelConfig sphere_config_;
  FusedHumans fused_;
  protocol::HumanSpheres msg_;
};

}  // namespace hybridcell::tracking
