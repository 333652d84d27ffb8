// The host's DDS input of skeleton frames (issue 25, docs/distributed.md): one reader per
// configured sensor on rt/hybridcell/kinect<ID>/skeletons, each received frame checked and handed
// to the tracker's entry point unchanged in kind: the UDP/JSON skeleton stream of LiveTracker
// (loopback datagram to its listen port), so fusion, its refusals and its frozen-sensor rule see
// DDS frames exactly as they see a local virtual Kinect's.
//
// Sensor health from the readers' QoS status: a frame makes a sensor kAlive; the writer's
// deadline missed (no frame for SkeletonQos::deadline_s) makes it kDeadlineMissed; its liveliness
// lost (a dead or frozen process stops asserting it for liveliness_lease_s) kLivelinessLost.
// Each change goes to `on_health` once, within deadline_s (or the lease) + poll_period_s. Tracks
// only that sensor fed then stop getting measurements and go lost after FusionConfig::
// lost_after_s (the spheres say kLost: safety_mcu stops the robot); a frozen node that keeps
// sending the same bodies is the tracker's frozen-sensor rule's to catch.
//
// Clock: every clock_period_s the input sends a clock request (clock_topic.hpp) and feeds each
// node's replies to that node's ClockEstimator; a frame's stamp (node clock) becomes its capture
// time in the host clock, and frames without an estimate or whose corrected time is implausible
// (ClockVerdict) are refused here (counted in clock_refused) before the tracker sees them. With
// correct_clocks false stamps pass unchanged (nodes that share the host's clock).
//
// One thread, started by start() and joined by stop()/the destructor; `on_health` runs on it.
// status() is thread-safe. start() throws dds::DdsError or std::runtime_error naming what failed.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hybridcell/dds/skeleton_topic.hpp"
#include "hybridcell/dds_input/clock_estimator.hpp"

namespace hybridcell::dds_input {

struct DdsSkeletonInputConfig {
  std::uint32_t domain_id = 0;
  std::vector<std::uint16_t> sensors;  // 1..16 each; one reader per id
  std::string forward_address = "127.0.0.1";
  std::uint16_t forward_port = 0;  // LiveTracker::local_port()
  dds::SkeletonQos qos;
  double poll_period_s = 0.005;  // bound on the delay a frame or a status change waits here
  bool correct_clocks = true;
  double clock_period_s = 0.2;  // one clock request to all nodes this often
  ClockEstimatorConfig clock;
};

enum class SensorHealth : std::uint8_t {
  kWaiting = 0,     // no frame yet
  kAlive,           // frames arrive within the deadline
  kDeadlineMissed,  // the writer missed its deadline: no frame for deadline_s
  kLivelinessLost,  // no live writer: the node died, froze, or left
};
const char* to_string(SensorHealth h);

struct DdsSensorStatus {
  std::uint16_t sensor_id = 0;
  SensorHealth health = SensorHealth::kWaiting;
  std::uint64_t frames = 0;           // forwarded to the tracker
  std::uint64_t refused = 0;          // samples that failed dds::from_sample or the clock check
  std::uint64_t clock_refused = 0;    // of those, refused by the clock check (ClockVerdict)
  std::uint64_t clock_exchanges = 0;  // replies accepted by the estimator
  ClockEstimate clock;                // as of the newest reply
  std::uint64_t deadline_missed = 0, liveliness_lost = 0;  // events
  std::uint64_t last_frame_us = 0;  // host CLOCK_MONOTONIC when the newest frame arrived
};

class DdsSkeletonInput {
 public:
  using HealthObserver =
      std::function<void(std::uint16_t sensor, SensorHealth health, std::uint64_t now_us)>;
  DdsSkeletonInput(DdsSkeletonInputConfig config, HealthObserver on_health = {});
  ~DdsSkeletonInput();
  DdsSkeletonInput(const DdsSkeletonInput&) = delete;
  DdsSkeletonInput& operator=(const DdsSkeletonInput&) = delete;

  void start();
  void stop();
  // One per configured sensor, in configuration order (copies).
  [[nodiscard]] std::vector<DdsSensorStatus> status() const;

 private:
  struct Impl;
  void run();
  void poll_reader(std::size_t i, std::uint64_t now_us);
  void poll_health(std::size_t i, std::uint64_t now_us);
  void poll_clock(std::size_t i, std::uint64_t now_us);
  void send_clock_request(std::uint64_t now_us);
  void set_health(std::size_t i, SensorHealth h, std::uint64_t now_us);

  DdsSkeletonInputConfig config_;
  HealthObserver on_health_;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::vector<DdsSensorStatus> status_;
};

}  // namespace hybridcell::dds_input
