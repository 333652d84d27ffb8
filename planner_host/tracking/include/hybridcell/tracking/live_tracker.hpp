// The host's live tracking loop as a library (what track_humans --listen runs, and planner_host
// runs in-process): skeleton frames from the UDP/JSON stream -> SphereTracker -> HumanSpheres,
// handed to `publish` at every fused frame and at least every `max_publish_period_s` without
// input (so safety_mcu hears that tracks went lost instead of seeing silence).
// One thread, started by start() and joined by stop()/the destructor; with
// tracker.calibration_check enabled a second one runs the check (knock_guard.hpp) every
// period_s, off the tracking thread because an evaluation costs milliseconds, and a sensor it
// reports is no longer fused (its frames count as refused and excluded). The publish callback and
// the other hooks run on the tracking thread, on_knock on the check's. latest() and counters() are
// thread-safe. Throws std::runtime_error from start() when the listen socket cannot be opened; the
// loop itself never throws and counts bad frames.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "hybridcell/hw/skeleton.hpp"
#include "hybridcell/protocol/clock.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "hybridcell/tracking/calibration.hpp"
#include "hybridcell/tracking/tracking_config.hpp"

namespace hybridcell::tracking {

struct LiveTrackerConfig {
  std::string listen_address = "127.0.0.1";
  std::uint16_t listen_port = 0;  // 0: any free port (see local_port())
  double max_publish_period_s = 0.05;
  TrackerConfig tracker;
};

struct LiveTrackerCounters {
  std::uint64_t frames = 0, refused = 0, bad_datagrams = 0, published = 0;
  std::uint64_t excluded = 0;       // frames of a sensor found knocked, not fused (also in refused)
  std::size_t humans = 0;           // in the last snapshot
  std::size_t knocked_sensors = 0;  // reported by the calibration check (knock_guard.hpp)
};

// Optional observers for a tool that logs or records (track_humans); empty ones cost nothing.
struct LiveTrackerHooks {
  // Every decoded frame with the tracker's verdict, before the spheres are published.
  std::function<void(const hw::SkeletonFrame& frame, FrameStatus status, std::uint64_t now_us)> on_frame;
  // Every datagram that was not a valid skeleton frame: the receiver's message and its count.
  std::function<void(const std::string& error, std::uint64_t count)> on_bad_datagram;
  // A sensor the calibration check reported knocked (once per sensor; from the check's thread).
  std::function<void(const KnockReport& report, std::uint64_t now_us)> on_knock;
};

class LiveTracker {
 public:
  using Publish = std::function<void(const protocol::HumanSpheres& spheres, std::uint64_t now_us)>;
  LiveTracker(Calibration calibration, LiveTrackerConfig config, Publish publish,
              LiveTrackerHooks hooks = {});
  ~LiveTracker();
  LiveTracker(const LiveTracker&) = delete;
  LiveTracker& operator=(const LiveTracker&) = delete;

  void start();
  void stop();
  [[nodiscard]] std::uint16_t local_port() const { return port_; }
  // The last published spheres (copy, ~2 KiB) and the counters.
  [[nodiscard]] protocol::HumanSpheres latest() const;
  [[nodiscard]] LiveTrackerCounters counters() const;

 private:
  void run();
  void run_check();  // the calibration check's thread (tracker.calibration_check)
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::thread check_thread_;
  mutable std::mutex mutex_;
  protocol::HumanSpheres latest_{};
  LiveTrackerCounters counters_;
  Publish publish_;
  LiveTrackerHooks hooks_;
  LiveTrackerConfig config_;
};

// CLOCK_MONOTONIC in microseconds (the common time base of host and safety_mcu): the protocol's.
using protocol::monotonic_us;

}  // namespace hybridcell::tracking
