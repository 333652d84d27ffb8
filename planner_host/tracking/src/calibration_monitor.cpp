#include "hybridcell/tracking/calibration_monitor.hpp"

#include <algorithm>
#include <array>

namespace hybridcell::tracking {
namespace {

double median_of(std::vector<double>* v) {
  if (v->empty()) return 0;
  const auto mid = v->begin() + static_cast<std::ptrdiff_t>(v->size() / 2);
  std::nth_element(v->begin(), mid, v->end());
  return *mid;
}

}  // namespace

CalibrationMonitor::CalibrationMonitor(Calibration calibration, const MonitorConfig& config)
    : calibration_(std::move(calibration)), config_(config) {
  window_.resize(calibration_.sensors.size());
  reset();
}

void CalibrationMonitor::reset() {
  checks_.clear();
  for (const SensorPose& s : calibration_.sensors) checks_.push_back({s.sensor_id, 0, 0, 0, false});
}

void CalibrationMonitor::add_frame(const hw::SkeletonFrame& frame) {
  for (std::size_t i = 0; i < calibration_.sensors.size(); ++i) {
    if (calibration_.sensors[i].sensor_id != frame.sensor_id) continue;
    std::deque<hw::SkeletonFrame>& w = window_[i];
    // Frames of one sensor arrive in capture order almost always; insert in place otherwise.
    auto at = w.end();
    while (at != w.begin() && std::prev(at)->capture_time_us > frame.capture_time_us) --at;
    w.insert(at, frame);
  }
}

const std::vector<SensorCheck>& CalibrationMonitor::evaluate(std::uint64_t now_us) {
  const auto window_us = static_cast<std::uint64_t>(config_.window_s * 1e6);
  const std::uint64_t from_us = now_us > window_us ? now_us - window_us : 0;
  std::vector<std::vector<hw::SkeletonFrame>> frames(window_.size());
  for (std::size_t i = 0; i < window_.size(); ++i) {
    while (!window_[i].empty() && window_[i].front().capture_time_us < from_us)
      window_[i].pop_front();
    frames[i].assign(window_[i].begin(), window_[i].end());
  }
  std::vector<std::vector<double>> offsets(window_.size());
  for (std::size_t a = 0; a < window_.size(); ++a) {
    for (std::size_t b = a + 1; b < window_.size(); ++b) {
      const Eigen::Isometry3d& ta = calibration_.sensors[a].cell_from_sensor;
      const Eigen::Isometry3d& tb = calibration_.sensors[b].cell_from_sensor;
      const Eigen::Isometry3d a_from_b = ta.inverse() * tb;
      scratch_.clear();
      (void)match_joints(frames[a], frames[b], &a_from_b, config_.match, &scratch_);
      if (scratch_.size() < config_.min_matches) continue;
      Eigen::Vector3d median;
      std::vector<double> axis(scratch_.size());
      for (int k = 0; k < 3; ++k) {
        for (std::size_t m = 0; m < scratch_.size(); ++m) {
          axis[m] = (ta * scratch_[m].in_a - tb * scratch_[m].in_b)[k];
        }
        median[k] = median_of(&axis);
      }
      offsets[a].push_back(median.norm());
      offsets[b].push_back(median.norm());
    }
  }
  for (std::size_t s = 0; s < checks_.size(); ++s) {
    checks_[s].scored_pairs = static_cast<int>(offsets[s].size());
    checks_[s].score_m = median_of(&offsets[s]);
  }
  for (SensorCheck& c : checks_) {
    std::vector<double> others;
    for (const SensorCheck& o : checks_) {
      if (&o != &c && o.scored_pairs > 0) others.push_back(o.score_m);
    }
    // With one other scored sensor both share their only pair: nothing tells them apart.
    const bool can_tell = others.size() >= 2;
    const bool suspect = c.scored_pairs > 0 && c.score_m > config_.knock_m &&
                         (!can_tell || c.score_m > config_.ratio * median_of(&others));
    c.suspect_for = suspect ? c.suspect_for + 1 : 0;
    if (c.suspect_for >= config_.confirm) c.knocked = true;
  }
  return checks_;
}

}  // namespace hybridcell::tracking
