// Scoring the tracker against a simulated cell's ground truth (used by bench_tracking and the
// tests, target hc_tracking_eval): replays every virtual Kinect delivery in arrival order into a
// HumanTracker, and at a fixed evaluation rate compares the fused tracks with the truth.
//
// Per person: joint RMS error at the tracker's state time, the share of evaluation instants
// with the person tracked (a confirmed, not lost/implausible track within match_max_m), the
// sphere coverage (share of points sampled along the true bones that lie inside the published
// spheres) and identity switches. Timing: wall time of add_frame + snapshot + sphere model per
// delivery. Allocates; not for a cyclic path.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "hybridcell/humans/scene.hpp"
#include "hybridcell/tracking/tracking_config.hpp"

namespace hybridcell::tracking {

struct EvalConfig {
  double warmup_s = 1.0;          // no scoring before this (tracks are being confirmed)
  double period_s = 1.0 / 30.0;   // evaluation rate
  double match_max_m = 0.5;       // median joint error above which a track is not this person
  int points_per_bone = 6;        // coverage samples per bone, endpoints included
  double calibration_error_m = 0.01;   // nominal-vs-true extrinsic error handed to the tracker
  double calibration_error_rad = 0.005;
  std::uint64_t seed = 7;
};

struct PersonScore {
  double rms_m = 0;
  double max_error_m = 0;
  double tracked_share = 0;
  double coverage = 0;
  int id_switches = 0;
};

struct EvalResult {
  std::vector<PersonScore> people;
  double rms_m = 0;            // over all people, joints and tracked instants
  double tracked_share = 0;    // mean over people
  double coverage = 0;         // over all sampled bone points of tracked instants
  double frame_us_mean = 0;    // per delivery: add_frame + snapshot + spheres
  double frame_us_median = 0;
  double frame_us_p99 = 0;
  double data_age_ms = 0;      // evaluation time minus the published capture time, mean
  std::size_t deliveries = 0;
  std::size_t instants = 0;
};

Calibration nominal_calibration(const humans::Scene& scene, const EvalConfig& config);

EvalResult evaluate(humans::Scene& scene, double duration_s, const TrackerConfig& tracker,
                    const EvalConfig& config);

}  // namespace hybridcell::tracking
