// What kuka_sim's trace itself shows about the robot's motion and its stops: the judge's only
// source for how long the robot takes to stop (never safety_mcu's stopping model).
//
// Motion: a sample is moving when some reported |qd| or the recorded change of q to the next
// sample (over its time step, less the trace's print resolution) exceeds the rest speed, so a
// controller that reports qd = 0 while its joints move is still moving. At rest otherwise.
// A link moves at a sample when a joint that carries it does (the base column never does).
// Rest, for the windows and the episodes, is a sustained one: the robot stays at rest for at
// least min_rest_s (or until the trace ends), so a joint reversing or a waypoint passed through
// for a cycle or two does not end a window.
//
// Stop episodes: a run of samples, starting at a moving sample where the controller was asked to
// stop (requested != 0 or its stop state is not none) after a sample that was not, and ending at
// the first sample of a sustained rest, the request held throughout. Duration D_e = t_rest -
// t_start: the controller's reaction and its braking, as recorded. An episode whose request is
// withdrawn before rest, or that the trace cuts off, is no evidence. Speed fraction sigma = max_j
// |speed_j| / max_speed_j (the robot description's rated speeds).
//
// Stopping bound T_b(sigma) = D_max * max(1, sigma / sigma_top), D_max the longest episode and
// sigma_top the highest speed fraction an episode started from. It bounds the stopping time of
// any request at speed sigma, for this run's robot, when the stopping time D(sigma) does not
// shrink with speed and grows at most in proportion to it (D(sigma)/sigma non-increasing: e.g.
// a reaction delay plus a deceleration that does not weaken with speed):
//   sigma <= sigma_top: D(sigma) <= D(sigma_top) <= D_max;
//   sigma >  sigma_top: D(sigma) <= sigma D(sigma_top) / sigma_top <= sigma D_max / sigma_top.
// Without a complete episode T_b is infinite (the robot showed no stop; it gets no credit).
// Allocates (vectors sized to the trace); O(trace x joints).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "hybridcell/safety/robot_model.hpp"
#include "hybridcell/verify/kuka_trace.hpp"

namespace hybridcell::verify {

// Resolution of kuka_sim's q (%.6f) plus rounding: displacements below it are not motion.
inline constexpr double kTraceQResolutionRad = 2e-6;

struct TraceMotion {
  std::vector<bool> moving;          // per sample
  std::vector<double> speed_frac;    // per sample: sigma, 0..(> 1 when over the rated speed)
  std::vector<std::size_t> rest_at;  // per sample: index of the first sample at rest at or after
                                     // it; samples.size() when the trace ends first
  std::vector<double> travel_m;      // per pair (i, i+1): bound on any link point's travel,
                                     // max_k sum_j lever_m[j][k] |q_{i+1,j} - q_{i,j}|
  std::vector<std::uint32_t> moving_links;  // per sample: bit k set when capsule k moves
};

struct StopEpisode {
  double t_start_s = 0;   // first sample with the request, robot moving
  double t_rest_s = 0;    // first sample at rest after it
  double speed_frac = 0;  // sigma at t_start
};

struct BrakingEvidence {
  std::vector<StopEpisode> episodes;  // complete ones, in trace order
  double slowest_stop_s = 0;          // D_max (0 without episodes)
  double top_speed_frac = 0;          // sigma_top
  bool any() const { return !episodes.empty(); }
  // T_b(sigma) above, s; infinity without episodes.
  double stopping_bound_s(double speed_frac) const;
};

inline constexpr double kDefaultMinRestS = 0.1;  // 25 cycles of a 250 Hz controller

TraceMotion trace_motion(const safety::RobotModel& robot, const KukaTrace& trace,
                         double rest_speed_rad_s, double min_rest_s = kDefaultMinRestS);
BrakingEvidence braking_evidence(const KukaTrace& trace, const TraceMotion& motion);

}  // namespace hybridcell::verify
