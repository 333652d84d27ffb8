// Follows the robot along a TimedPath from its measured postures and cuts the RobotPlan windows
// safety_mcu accepts (robot_plan_window.hpp explains why the cut must follow the measured
// progress and rate). Feed every joint-state sample to update(); call window() at >= 20 Hz.
//
// Time is an argument (monotonic µs, the protocol's common time base). No allocation after
// construction, never throws; cost of update() O(path samples in 0.55 s), of window() O(64).
// Not thread-safe. The path is borrowed and must outlive the tracker (or reset()).
#pragma once

#include <array>
#include <cstdint>

#include "hybridcell/motion/robot_plan_window.hpp"
#include "hybridcell/motion/timed_path.hpp"

namespace hybridcell::motion {

// The host's model of the controller's path progress between job-status samples (s of path
// time): progress_s advanced by path_rate x dt_s, but never past limit_s, which the caller sets
// to the end of the last job the controller has reported running or done, and no further than
// the jobs sent. A controller that is held keeps a queued job unstarted, so the jobs after the
// last reported one have not begun, whatever the host sent. Without this limit, a host that
// counted its own planning time as motion put its windows ahead of a robot that never started
// (fresh-clone CI, 2026-12-25): safety_mcu's plan check failed, its worst-case roll-out held the
// robot, and no status came to correct the belief. Never moves progress back; negative or
// non-finite rate or dt count as 0. O(1).
double modelled_progress(double progress_s, double path_rate, double dt_s, double limit_s);

class PlanTracker {
 public:
  explicit PlanTracker(const PlanWindowConfig& config = {}) : config_(config) {}

  // Starts following `path` from its beginning (nullptr: no motion, windows say "hold").
  void reset(const TimedPath* path);
  // A measured posture at now_us. Progress moves forward along the path (see progress_from_q);
  // the rate is measured over the newest sample at least 20 ms older.
  void update(const JointArray& q, std::uint64_t now_us);

  double progress_s() const { return progress_; }
  double rate() const { return rate_; }              // path s per s, [0.1, 1] once known
  double measured_rate() const { return raw_rate_; } // the same in [0, 1] (0: held)
  double distance_rad() const { return distance_; }  // measured q to the path, max-norm
  bool done() const;                                 // progress at the path's end

  // The window for now_us: progress extrapolated from the last update at the measured rate
  // (at most 0.1 s ahead). Without a path: a hold (waypoint_count 0) and false.
  bool window(std::uint64_t now_us, std::uint32_t plan_id, protocol::RobotPlan* out) const;

 private:
  struct Sample {
    std::uint64_t t_us = 0;
    double progress = 0;
  };
  PlanWindowConfig config_;
  const TimedPath* path_ = nullptr;
  double progress_ = 0, rate_ = 1.0, raw_rate_ = 0.0, distance_ = 0;
  std::array<Sample, 16> history_{};
  std::size_t count_ = 0, head_ = 0;  // ring of recent samples
};

}  // namespace hybridcell::motion
