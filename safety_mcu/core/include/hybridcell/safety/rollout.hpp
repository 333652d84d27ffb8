// Roll-out: where the robot can be from now until it has stopped, as a sequence of intervals in
// joint space. Interval k covers [t_k, t_k+1] of the horizon; every posture the robot can take in
// it lies within `pad_rad` (per joint) of the straight joint-space segment from posture `from`
// to posture `to` (a box around one posture when from == to).
//
// Horizon = reaction time (controller + safety_mcu side) + braking time T_b, so S_r and S_s of
// ISO/TS 15066 are inside the geometry, not added to the threshold. T_b is the time all joints
// share until standstill: a KR C4's STOP 1 and STOP 2 brake along the path, so every axis
// stops when the slowest one can. It is the largest over the joints of v / max_decel and, for
// the axes of the robot's Annex B table (RobotModel::stopping), the tabulated stopping time at
// the joint's speed fraction less the controller reaction; v = the speed a joint can have when
// braking begins. One T_b serves stop categories 0, 1 and 2 (docs/safety.md, "Path-synchronous
// braking and stopping data").
//   kPlan:      the host's RobotPlan, when fresh and consistent with the measured state: the
//               posture is the plan's at some path time t within [now - plan_max_lag_s,
//               now + plan_max_lead_s] (within plan_tolerance_rad per joint), the velocity is
//               lambda x the planned one at t for a lambda in [0, 1] (within
//               plan_velocity_tolerance_rad_s), the planned speeds are within the robot's
//               limits, and the plan lasts until the roll-out ends (a hold is explicit). The
//               roll-out covers the plan from the earliest such t to the latest plus the
//               horizon. This relies on the controller driving the planned path at a path rate
//               of at most 1 (override ramps, path-maintaining STOP 1/2 braking, no catching
//               up), as a KUKA controller does; a robot that ramps up or brakes along the path
//               therefore keeps its plan. The path stop ends within T_b, the common time, so
//               the path time advances by at most the horizon.
//   kWorstCase: per joint, the farthest the joint can get in either direction: full acceleration
//               during the reaction time, then braking to standstill within T_b, at v / T_b
//               (path-synchronous) or the joint's own max_decel, whichever is gentler: the
//               travel is max(v^2 / 2 max_decel, v T_b / 2). Assumes braking reaches its
//               deceleration at once (a brake's engage delay belongs to reaction_time_s) and
//               does not speed a joint up (a straight path in joint space while stopping).
//
// Allocation-free, no exceptions; cost O((intervals + waypoints) x joints + joints x table
// speed points), a few µs at most.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "hybridcell/protocol/messages.hpp"
#include "hybridcell/safety/robot_io.hpp"
#include "hybridcell/safety/robot_model.hpp"

