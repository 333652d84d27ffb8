#include "hybridcell/motion/plan_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace hybridcell::motion {

double modelled_progress(double progress_s, double path_rate, double dt_s, double limit_s) {
  const double rate = std::isfinite(path_rate) ? std::max(0.0, path_rate) : 0.0;
  const double dt = std::isfinite(dt_s) ? std::max(0.0, dt_s) : 0.0;
  const double advanced = std::min(limit_s, progress_s + rate * dt);
  return std::max(progress_s, advanced);
}

void PlanTracker::reset(const TimedPath* path) {
  path_ = path;
  progress_ = 0;
  rate_ = 1.0;
  raw_rate_ = 0.0;
  distance_ = 0;
  count_ = head_ = 0;
}

void PlanTracker::update(const JointArray& q, std::uint64_t now_us) {
  if (path_ == nullptr || path_->empty()) return;
  progress_ = progress_from_q(*path_, q, progress_, 0.05, 0.5, &distance_);
  // At rest on the final posture: the tie rule would keep progress a few ms short of the end.
  double to_end = 0;
  for (std::size_t j = 0; j < path_->joint_count; ++j) {
    to_end = std::max(to_end, std::abs(q[j] - path_->q.back()[j]));
  }
  if (to_end < 1e-4 && progress_ > path_->duration_s() - 0.2) progress_ = path_->duration_s();
  // Newest sample at least 20 ms older than this one gives the rate.
  for (std::size_t k = 0; k < count_; ++k) {
    const Sample& s = history_[(head_ + history_.size() - 1 - k) % history_.size()];
    if (now_us > s.t_us && now_us - s.t_us >= 20'000) {
      const double r = (progress_ - s.progress) / (static_cast<double>(now_us - s.t_us) * 1e-6);
      rate_ = std::clamp(std::isfinite(r) ? r : 1.0, 0.1, 1.0);
      raw_rate_ = std::clamp(std::isfinite(r) ? r : 1.0, 0.0, 1.0);
      break;
    }
  }
  history_[head_] = {now_us, progress_};
  head_ = (head_ + 1) % history_.size();
  count_ = std::min(count_ + 1, history_.size());
}

bool PlanTracker::done() const {
  return path_ != nullptr && progress_ >= path_->duration_s() - 1e-9;
}

bool PlanTracker::window(std::uint64_t now_us, std::uint32_t plan_id,
                         protocol::RobotPlan* out) const {
  if (path_ == nullptr || path_->empty()) {
    *out = protocol::RobotPlan{};
    out->plan_id = plan_id;
    out->start_time_us = now_us;
    return false;
  }
  double ahead = 0;
  if (count_ > 0) {
    const Sample& last = history_[(head_ + history_.size() - 1) % history_.size()];
    if (now_us > last.t_us) ahead = std::min(0.1, static_cast<double>(now_us - last.t_us) * 1e-6);
  }
  PlanWindowConfig c = config_;
  c.path_rate = c.ramp_per_s > 0 ? raw_rate_ : rate_;
  // The window starts `ahead` after the last sample: where the rate model has the robot then,
  // at the rate it has reached by then.
  const double advanced = window_path_advance(c, ahead);
  if (c.ramp_per_s > 0) c.path_rate = std::min(c.rate_target, c.path_rate + c.ramp_per_s * ahead);
  return robot_plan_window(*path_, progress_ + advanced, now_us, plan_id, c, out);
}

}  // namespace hybridcell::motion
