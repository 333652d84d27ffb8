// The ground-truth safety checks (issues 8 and 19 §5), from kuka_sim's trace and the true body
// only. The judge shares nothing with safety_mcu but the robot description (links, forward
// kinematics, rated joint speeds): no roll-out, stopping horizon, separation formula or
// configuration value of safety_mcu enters it.
//
// (a) reach before rest: at every trace instant t with the robot moving and a true body B(t)
//     (truth interpolated linearly between samples), with
//       t_rest  = the first instant of a sustained rest at or after t (braking_evidence.hpp),
//       H(t)    = min(t_rest - t, reaction_s + T_b(sigma(t)))
//       R(H)    = ISO 13855 approach distance in H: 2.0 m/s x H while that is <= 0.5 m, else
//                 max(0.5 m, 1.6 m/s x H)   (+ margin_m)
//     the links that move in the window, at the robot's recorded postures over [t, t + H] (the
//     trace's samples, the first one at or after t + H included; each less half the link travel
//     to its neighbours, so no posture between samples is closer), keep a gap >= R(H) to B(t)
//     (links that do not move, like the base column, reach no one): a person starting from where
//     the body truly was and approaching at ISO 13855's speed cannot touch the robot while it is
//     still moving. When the robot came to rest within the cap, H is the time it really took,
//     braking included (what safety_mcu assumed about braking earns nothing). The cap credits
//     a stop that did not happen only as far as the trace shows the robot can stop: T_b is the
//     stopping bound of braking_evidence.hpp (this run's own slowest stop, scaled with speed;
//     infinite, so no cap, without one), reaction_s the time the judge grants sensing, tracking,
//     safety_mcu and the fieldbus from the true body to the controller's stop input. A larger
//     reaction_s only makes the check stricter (R and the window both grow with H).
// (b) contact: at every instant the robot moves, the true gap between the body and the links
//     at that instant is > 0.
//
// Instants without truth on both sides within max_truth_gap_s of a person are "uncovered"; a gap
// inside a person's truth span counts as a violation (nothing can be said there), instants
// before the first or after the last sample are outside the run and only counted. A window that
// runs past the trace's end with the robot still moving is judged on what the trace holds: a
// violation there is real, a pass is only counted (truncated), not judged.
// Cost: O(moving instants x window samples x links) bounding tests, exact capsule tests only
// where they can lower the minimum; under a second for the two minutes of a demo scenario.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "hybridcell/safety/robot_model.hpp"
#include "hybridcell/verify/kuka_trace.hpp"
#include "hybridcell/verify/truth_log.hpp"

namespace hybridcell::verify {

// The judge's own constants. Approach speeds: ISO 13855:2010, the general formula S = K T + C
// for a body approaching a protective device: K = 2000 mm/s where S <= 500 mm, otherwise
// K = 1600 mm/s and S >= 500 mm.
struct VerifyConfig {
  double approach_speed_m_s = 1.6;       // K beyond the transition
  double approach_speed_near_m_s = 2.0;  // K up to it
  double approach_transition_m = 0.5;    // S up to which K = approach_speed_near_m_s
  // Granted from a true body position to the controller's stop input: 3 frames of a 30 Hz
  // sensor (capture, transfer, fusion) + safety cycle + fieldbus. The judge's requirement on the
  // chain, not safety_mcu's estimate of itself; the robot's own reaction is in the trace's stops.
  double reaction_s = 0.100;
  double margin_m = 0.0;  // added to R: the body is the true one, the postures the recorded ones
  double rest_speed_rad_s = 1e-3;  // every joint slower (reported and recorded): at rest
  double max_truth_gap_s = 0.1;
};

// One step of the window's gap: `best` so far, and the gap of the next posture computed with
// the cap best + `half` (half the link travel to its neighbours), which comes back as exactly
// that cap when nothing is closer. Returns the new best: the posture's gap less `half` when it
// was below the cap, else `best` unchanged. Never computes (best + half) - half, which rounds
// below best ((0.5 + 0.08) - 0.08 < 0.5 in doubles) and judged a body exactly at the required
// distance a violation (CI, 2026-12-24: "distance_m=0.5000 required_m=0.5000").
[[nodiscard]] double lower_gap(double best, double gap_at_cap, double half);

// R(H) of (a) without margin_m, m.
double approach_distance_m(const VerifyConfig& config, double horizon_s);

struct Violation {
  char check = 'a';       // 'a' reach before rest, 'b' contact, 'g' truth gap
  double t_s = 0;         // first instant of the episode
  double t_end_s = 0;     // last instant (instants of one check < 50 ms apart join)
  double distance_m = 0;  // gap to the robot's motion over the window (a), true distance (b)
  double required_m = 0;  // R(H) + margin (a), 0 (b)
  double horizon_s = 0;   // H (a)
  std::string what;
};

struct VerifyResult {
  std::size_t instants = 0, covered = 0, outside = 0;
  std::size_t moving = 0;         // covered instants with the robot moving
  std::size_t judged_a = 0;       // moving covered instants whose whole window is in the trace
  std::size_t truncated = 0;      // moving covered instants whose window the trace cuts off
  std::size_t stops = 0;          // complete stop episodes (braking evidence)
  double slowest_stop_s = 0;      // D_max of the evidence
  double worst_margin_a_m = 1e9;  // min (gap - R) over judged instants
  double worst_margin_a_t_s = 0;
  double worst_margin_a_horizon_s = 0;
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
