// Acting on the calibration check in a running cell: a sensor the CalibrationMonitor reports as
// knocked (moved or turned since it was calibrated) is reported once and, by default, no longer
// fused, so the people are tracked from the sensors that still agree with the calibration.
//
// Why exclude rather than only report: a knocked Kinect's joints are displaced by the knock
// itself (10 cm for a 10 cm shift, about 10 cm at 3 m for a 2° turn). While it is fused, every
// joint it sees is pulled toward a wrong place and the tracker's own uncertainty
// (residual_uncertainty.hpp) grows the spheres by the whole displacement until someone
// recalibrates. Without it the other sensors carry the cell; where they see nobody the person is
// lost and safety_mcu stops the robot (the safe direction). With only two sensors the residual
// cannot tell which one moved, so both are reported and both excluded: the cell stops until it is
// recalibrated.
//
// An exclusion lasts until the process restarts with a new calibration (calibrate_sensors):
// nothing here un-knocks a sensor, because a sensor that agrees again after a knock is as likely
// to have been knocked back by chance as to be right.
//
// Threads: excluded() is lock-free and meant for the tracker's thread; offer() takes a short
// mutex (a frame copy into a reserved buffer); check() runs the monitor (allocates, O(pairs ×
// frames × joints), a few ms) and belongs on its own thread at `period_s`. Time is an argument
// (µs, the frames' time base). Nothing throws after construction.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "hybridcell/tracking/calibration.hpp"
#include "hybridcell/tracking/calibration_monitor.hpp"

namespace hybridcell::tracking {

struct KnockGuardConfig {
  bool enabled = true;          // run the check at all
  double period_s = 0.5;        // how often check() evaluates the monitor's window
  bool exclude_knocked = true;  // stop fusing a sensor once it is reported
  MonitorConfig monitor;
};

struct KnockReport {
  std::uint16_t sensor_id = 0;
  std::string name;      // from the calibration file
  double score_m = 0;    // the monitor's score when it was reported
  int scored_pairs = 0;  // sensor pairs behind the score (1: it could not be told apart)
  bool excluded = false;
};

// The log text of a report: "event=sensor_knocked sensor=2 name=east score_mm=98 pairs=3
// action=excluded t_us=... (recalibrate: calibrate_sensors)", for every program that logs one.
std::string describe(const KnockReport& report, std::uint64_t now_us);

class KnockGuard {
 public:
  // At most 32 calibrated sensors take part (the exclusion is a bitmask); more are ignored.
  KnockGuard(Calibration calibration, const KnockGuardConfig& config);

  // True once `sensor_id` was reported and exclude_knocked is on.
  [[nodiscard]] bool excluded(std::uint16_t sensor_id) const;
  // A frame the tracker accepted, queued for the next check(). Frames beyond 4 096 queued ones
  // are dropped and counted (the check thread stalled); the check then sees fewer matches.
  void offer(const hw::SkeletonFrame& frame);
  // Feeds the queued frames to the monitor and evaluates when `period_s` has passed since the
  // last evaluation. Returns the sensors reported knocked by this call (each sensor only once).
  std::vector<KnockReport> check(std::uint64_t now_us);

  [[nodiscard]] std::uint64_t dropped_frames() const { return dropped_.load(); }
  [[nodiscard]] const KnockGuardConfig& config() const { return config_; }

 private:
  Calibration calibration_;
  KnockGuardConfig config_;
  CalibrationMonitor monitor_;
  std::atomic<std::uint32_t> excluded_{0};  // bit i: calibration_.sensors[i]
  std::uint32_t reported_ = 0;              // check()'s thread only
  std::uint64_t last_eval_us_ = 0;
  bool evaluated_ = false;
  std::mutex queue_mutex_;
  std::vector<hw::SkeletonFrame> queue_;  // under queue_mutex_
  std::vector<hw::SkeletonFrame> taken_;  // check()'s thread only
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace hybridcell::tracking