namespace hybridcell::safety {

inline constexpr std::size_t kMaxRolloutIntervals = 32;

struct RolloutConfig {
  std::size_t intervals = 16;        // 1..kMaxRolloutIntervals
  double extra_reaction_s = 0.012;   // safety_mcu side: cycle period + fieldbus + jitter
  double min_horizon_s = 0.0;        // never roll out less than this (benchmarks, margins)
  double plan_max_age_s = 0.2;       // plan received longer ago than this is not used
  double plan_tolerance_rad = 0.03;  // measured vs planned position, per joint
  double plan_velocity_tolerance_rad_s = 0.2;
  double plan_max_lag_s = 0.5;   // the robot may trail the plan's timing by this much
  double plan_max_lead_s = 0.25;  // ... or lead it (still coasting when the host planned rest)
  double plan_speed_margin = 1.05;  // planned speeds above max_speed x this: not credible
  // Widen the plan's intervals by the deviation a robot leaving the plan with full acceleration
  // gains until the stop takes effect (velocity tolerance x T_r + a T_r^2 / 2, issue 19 §2).
  // Off by default for now: the shipped cell's layout stalls with it (docs/safety.md).
  bool plan_deviation_by_acceleration = false;
};

enum class RolloutSource : std::uint8_t { kWorstCase = 0, kPlan = 1 };

// Why the plan was or was not used this cycle (diagnostics: safety_mcu's mode lines).
enum class PlanVerdict : std::uint8_t {
  kUsed = 0,
  kAbsent,     // none received, wrong joint count or no waypoints
  kStale,      // received longer ago than plan_max_age_s
  kPosition,   // no planned posture of the lag/lead window is within plan_tolerance_rad
  kVelocity,   // postures match, but the velocity is not lambda x the planned one there
  kSpeed,      // a segment within the horizon is faster than the robot can drive
  kFuture,     // the plan's first waypoint lies beyond now + plan_max_lead_s: it says nothing
               // about the motion now (a plan that starts later is no "hold still")
  kShort,      // the plan ends before the roll-out does (a hold must be explicit: a last
               // waypoint at or after the roll-out's end)
};
const char* to_string(PlanVerdict v);

struct RolloutInterval {
  std::uint8_t from = 0;  // index into Rollout::postures
  std::uint8_t to = 0;
  JointVector pad_rad{};  // per-joint half-width of the deviation allowed around the segment
};

struct Rollout {
  RolloutSource source = RolloutSource::kWorstCase;
  PlanVerdict plan_verdict = PlanVerdict::kAbsent;
  double horizon_s = 0;
  // kPlan only: the plan's path times the postures sample, in equal steps (µs, plan clock).
  double plan_from_us = 0, plan_to_us = 0;
  // kPlan only: the latest matched path time (plan_to_us = this + horizon), and the smallest
  // path rate in [0, 1] consistent with the measured velocity at any matched time (0 where the
  // plan holds still): the robot drives its path at least this fast (speed_scaling.hpp).
  double plan_last_us = 0;
  double plan_rate_min = 0;
  std::size_t posture_count = 0;
  std::array<JointVector, kMaxRolloutIntervals + 1> postures{};
  // kPlan only: the path time of each posture (µs, plan clock).
  std::array<double, kMaxRolloutIntervals + 1> posture_time_us{};
  std::size_t interval_count = 0;
  // Intervals of the stop roll-out itself (the horizon above); extend_plan_rollout appends
  // intervals beyond it, which only the speed-scaling search reads.
  std::size_t stop_interval_count = 0;
  std::array<RolloutInterval, kMaxRolloutIntervals> intervals{};
};

// A plan as the roll-out reads it: the accepted message and when it was accepted.
struct PlanInput {
  bool present = false;
  std::uint64_t received_us = 0;
  protocol::RobotPlan plan{};
};

// Time the robot needs from the stop request to standstill at state `s` (s): the horizon,
// reaction time + T_b (above), at least min_horizon_s.
double stopping_horizon_s(const RobotModel& model, const RolloutConfig& config,
                          const RobotState& s);

// T_b for joint speeds `speed` (rad/s, magnitudes) when braking begins: the largest over the
// joints of speed / max_decel and, for the table's axes, the Annex B time at the speed fraction
// less the controller reaction (the common path-synchronous braking time above). Non-decreasing
// in every speed. O(joints x table speed points).
double braking_time_s(const RobotModel& model, const JointVector& speed);

// Fills `out` for the measured state at `now_us`, from the plan when usable (see above).
void compute_rollout(const RobotModel& model, const RolloutConfig& config, const RobotState& s,
                     const PlanInput& plan, std::uint64_t now_us, Rollout* out);

// Appends intervals to a plan roll-out (source kPlan) beyond its horizon: the plan's path from
// plan_to_us to `to_us` in `count` equal steps, with the plan intervals' pads. Stops short where
// the plan ends or a segment is faster than the robot can drive (the caller reads how far it
// got from posture_time_us); never beyond kMaxRolloutIntervals in all. Returns the intervals
// appended (0 for a worst-case roll-out).
std::size_t extend_plan_rollout(const RobotModel& model, const RolloutConfig& config,
                                const PlanInput& plan, double to_us, std::size_t count,
                                Rollout* out);

// Planned posture and joint velocity at `t_us`, linear between waypoints, holding before the
// first and after the last. False when the plan has no waypoints or the wrong joint count.
[[nodiscard]] bool sample_plan(const protocol::RobotPlan& plan, std::size_t joint_count,
                               std::uint64_t t_us, JointVector* q, JointVector* qd);

}  // namespace hybridcell::safety
