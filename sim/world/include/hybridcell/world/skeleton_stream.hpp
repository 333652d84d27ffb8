// The skeleton sensors of the cell as sim_world runs them live: the virtual Kinects of sim/humans
// at the extrinsics of the cell's skeleton-sensor file, capturing the performer on the
// CLOCK_MONOTONIC timeline and delivering each frame after its latency, in the UDP/JSON format
// sim_kinects sends. Every capture also writes the true body (sim/verify truth line).
//
// poll(now) does everything that is due up to now; call it often (>= 200 Hz). Not thread-safe.
// Allocates only for the truth line and the pending-delivery queue (bounded by sensors x latency).
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <string>
#include <vector>

#include "hybridcell/humans/performer.hpp"
#include "hybridcell/humans/virtual_kinect.hpp"
#include "hybridcell/hw/skeleton_udp.hpp"
#include "hybridcell/world/world_config.hpp"

namespace hybridcell::world {

struct SkeletonStreamStats {
  std::uint64_t captured = 0, sent = 0, send_errors = 0, truth_lines = 0;
};

// Sensor models for the configured extrinsics: unsynchronised phases from `t0_s`, per-sensor
// latencies as in sim_kinects' ring, seeds from `seed`.
std::vector<humans::KinectConfig> kinect_configs(const WorldConfig& config, double t0_s, std::uint64_t seed);

class SkeletonStream {
 public:
  // `sender` must be open; `truth` may be null (no truth log). Neither is owned.
  SkeletonStream(std::vector<humans::KinectConfig> sensors, const humans::Performer* person, hw::SkeletonUdpSender* sender,
                 std::FILE* truth);
  // Sends `sensor_id`'s frames to `sender` (not owned, open) instead of the default sender: one
  // sensor PC per Kinect (sensor_node, docs/distributed.md). At most kMaxRoutes routes; false
  // when full.
  [[nodiscard]] bool route(std::uint16_t sensor_id, hw::SkeletonUdpSender* sender);
  void poll(double now_s);
  static constexpr std::size_t kMaxRoutes = 8;
  [[nodiscard]] const SkeletonStreamStats& stats() const { return stats_; }

 private:
  std::vector<humans::VirtualKinect> sensors_;
  const humans::Performer* person_;
  hw::SkeletonUdpSender* sender_;
  std::array<std::uint16_t, kMaxRoutes> route_sensor_{};
  std::array<hw::SkeletonUdpSender*, kMaxRoutes> route_sender_{};
  std::size_t route_count_ = 0;
  std::FILE* truth_;
  std::deque<humans::Delivery> pending_;  // sorted by arrival
  double last_truth_s_ = -1;
  std::string line_;
  SkeletonStreamStats stats_;
};

}  // namespace hybridcell::world
