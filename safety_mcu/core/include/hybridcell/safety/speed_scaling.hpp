// Speed scaling (issue 21): the largest speed fraction lambda in [lambda_min, 1], in whole
// percent of the override, for which the separation holds with the robot slowing to lambda.
// docs/safety.md "Speed scaling (issue 21)" derives every term.
//
// Path rate: 1 is the program at 100 % override. h = verified_rate(the highest rate the
// controller can be at under what was commanded so far, rate_bound.hpp), l = verified_rate
// (lambda): the rates the verified speed lets through. Time 0 = the judged state's time.
// V(lambda) is the union of two motions:
//   stop now      the stop roll-out (rollout.hpp) with a plan's path rate <= h: the stop a
//                 cycle may ask for at any time; horizon H_stop;
//   stops up to l the override lambda in force by T_r, the rate bound falling at >= rho =
//                 1 / override_ramp_s from what earlier commands allow (h0 now, the schedule
//                 h1 - rho (t - T_r)) to l by t_l, then <= l; a stop may take effect at any s in
//                 [T_r, T_e], T_e = max(T_r, t_l) + T_r + lookahead_s (the stops of the cycles
//                 until the robot has run at l for the look-ahead), braking along the path from
//                 rate(s) within T_b of the speeds then.
// With a plan, V(lambda) is the plan's path up to the largest advance over s of the rate's
// integral plus rate(s) T_b(rate(s)) past the latest matched time: a prefix of one roll-out
// extended past the stop roll-out (extend_plan_rollout), so one separation pass gives every
// lambda's gap (SeparationPrefix). Without a plan each joint may accelerate at
// max_accel with speed <= rate x vcap after T_r (the stop roll-out's reaction phase before);
// its postures lie in the stop roll-out's last box grown by e_j per joint, so the gap is at
// least the stop roll-out's minus sum_j e_j x (lever of joint j to the tool + payload reach).
// lambda passes when that gap >= S_h(data age + H) + Z_d + Z_r, H = the latest standstill.
//
// The search: lambda = 1 if it passes, else 0 (STOP) if lambda_min fails, else bisection over
// the whole percents between, at most kScalingMaxIterations probes more: O(kScalingMaxIterations
// x joints x table speed points) after the one separation pass. Monotone: gaps that are no
// smaller for every lambda never give a smaller lambda. Relies on the controller keeping to the
// override as modelled, which the verified speed checks every cycle (STOP otherwise).
//
// Allocation-free, no exceptions, not thread-safe; time is an argument.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "hybridcell/safety/rate_bound.hpp"
#include "hybridcell/safety/robot_io.hpp"
#include "hybridcell/safety/robot_model.hpp"
#include "hybridcell/safety/rollout.hpp"
#include "hybridcell/safety/separation.hpp"

namespace hybridcell::safety {

inline constexpr std::size_t kScalingMaxIterations = 7;  // 2^7 > the 100 whole percents
// The stops during the ramp are bounded piece by piece: this many pieces without a plan (each
// costs a braking time and O(joints)), more with one (each costs only a braking time).
inline constexpr std::size_t kRampPieces = 3;
inline constexpr std::size_t kPlanRampPieces = 8;

struct SpeedScalingConfig {
  double min_fraction = 0.1;  // lambda_min; rounded up to a whole percent, in (0, 1]
  double rise_per_s = 0.5;    // commanded lambda rises by at most this per second
  double hysteresis = 0.05;   // ... and only when the allowed lambda is this much higher
  // The controller's slowest override ramp from 100 % to 0 (s): it lowers the path rate by at
  // least 1 / this per second once the new override is in force (kuka_sim: --override-ramp-s).
  double override_ramp_s = 0.25;
  // How much longer than the reaction time the robot may run at lambda before the stop of
  // V(lambda) takes effect (s): the time later cycles have to lower lambda further before the
  // robot's own stop gets too close, a look-ahead that trades speed for fewer STOPs.
  double lookahead_s = 0.1;
  // The verified speed lets through this much of the full path rate above the bound (and the
  // envelope's absolute tolerance, rate_bound.hpp).
  double speed_tolerance = 0.03;
};

// One cycle's input to the search, besides the roll-out and the separation pass.
struct ScalingInput {
  double reaction_s = 0;       // T_r of the stop roll-out (the state's age included)
  double rate_bound = 1;       // h0: rate now, in [0, 1]
  double rate_schedule = 1;    // h1: rate at t <= h1 - rho (t - T_r) (OverrideRateBound)
  double stop_horizon_s = 0;   // H_stop, the stop roll-out's horizon
  double data_age_s = 0;       // age of the human data, as the separation uses it
  double reported_uncertainty_m = 0;  // the tracker's Z_d (HumanSnapshot); config: the floor
  double payload_reach_m = 0;  // farthest payload point from the tool point (0: none)
  // The plan's joint speeds at path rate 1 over the roll-out (rad/s, magnitudes): braking from
  // lambda is from lambda x these (+ the plan velocity tolerance). Unset: 1.1 x max speed.
  bool has_path_speed = false;
  JointVector path_speed_rad_s{};
};

// One lambda's check.
struct ScaledCheck {
  bool pass = false;
  double gap_m = 0;       // gap of V(lambda) as bounded here
  double required_m = 0;  // separation it needs
  double horizon_s = 0;   // H
  double advance_s = 0;   // A (plans)
};

struct ScalingResult {
  std::uint8_t allowed_pct = 0;  // the largest lambda found, whole percent; 0: STOP
  std::uint8_t probes = 0;       // lambdas evaluated
  double horizon_s = 0;          // H of the decisive lambda (allowed, or lambda_min's)
  double gap_m = 0;              // its gap ...
  double required_m = 0;         // ... and the separation it needs
  // gap - required of the slowest fraction probed (lambda_min's, or 100 %'s when that passed
  // first): whether motion is possible at all, which the resume margin is judged on
  // (MonitorConfig::resume_age_margin_us). -inf when it failed.
  double floor_clearance_m = -std::numeric_limits<double>::infinity();
};

class SpeedScaling {
 public:
  // `model`, `separation` and `rollout` are borrowed and must outlive this object;
  // `speed_cap`: no accepted state is faster than this x max speed (MonitorConfig::
  // speed_tolerance). Precomputes T_b and verified_rate for every whole percent.
  SpeedScaling(const RobotModel& model, const SpeedScalingConfig& config,
               const SeparationConfig& separation, const RolloutConfig& rollout,
               const SpeedEnvelopeConfig& tolerance, double speed_cap);

