#include "hybridcell/world/reactive_worker.hpp"

#include <algorithm>

namespace hybridcell::world {

ReactiveWorker::ReactiveWorker(const Eigen::Vector2d& start, double heading_rad, double now_s, double stature_m,
                               double walk_speed_mps)
    : stature_m_(stature_m), speed_(walk_speed_mps) {
  humans::Action idle;
  idle.kind = humans::ActionKind::kIdle;
  idle.target = Eigen::Vector3d(start.x(), start.y(), 0);
  idle.duration_s = 0.1;
  steps_.push_back(humans::plan_step(idle, nullptr, start, heading_rad, now_s, speed_));
}

std::vector<ScheduledAction> ReactiveWorker::append(const std::vector<humans::Action>& actions, double now_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<ScheduledAction> out;
  const humans::BodyStep& last = steps_.back();
  double t = std::max(now_s, last.start_s + last.action.duration_s);
  Eigen::Vector2d at = last.to;
  double heading = last.heading;
  for (std::size_t i = 0; i < actions.size(); ++i) {
    const humans::Action* next = i + 1 < actions.size() ? &actions[i + 1] : nullptr;
    const humans::BodyStep s = humans::plan_step(actions[i], next, at, heading, t, speed_);
    out.push_back({s.action, s.start_s, s.start_s + s.action.duration_s});
    at = s.to;
    heading = s.heading;
    t += s.action.duration_s;
    steps_.push_back(s);
  }
  // Old steps are never needed again once a later one has started long ago.
  while (steps_.size() > 64) steps_.erase(steps_.begin());
  return out;
}

humans::Pose ReactiveWorker::pose_at(double t_s) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::size_t k = 0;
  while (k + 1 < steps_.size() && steps_[k + 1].start_s <= t_s) ++k;
  return humans::body_pose(steps_[k], t_s, stature_m_);
}

double ReactiveWorker::busy_until() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return steps_.back().start_s + steps_.back().action.duration_s;
}

Eigen::Vector2d ReactiveWorker::root_at_end() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return steps_.back().to;
}

}  // namespace hybridcell::world
