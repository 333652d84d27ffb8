// Speed and separation monitoring (ISO/TS 15066, 5.5.4): the smallest gap between any human
// sphere and the volume the robot sweeps over its roll-out, and the separation it must keep.
//
//   S_p = S_h + S_r + S_s + C + Z_d + Z_r
//   S_r + S_s: inside the geometry (the roll-out covers the reaction and stopping motion);
//   S_h + C = ISO 13855's S = K x T + C with T = data age + horizon (the human's travel while
//         data ages and the robot reacts and stops) and the standard's rule for K: K = 2.0 m/s
//         where that gives S <= 0.5 m (at least 0.1 m), else K = 1.6 m/s (at least 0.5 m);
//   Z_d: the tracker's reported uncertainty, never below the configured floor
//        (effective_tracking_uncertainty_m); Z_r: a configured constant. docs/safety.md has
//        the numbers and their sources.
//
// The gap is exact for the swept volume as the roll-out describes it (hull of link capsules
// between samples, grown by the interval's joint pads through the link levers and by the
// chord error of the joint-space segment); culling by bounding spheres never changes the
// minimum. Allocation-free; cost O(intervals x links x spheres) in the worst case.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>

#include "hybridcell/protocol/messages.hpp"
#include "hybridcell/safety/kinematics.hpp"
#include "hybridcell/safety/rollout.hpp"

