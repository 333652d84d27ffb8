// The calibration's check on a running cell: detects a sensor that was knocked (moved or turned
// after calibration) from the residuals between sensors, and names it.
//
// Over a sliding window of frames, every sensor pair's joint matches (joint_matches.hpp, bodies
// paired through the calibration) give cell-frame residuals T_a·p_a − T_b·p_b; their per-axis
// median is the pair's *offset*: a few mm to 2 cm for a calibrated pair (the joint noise averages
// out, a calibration error does not), the displacement of the view for a knocked one. A sensor's
// score is the median of the offsets of its pairs, so one knocked sensor raises the score of
// every other sensor through one pair only, and its own through all. It is reported knocked when
// its score exceeds `knock_m` and twice the median score of the others at `confirm`
// consecutive evaluations. Naming the sensor takes three sensors with shared views; with two,
// both are reported (the residual cannot tell which one moved).
//
// Time is an argument (µs, the frames' common time base). Allocates (frame windows, matches);
// runs beside the tracker at a few Hz, not inside its cycle. Cost per evaluation
// O(pairs × frames in the window × joints).
#pragma once

#include <cstdint>
#include <deque>
#include <vector>

#include "hybridcell/tracking/calibration.hpp"
#include "hybridcell/tracking/joint_matches.hpp"

namespace hybridcell::tracking {

struct MonitorConfig {
  double window_s = 3.0;          // residuals over the frames captured in the last window
  double knock_m = 0.05;          // score above which a sensor counts as moved
  double ratio = 2.0;             // ... and above this multiple of the others' median score
  int confirm = 2;                // consecutive evaluations before it is reported
  std::size_t min_matches = 100;  // a pair with fewer matches in the window is not scored
  MatchConfig match;
};

struct SensorCheck {
  std::uint16_t sensor_id = 0;
  double score_m = 0;  // median offset of its scored pairs (0 with none)
  int scored_pairs = 0;
  int suspect_for = 0;   // consecutive evaluations above the thresholds
  bool knocked = false;  // reported (stays set until reset())
};

class CalibrationMonitor {
 public:
  CalibrationMonitor(Calibration calibration, const MonitorConfig& config);

  // Frames of sensors not in the calibration are ignored; any arrival order.
  void add_frame(const hw::SkeletonFrame& frame);
  // Scores the window ending at `now_us` and returns every sensor's state, in calibration order.
  const std::vector<SensorCheck>& evaluate(std::uint64_t now_us);
  const std::vector<SensorCheck>& sensors() const { return checks_; }
  void reset();  // after recalibration: clears every report

 private:
  Calibration calibration_;
  MonitorConfig config_;
  std::vector<std::deque<hw::SkeletonFrame>> window_;  // per sensor, by capture time
  std::vector<SensorCheck> checks_;
  std::vector<JointMatch> scratch_;
};

}  // namespace hybridcell::tracking