  std::uint8_t min_pct() const { return min_pct_; }
  // The least p / T_b(p) over the whole percents: a path-synchronous stop lowers the path rate
  // at least this fast (per second), whatever rate it starts from (rate_bound.hpp).
  double slowest_brake_per_s() const { return slowest_brake_per_s_; }

  // The plan's joint speeds at rate 1 from `r.plan_from_us` on (for ScalingInput).
  void path_speed(const protocol::RobotPlan& plan, const Rollout& r, ScalingInput* in) const;
  // Plan roll-outs: the path time (µs) V(lambda_min) and V(1) reach (the extension covers
  // both; a lambda needing more fails), and the least separation any lambda requires.
  double plan_extension_to_us(const ScalingInput& in, const Rollout& r) const;
  double least_required_m(const ScalingInput& in) const;

  // Lambda = pct against the separation pass over `r` (`sep`, `prefix` with floor
  // least_required_m); `s` is the judged state the roll-out starts from.
  ScaledCheck check(std::uint8_t pct, const ScalingInput& in, const RobotState& s, const Rollout& r,
                    const SeparationResult& sep, const SeparationPrefix& prefix) const;
  void search(const ScalingInput& in, const RobotState& s, const Rollout& r,
              const SeparationResult& sep, const SeparationPrefix& prefix,
              ScalingResult* out) const;

 private:
  double required_m(double horizon_s, const ScalingInput& in) const;
  double plan_brake_s(double rate, const ScalingInput& in) const;
  double plan_advance_s(std::uint8_t pct, const ScalingInput& in, double* horizon_s) const;
  // No plan: the distance V(lambda) may reach beyond the stop roll-out's last box (m).
  double worst_case_excess_m(std::uint8_t pct, const ScalingInput& in, const RobotState& s,
                             const Rollout& stop, double* horizon_s) const;

  const RobotModel& model_;
  SpeedScalingConfig config_;
  const SeparationConfig& separation_;
  const RolloutConfig& rollout_;
  std::uint8_t min_pct_ = 10;
  double ramp_per_s_ = 4;  // rho
  double speed_cap_ = 1.1;
  std::array<double, 101> braking_s_{};  // T_b with every joint at pct % x speed_cap
  std::array<double, 101> verified_{};   // verified_rate(pct / 100)
  double slowest_brake_per_s_ = 1;
  JointVector tool_lever_m_{};  // lever of joint j to the tool capsule
};

// The commanded lambda: decreases at once, rises by at most rise_per_s and only when the
// allowed lambda exceeds it by the hysteresis (or is 100 %); after a STOP (debounced by the
// hold time) it starts at the allowed lambda.
class FractionCommand {
 public:
  explicit FractionCommand(const SpeedScalingConfig& config);
  // `allowed_pct`: this cycle's search (0: STOP, or any other stop cause). Returns the
  // override to command, 0 while stopped.
  std::uint8_t update(std::uint8_t allowed_pct, std::uint64_t now_us);
  std::uint8_t pct() const { return pct_; }

 private:
  SpeedScalingConfig config_;
  std::uint8_t min_pct_ = 10;
  double fraction_ = 0;  // rate-limited, continuous
  bool rising_ = false;
  std::uint8_t pct_ = 0;
  bool have_time_ = false;
  std::uint64_t last_us_ = 0;
};

}  // namespace hybridcell::safety
