// The extrinsic calibration and its check scored in simulation (bench_tracking and the tests,
// target hc_tracking_eval): a person walking through a ring of virtual Kinects, a start
// calibration off by a given error on every sensor but the reference, and the recovered poses
// compared with the simulator's true ones. Allocates; not for a cyclic path.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "hybridcell/humans/scene.hpp"
#include "hybridcell/tracking/calibration.hpp"
#include "hybridcell/tracking/calibration_monitor.hpp"

namespace hybridcell::tracking {

// `sensors` virtual Kinects on the benchmark's 3 m ring at 2.2 m and one person: `walker`
// (CMU 01_01) walking along x through the centre, path squeezed to 2.3 m.
humans::Scene walking_scene(int sensors, std::uint64_t seed,
                            const std::shared_ptr<const humans::KinectClip>& walker);

// The scene's true poses; every sensor but `reference_id` moved by exactly `error_m` in a
// random direction and turned by exactly `error_rad` about a random axis (seeded).
Calibration perturbed_calibration(const humans::Scene& scene, std::uint16_t reference_id,
                                  double error_m, double error_rad, std::uint64_t seed);

struct CalibrationErrors {
  double max_m = 0;    // largest position error over the sensors
  double max_rad = 0;  // largest rotation error over the sensors
};
CalibrationErrors calibration_errors(const Calibration& estimate, const humans::Scene& scene);

struct KnockRun {
  std::uint16_t knocked_id = 2;
  double knock_s = 10;  // the sensor moves at this simulation time ...
  double turn_rad = 0;  // ... turning by this much about its own y axis (its pan), applied
                        // to its frames from then on (a shift is the scene's kShifted fault)
  double seconds = 30;
  double evaluate_every_s = 0.5;
};

struct KnockResult {
  double detect_s = -1;          // knock to the report of the knocked sensor; -1: never reported
  int false_alarms = 0;          // reports before the knock, or of any other sensor
  double clean_score_max_m = 0;  // highest sensor score before the knock
};

// Feeds the scene's deliveries in arrival order to a CalibrationMonitor on `calibration`,
// evaluating every `evaluate_every_s` of arrival time.
KnockResult run_knock_check(humans::Scene& scene, const Calibration& calibration,
                            const KnockRun& run, const MonitorConfig& config);

// Every delivery's frame, in arrival order.
std::vector<hw::SkeletonFrame> frames_of(const std::vector<humans::Delivery>& deliveries);

}  // namespace hybridcell::tracking
