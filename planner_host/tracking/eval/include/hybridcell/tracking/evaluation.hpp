// Scoring the tracker against a simulated cell's ground truth (used by bench_tracking and the
// tests, target hc_tracking_eval): replays every virtual Kinect delivery in arrival order into a
// HumanTracker, and at a fixed evaluation rate compares the fused tracks with the truth.
//
// Per person: joint RMS error at the tracker's state time, the share of evaluation instants
// with the person tracked (a confirmed, not lost/implausible track within match_max_m), the
// sphere coverage (share of points sampled along the true bones that lie inside the published
// spheres) and identity switches. Timing: wall time of add_frame + snapshot + sphere model per
// delivery, and of add_frame and the publication (snapshot + spheres) separately. Allocates; not
// for a cyclic path.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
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
  // The same delivery split: add_frame alone, and snapshot + sphere model (one publication).
  double add_us_median = 0;
  double publish_us_median = 0;
  double data_age_ms = 0;      // evaluation time minus the published capture time, mean
  // The tracker's own uncertainty (FusedHumans::uncertainty_m) at the evaluation instants: its
  // median over the instants with an estimate, the share of instants with one, and over the
  // scored joints the share whose true error lies within the sigma padding (pad_sigmas x sigma,
  // capped as the sphere model caps it) plus the estimate, and within the padding alone. And
  // the 95th percentile of the true error beyond the padding: what a 95 % bound had to be.
  double uncertainty_m_median = 0;
  double uncertainty_share = 0;
  double uncertainty_cover = 0;
  double sigma_cover = 0;
  double beyond_pad_p95_m = 0;
  std::size_t deliveries = 0;
  std::size_t instants = 0;
};

// The benchmark's cell (bench_tracking): `sensors` virtual Kinects on a 3 m ring at 2.2 m, the
// walker (CMU 01_01, path squeezed to 2.3 m along x through the centre) and the boxer beside the
// walk, so the walker passes in front of him for the first sensor.
humans::Scene benchmark_scene(int sensors, std::uint64_t seed,
                              const std::shared_ptr<const humans::KinectClip>& walker,
                              const std::shared_ptr<const humans::KinectClip>& boxer);

Calibration nominal_calibration(const humans::Scene& scene, const EvalConfig& config);

EvalResult evaluate(humans::Scene& scene, double duration_s, const TrackerConfig& tracker,
                    const EvalConfig& config);

}  // namespace hybridcell::tracking
