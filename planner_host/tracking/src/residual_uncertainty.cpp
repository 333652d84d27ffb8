#include "hybridcell/tracking/residual_uncertainty.hpp"

#include <algorithm>

namespace hybridcell::tracking {

ResidualUncertainty::ResidualUncertainty(const UncertaintyConfig& config)
    : config_(config),
      window_(static_cast<std::size_t>(
          std::clamp(config.window_frames, 1, static_cast<int>(kMaxWindowFrames)))) {}

void ResidualUncertainty::add(std::size_t slot, const Eigen::Vector3d& residual_m) {
  FrameSum& f = sensors_[slot].open;
  f.sum += residual_m;
  ++f.n;
}

void ResidualUncertainty::end_frame(std::size_t slot, double t_s) {
  Sensor& s = sensors_[slot];
  FrameSum& oldest = s.ring[s.next];
  s.total.sum += s.open.sum - oldest.sum;
  s.total.n += s.open.n - oldest.n;
  oldest = s.open;
  s.open = FrameSum{};
  s.next = (s.next + 1) % window_;
  if (s.next == 0) {
    // Summed afresh once a lap, so the running total's rounding cannot build up over a day.
    s.total = FrameSum{};
    for (std::size_t i = 0; i < window_; ++i) {
      s.total.sum += s.ring[i].sum;
      s.total.n += s.ring[i].n;
    }
  }
  s.last_s = std::max(s.last_s, t_s);
  newest_s_ = std::max(newest_s_, t_s);
  s.samples = s.total.n;
  s.bias = s.total.n > 0 ? Eigen::Vector3d(s.total.sum / s.total.n) : Eigen::Vector3d::Zero();
}

double ResidualUncertainty::estimate_m() const {
  std::array<std::size_t, kMaxResidualSensors> live{};
  std::size_t n = 0;
  for (std::size_t i = 0; i < kMaxResidualSensors; ++i) {
    const Sensor& s = sensors_[i];
    if (s.samples >= config_.min_samples && s.last_s >= newest_s_ - config_.window_s) live[n++] = i;
  }
  if (n < 2) return 0;
  // Per axis, the live sensors' biases sorted once; a sensor's consensus is the median of the
  // sorted list without its own entry (rank), the mean of the middle two for an even count.
  std::array<Eigen::Vector3d, kMaxResidualSensors> consensus{};
  std::array<double, kMaxResidualSensors> sorted{};
  std::array<std::size_t, kMaxResidualSensors> order{};
  for (int axis = 0; axis < 3; ++axis) {
    for (std::size_t a = 0; a < n; ++a) order[a] = a;
    const auto value = [&](std::size_t a) { return sensors_[live[a]].bias[axis]; };
    std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n),
              [&](std::size_t x, std::size_t y) { return value(x) < value(y); });
    for (std::size_t k = 0; k < n; ++k) sorted[k] = value(order[k]);
    const std::size_t m = n - 1;  // the others
    for (std::size_t rank = 0; rank < n; ++rank) {
      const auto other = [&](std::size_t k) { return sorted[k < rank ? k : k + 1]; };
      consensus[order[rank]][axis] =
          m % 2 == 1 ? other(m / 2) : 0.5 * (other(m / 2 - 1) + other(m / 2));
    }
  }
  double worst = 0;
  for (std::size_t a = 0; a < n; ++a) {
    worst = std::max(worst, (sensors_[live[a]].bias - consensus[a]).norm());
  }
  return worst;
}

}  // namespace hybridcell::tracking