namespace hybridcell::safety {

struct SeparationConfig {
  double human_speed_m_s = 1.6;          // K of ISO 13855 where S exceeds the transition
  double human_speed_near_m_s = 2.0;     // K of ISO 13855 up to the transition
  double approach_transition_m = 0.5;    // S up to which K = human_speed_near_m_s applies
  double min_approach_m = 0.1;           // ISO 13855's smallest S
  double intrusion_m = 0.0;              // C; body spheres already cover hands and arms
  double tracking_uncertainty_m = 0.05;  // Z_d, on top of the tracker's own sphere padding
  double robot_uncertainty_m = 0.01;     // Z_r: encoder resolution, model and tool tolerance
};

// S_h + C of the header's formula for a total time `t_s` (data age + horizon), m. Continuous
// and non-decreasing in t_s for the shipped values (K_near x T_transition >= the transition).
double approach_distance_m(const SeparationConfig& config, double t_s);

// Spheres are culled in groups of consecutive spheres (trackers send them limb by limb).
inline constexpr std::size_t kSphereGroup = 6;
inline constexpr std::size_t kMaxGroups =
    protocol::kMaxHumans * ((protocol::kMaxSpheresPerHuman + kSphereGroup - 1) / kSphereGroup);

// Human spheres in the cell frame, converted once per accepted message.
struct HumanSnapshot {
  std::uint64_t capture_time_us = 0;
  // The tracker's own bound on its joint error beyond the sphere padding, m (the message's
  // tracking_uncertainty_mm; 0: not reported). effective_tracking_uncertainty_m applies it.
  double reported_uncertainty_m = 0;
  std::size_t human_count = 0;
  std::array<protocol::TrackingState, protocol::kMaxHumans> state{};
  std::array<std::uint16_t, protocol::kMaxHumans> id{};  // tracker identity, for plausibility
  std::array<std::size_t, protocol::kMaxHumans> sphere_count{};
  std::array<std::array<Eigen::Vector3d, protocol::kMaxSpheresPerHuman>, protocol::kMaxHumans>
      centre{};
  std::array<std::array<double, protocol::kMaxSpheresPerHuman>, protocol::kMaxHumans> radius{};
  // Bounding spheres of groups of up to kSphereGroup spheres of one human.
  std::size_t group_count = 0;
  std::array<std::uint8_t, kMaxGroups> group_human{};
  std::array<std::uint8_t, kMaxGroups> group_first{};
  std::array<std::uint8_t, kMaxGroups> group_size{};
  std::array<Eigen::Vector3d, kMaxGroups> group_centre{};
  std::array<double, kMaxGroups> group_radius{};
};

// Converts an accepted message (ranges already checked by the receiver checker).
void make_snapshot(const protocol::HumanSpheres& msg, HumanSnapshot* out);

// Z_d in force, m: the tracker's reported uncertainty where it exceeds the configured
// tracking_uncertainty_m, which is the floor. A degraded tracker (a knocked sensor, a poor
// calibration) thus widens the separation by itself, while one that reports less than the
// floor, or nothing, can never narrow it (docs/safety.md, "Z_d").
double effective_tracking_uncertainty_m(const SeparationConfig& config, double reported_m);

struct SeparationResult {
  // Smallest surface gap over spheres x swept volume (<0: overlap), exact when it is at least
  // required_m; below that, the first gap found below required_m (the search stops there, the
  // decision being made; `exact` is then false) - an upper bound of the smallest.
  double min_gap_m = 0;
  bool exact = true;
  double required_m = 0;    // S_h + C + Z_d + Z_r for this cycle
  bool any_sphere = false;  // false when nobody is tracked: min_gap_m is then +inf
  std::size_t human = 0, sphere = 0, interval = 0, link = 0;  // where the minimum is
};

// One piece of swept volume: link `link` over interval `interval`, with its bounding sphere.
struct SweptPiece {
  Eigen::Vector3d a0, b0, a1, b1;  // capsule segment at the interval's start and end postures
  Eigen::Vector3d mid;             // bounding sphere centre
  double reach = 0;                // bounding sphere radius, including `grow`
  double grow = 0;                 // link radius + interval pad (m)
  bool still = false;              // a0/b0 == a1/b1: a capsule, not a hull
};

// What the gripper carries (issue 19 §2): capsules in the flange frame (the last joint's frame
// moved to the tool point), swept with the tool like one more link. From the plan while it is
// used, else the configured largest payload envelope.
struct Payload {
  std::size_t count = 0;  // 0..protocol::kMaxPayloadCapsules
  std::array<protocol::PayloadCapsule, protocol::kMaxPayloadCapsules> capsules{};
};

// Preallocated scratch for one robot: posed capsules for every roll-out posture.
struct SeparationWorkspace {
  std::array<RobotPose, kMaxRolloutIntervals + 1> poses{};
  std::size_t piece_count = 0;
  std::array<SweptPiece, kMaxRolloutIntervals * (kMaxCapsules + protocol::kMaxPayloadCapsules)>
      pieces{};
};

// The smallest gap over the first k + 1 intervals, for every k (speed_scaling.hpp: a scaled
// plan roll-out is a prefix of one longer roll-out). With it the search ends only once the gap
// is below `floor_m` (no prefix through that interval can pass then), not at required_m;
// SeparationResult stays the stop roll-out's (its first rollout.stop_interval_count intervals),
// exact unless the search ended inside them.
struct SeparationPrefix {
  double floor_m = 0;                                      // in: the least separation required
  std::array<double, kMaxRolloutIntervals> min_through{};  // out: smallest gap, intervals 0..k
  std::size_t complete = 0;  // out: intervals searched; min_through beyond is below floor_m
};

// `payload`: what the tool carries (nothing: the bare gripper). SeparationResult::link is then
// joint_count + 1 + c for payload capsule c. `prefix` (may be null): see SeparationPrefix.
void compute_separation(const RobotModel& model, const SeparationConfig& config,
                        const Rollout& rollout, const HumanSnapshot& humans, double data_age_s,
                        const Payload& payload, SeparationWorkspace* ws, SeparationResult* out,
                        SeparationPrefix* prefix = nullptr);
inline void compute_separation(const RobotModel& model, const SeparationConfig& config,
                               const Rollout& rollout, const HumanSnapshot& humans,
                               double data_age_s, SeparationWorkspace* ws, SeparationResult* out) {
  compute_separation(model, config, rollout, humans, data_age_s, Payload{}, ws, out);
}

// Distance growth for one interval and link (m): joint pads through the levers plus the chord
// error of the straight joint-space segment between the interval's postures.
// `extra_lever_m` lengthens every lever (a payload point's distance from the tool point).
double interval_pad_m(const RobotModel& model, const Rollout& rollout, std::size_t interval,
                      std::size_t link, double extra_lever_m = 0.0);

}  // namespace hybridcell::safety
