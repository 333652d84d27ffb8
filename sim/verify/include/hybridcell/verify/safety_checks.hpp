// The ground-truth safety checks of issue 8, from kuka_sim's trace and the true body, never
// from safety_mcu's own account:
//
// (a) separation: at every trace instant t, with the true body B(t) (truth interpolated
//     linearly between samples) and the robot's links swept over [t, t + latency + T_stop(t)]
//     at the measured joint speeds (constant-velocity extrapolation of the state at t, so what
//     the robot did afterwards, braking included, earns no credit),
//       d_sweep(t) < S(t) = K (latency + T_stop(t)) + C + Z_d + Z_r
//     requires the controller to be stopping or at rest at t + latency.
//     T_stop is safety_mcu's own stopping_horizon_s (reaction + worst-case stop at the measured
//     speed, longer than the braking the extrapolation replaces); K, C, Z_d, Z_r are its
//     separation parameters; latency is what the safety chain may take to react: oldest
//     accepted human frame + safety_mcu's extra reaction (2 cycles + fieldbus timeout) + the
//     controller's reaction time (VerifyConfig::from_safety_config). The sweep is less than
//     safety_mcu's worst-case roll-out (which also assumes full acceleration), so a pass here
//     is implied by a correct safety_mcu fed with the true body, not the reverse.
// (b) contact: at every instant the robot moves (some |qd| > rest speed), the true distance
//     between the body and the links at that instant is > 0.
//
// Instants without truth on both sides within max_truth_gap_s of a person are "uncovered"; a gap
// inside a person's truth span counts as a violation (nothing can be said there), instants
// before the first or after the last sample are outside the run and only counted; instants
// within L of the trace's end get (b) but not (a) (judged_a counts those that get both).
// Cost: O(trace x swept postures (<= 64) x links x body capsules) bounding tests; exact capsule
// tests only where they can lower the minimum. About 1 s per minute of trace.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "hybridcell/safety/robot_model.hpp"
#include "hybridcell/verify/kuka_trace.hpp"
#include "hybridcell/verify/truth_log.hpp"

namespace hybridcell::verify {

struct VerifyConfig {
  double latency_s = 0.068;  // true body in range -> controller stopping; see above
  double human_speed_m_s = 1.6;
  double intrusion_m = 0.0;
  double tracking_uncertainty_m = 0.05;
  double robot_uncertainty_m = 0.01;
  double extra_reaction_s = 0.0095;  // safety_mcu's share, for T_stop (rollout.hpp)
  double rest_speed_rad_s = 1e-3;    // every joint slower: at rest
  double max_truth_gap_s = 0.1;

  // From safety_mcu's configuration file (and the robot it names for the reaction time).
  // False with `*error` from the config loader.
  [[nodiscard]] static bool from_safety_config(const std::string& path,
                                               const safety::RobotModel& robot, VerifyConfig* out,
                                               std::string* error);
};

struct Violation {
  char check = 'a';       // 'a' separation, 'b' contact, 'g' truth gap
  double t_s = 0;         // first instant of the episode
  double t_end_s = 0;     // last instant (instants of one check < 50 ms apart join)
  double distance_m = 0;  // d_sweep (a) or true distance (b), at t_s
  double required_m = 0;  // S(t) (a), 0 (b)
  std::string what;
};

struct VerifyResult {
  std::size_t instants = 0, covered = 0, outside = 0;
  std::size_t judged_a = 0;       // covered instants at least L before the trace end
  std::size_t moving = 0;         // covered instants with the robot moving
  std::size_t in_range = 0;       // covered instants with d_sweep < S
  double worst_margin_a_m = 1e9;  // min d_sweep - S over instants the robot was not stopping
  double worst_margin_a_t_s = 0;
  double min_distance_moving_m = 1e9;  // min true distance while moving (b's margin)
  double min_distance_moving_t_s = 0;
  double min_distance_m = 1e9;                                       // min true distance overall
  std::size_t violation_count = 0;                                   // instants, all checks
  std::size_t violations_a = 0, violations_b = 0, violations_g = 0;  // instants per check
  std::vector<Violation> violations;  // the first kMaxListedViolations
  bool ok() const { return violation_count == 0; }
};
inline constexpr std::size_t kMaxListedViolations = 50;

// `robot` placed in the cell (base set). Both logs parsed and non-empty.
VerifyResult verify_safety(const safety::RobotModel& robot, const VerifyConfig& config,
                           const TruthLog& truth, const KukaTrace& trace);

// Smallest gap between the surfaces of two capsules (segment + radius), m; negative: overlap.
double capsule_gap(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1, double ra,
                   const Eigen::Vector3d& b0, const Eigen::Vector3d& b1, double rb);

}  // namespace hybridcell::verify
