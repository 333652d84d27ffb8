// The tracker's own bound on its joint error beyond the filters' sigma: the systematic part that
// no per-joint filter sees, estimated from the residuals between the sensors.
//
// Every TRACKED joint measurement of a body the tracker associated with a track (past its jump
// check) leaves a residual r = z − x̂ (cell frame, m): the sensor's measurement against the
// fused estimate of that joint at the measurement's capture time, before the measurement is
// applied, whether the χ² gate then accepts it or not (counting only accepted ones truncates a
// knocked sensor's residuals at the gate, and the estimate falls behind a knock beyond ~20 cm).
// Zero-mean noise averages out over a window; what
// stays is the sensor's bias, b_s = mean r over its last `window_frames` frames (a knocked or
// miscalibrated sensor: its whole view is displaced). The fused estimate leans toward every
// sensor by its weight, which shifts all residuals alike, so a sensor is judged against the
// others: its offset is |b_s − m_s|, m_s the per-axis median of the other sensors' biases.
// The estimate is the largest offset over the sensors with data: the worst sensor's
// displacement from the consensus, an upper bound on what a joint seen by that sensor alone
// carries (the fused joint, seen by several, carries less). A shift common to every sensor is
// invisible from skeletons; the configured floor in safety_mcu stays for that.
//
// 0 (no estimate) until at least two sensors each hold `min_samples` residuals within
// `window_s` of the newest frame. Storage: a fixed ring of frame sums per sensor slot
// (kMaxSensors x kMaxWindowFrames); no allocation, no exceptions. Cost: add() and end_frame() O(1)
// (a ring lap's re-sum amortised), estimate_m() O(sensors log sensors). Not thread-safe; time in s
// (capture times).
#pragma once

#include <array>
#include <cstddef>

#include <Eigen/Core>

namespace hybridcell::tracking {

inline constexpr std::size_t kMaxResidualSensors = 16;  // = kMaxSensors (fusion.hpp)
inline constexpr std::size_t kMaxWindowFrames = 128;

struct UncertaintyConfig {
  int window_frames = 90;  // per sensor: its last 90 frames (3 s at 30 Hz); <= kMaxWindowFrames
  int min_samples = 300;   // joint residuals a sensor needs in its window to take part
  double window_s = 3.0;   // a sensor whose newest frame is older than this takes no part
};

class ResidualUncertainty {
 public:
  explicit ResidualUncertainty(const UncertaintyConfig& config = {});

  // One residual of sensor slot `slot` (< kMaxResidualSensors) in its current frame.
  void add(std::size_t slot, const Eigen::Vector3d& residual_m);
  // Closes the slot's current frame (captured at `t_s`) into its ring and updates its bias.
  void end_frame(std::size_t slot, double t_s);
  // The bound as of the newest frame (m), 0 while there is no estimate.
  double estimate_m() const;

  // A slot's bias and residual count over its window (for tests and diagnostics).
  Eigen::Vector3d bias_m(std::size_t slot) const { return sensors_[slot].bias; }
  int samples(std::size_t slot) const { return sensors_[slot].samples; }

 private:
  struct FrameSum {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
  };
  struct Sensor {
    std::array<FrameSum, kMaxWindowFrames> ring{};
    std::size_t next = 0;  // ring slot the next frame goes to
    FrameSum open;         // the frame being filled by add()
    FrameSum total;        // over the ring
    Eigen::Vector3d bias = Eigen::Vector3d::Zero();
    int samples = 0;     // residuals in the ring
    double last_s = -1;  // capture time of its newest closed frame
  };

  UncertaintyConfig config_;
  std::size_t window_ = 0;
  std::array<Sensor, kMaxResidualSensors> sensors_{};
  double newest_s_ = 0;
};

}  // namespace hybridcell::tracking
