// The protocol RobotPlan that safety_mcu rolls out, cut from a TimedPath.
//
// safety_mcu uses a plan only while it is fresh (plan_max_age_s, 0.2 s by default: re-send at
// >= 5 Hz) and the measured q and qd are the plan's at a path time within 0.5 s behind or
// 0.25 s ahead of its clock, at a path rate in [0, 1] (plan_tolerance_rad,
// plan_velocity_tolerance_rad_s, plan_max_lag_s, plan_max_lead_s); otherwise it falls back to
// its worst-case roll-out (safe, only slower). So the host cuts the window at the robot's actual progress along the path
// (progress_from_q), not at the wall-clock time the job was sent: kuka_sim's start ramp, stops
// and override all shift the robot's progress against the path's own clock.
// Cost O(window points); no allocation; never throws.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "hybridcell/motion/timed_path.hpp"
#include "hybridcell/protocol/messages.hpp"

namespace hybridcell::motion {

// How long the explicit hold that closes a window at the path's end lasts (s).
inline constexpr double kFinalHoldS = 5.0;

struct PlanWindowConfig {
  double horizon_s = 1.0;  // wall time covered ahead of now: safety_mcu's roll-out needs
                           // its stopping horizon (~0.6 s for this robot at full speed)
                           // past the latest path time it matches (up to 0.25 s ahead),
                           // within a plan up to 0.2 s old
  double lead_s = 0.024;   // path time kept before the progress, so that safety_mcu
                           // sampling at `now` sees the planned velocity, not the hold
                           // before waypoint 0
  double path_rate = 1.0;  // path seconds per second at which the robot advances now
                           // (the controller's override and start ramp; the host
                           // measures it from successive progress values), clamped
                           // to [0.1, 1]
  std::size_t max_points = protocol::kMaxWaypoints;  // 2..kMaxWaypoints
  // > 0: the controller's speed ramp (path-rate units per second, 1 / ramp time). From now on
  // the window's rate then starts at path_rate (clamped to [0, rate_target], so a held robot
  // is 0) and rises by this per second to rate_target, as the controller does once released;
  // 0: constant path_rate (clamped to [0.1, 1]).
  double ramp_per_s = 0.0;
  double rate_target = 1.0;  // (0, 1]: 1 in RUN, the override in SLOW
  // Path time beyond which the controller has no motion (the end of the last job sent to it):
  // the window ends there with the explicit hold, as at the path's end. A robot waiting for
  // its next stretch is then declared at rest where it waits, not as about to drive on, which
  // is true as long as the host sends the extended window before the next job (RobotDriver
  // does). Infinity (the default): the whole path is with the controller. Must not be NaN.
  double end_s = std::numeric_limits<double>::infinity();
};

// Path time covered `wall_s` seconds after now under the config's rate model, and its inverse.
double window_path_advance(const PlanWindowConfig& config, double wall_s);
double window_wall_time(const PlanWindowConfig& config, double path_advance_s);

// Fills *out with the window of `path` from path time progress_s - lead to progress_s +
// horizon x rate (clamped to the path), timed so that path time progress_s falls on `now_us`
// and path time runs at path_rate. Waypoints are spaced ~16 ms apart by default, so the
// chord velocities stay within safety_mcu's velocity tolerance at the robot's accelerations.
// A window that
// reaches the path's end closes with the final posture again kFinalHoldS later (an explicit
// hold, which safety_mcu requires); past the end the window is that hold alone (2 waypoints).
// "The end" is the path's end or config.end_s, whichever comes first. False (and *out holds
// still: waypoint_count 0) for an empty path, a non-finite progress or a bad config.
bool robot_plan_window(const TimedPath& path, double progress_s, std::uint64_t now_us,
                       std::uint32_t plan_id, const PlanWindowConfig& config,
                       protocol::RobotPlan* out);

// Path time in [hint_s - back_s, hint_s + ahead_s] (clamped to the path) whose posture is nearest
// to the measured `q` (max-norm over joints, rad); *distance_rad gets that distance. Use the last
// progress as the hint. Returns hint_s clamped when the path is empty.
double progress_from_q(const TimedPath& path, const JointArray& q, double hint_s, double back_s,
                       double ahead_s, double* distance_rad = nullptr);

}  // namespace hybridcell::motion
