// How fast the controller can be driving its path, from the overrides and stops commanded so
// far (issue 21): the bound h the speed-scaling search starts its ramp from, and the envelope
// the measured speeds must keep once a lowered override is in force ("verified speed").
//
// Model (docs/safety.md "Speed scaling (issue 21)"): a command written at time s is in force
// at the controller by s + delay (delay = T_r, the reaction-time budget: the write, the
// tolerated failed writes and the controller's reaction) and may be in force at once. Path rate
// 1 is the program at 100 % override. An override o in force holds the rate at <= o after a
// ramp: the rate falls by at least ramp_per_s per second (the controller's override ramp)
// while above o, and may jump up to o at once. A stop in force brakes the rate to 0 along the
// path at >= brake_per_s per second (the path-synchronous stop from any speed fraction p ends
// within braking_time_s(p), so p / braking time >= brake_per_s); until its release is in force
// that slower slope applies. The bound is 1 before the first command.
//
// The verified speed: once the bound is below 1, every joint's judged speed (the larger of
// reported qd and the finite difference of q, robot_checks.hpp) must stay within
// verified_rate(bound) x max speed, and on a plan the slowest path rate consistent with the
// measured velocity (Rollout::plan_rate_min) within verified_rate(bound); the caller passes the
// largest bound since the oldest state the finite difference looked at (since()). The scaled
// roll-outs use the same verified_rate, so a robot the check lets through is inside them.
//
// Allocation-free, no exceptions, O(1) amortised per cycle (at most 101 history entries: one
// per distinct whole percent). Not thread-safe; time is an argument.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "hybridcell/safety/robot_io.hpp"
#include "hybridcell/safety/robot_model.hpp"
#include "hybridcell/safety/rollout.hpp"

namespace hybridcell::safety {

inline constexpr std::size_t kRateHistory = 128;  // > 101 distinct percents
inline constexpr std::size_t kRateRecent = 16;    // updates since() can look back over

class OverrideRateBound {
 public:
  // `ramp_per_s`, `brake_per_s` > 0; `delay_s` >= 0.
  OverrideRateBound(double ramp_per_s, double brake_per_s, double delay_s);

  // Ages the history to `now_us` (monotonic, non-decreasing) before this cycle's decision.
  void update(std::uint64_t now_us);
  // After the decision: what was commanded this cycle (`stop`: a safety stop 1 or 2).
  void commanded(std::uint64_t now_us, std::uint8_t override_pct, bool stop);

  double bound() const { return bound_; }  // h now, in [0, 1]
  // The decay schedule of what was commanded before now (s): if the next command is written at
  // `now_us`, the rate at now + t is at most schedule(now) - ramp_per_s x (t - delay) for every
  // t >= 0 (and at most bound()). It is max over the commands of (command - ramp_per_s x the
  // time since the next one was written), the last one counting as superseded now; 1 before the
  // first command; bound() while a stop may be in force (its braking is slower, and this
  // cycle's release takes effect within the delay).
  double schedule(std::uint64_t now_us) const;
  // The largest bound in force since `t_us` (up to the last update); 1 when the last
  // kRateRecent updates do not reach back that far.
  double since(std::uint64_t t_us) const;

 private:
  double schedule_raw(std::uint64_t now_us) const;
  struct Entry {
    std::uint64_t t_us = 0;
    double value = 0;
  };
  double ramp_per_s_, brake_per_s_;
  std::uint64_t delay_us_;
  std::array<Entry, kRateHistory> q_{};  // values strictly decreasing from the front
  std::size_t head_ = 0, size_ = 0;
  double bound_ = 1;
  bool have_update_ = false;
  std::uint64_t last_us_ = 0;
  bool have_command_ = false;
  double h1_ = 1;          // schedule of the superseded commands at h1_us_
  double last_value_ = 1;  // the last command
  std::uint64_t h1_us_ = 0;
  bool stop_active_ = false;  // the last command was a stop
  bool have_release_ = false;
  std::uint64_t release_us_ = 0;  // first non-stop command after the last stop
  struct Recent {
    std::uint64_t t_us = 0;
    double bound = 1;
  };
  std::array<Recent, kRateRecent> recent_{};
  std::size_t recent_head_ = 0, recent_count_ = 0;
};

struct SpeedEnvelopeConfig {
  double tolerance_rad_s = 0.05;  // RobotCheckConfig::envelope_tolerance_rad_s
  double tolerance_frac = 0.03;   // SpeedScalingConfig::speed_tolerance, of the full rate
};

// The path rate the verified speed lets through under a bound `rate`:
// min(1, rate + tolerance_frac + tolerance_rad_s / the slowest joint's max speed).
double verified_rate(const RobotModel& model, const SpeedEnvelopeConfig& config, double rate);

// False when the judged state `s` is faster than `rate` allows: a joint above
// verified_rate(rate) x its max speed, or on a used plan (`rollout` is this cycle's) a least
// consistent path rate above verified_rate(rate). Always true at rate >= 1. O(joints).
[[nodiscard]] bool speed_within_rate(const RobotModel& model, const SpeedEnvelopeConfig& config,
                                     const RobotState& s, const Rollout& rollout, double rate);

}  // namespace hybridcell::safety
