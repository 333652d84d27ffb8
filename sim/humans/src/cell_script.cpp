#include "hybridcell/humans/cell_script.hpp"

#include <algorithm>
#include <cmath>

namespace hybridcell::humans {

std::vector<Action> assembly_cycle(const CellLayout& l) {
  const auto floor = [](const Eigen::Vector3d& p) { return Eigen::Vector3d(p.x(), p.y(), 0); };
  return {
      {ActionKind::kWalk, floor(l.bin_m), 0},         {ActionKind::kPick, l.bin_m, 1.6},
      {ActionKind::kWalk, floor(l.table_m), 0},       {ActionKind::kPlace, l.table_m, 1.4},
      {ActionKind::kWalk, floor(l.robot_area_m), 0},  {ActionKind::kReach, l.robot_area_m, 1.8},
      {ActionKind::kWalk, {l.start_m.x(), l.start_m.y(), 0}, 0},
      {ActionKind::kIdle, {l.start_m.x(), l.start_m.y(), 0}, 1.0},
  };
}

ScriptedWorker::ScriptedWorker(std::vector<Action> actions, const Eigen::Vector2d& start,
                               double stature_m, double walk_speed_mps)
    : h_(stature_m), speed_(walk_speed_mps) {
  Eigen::Vector2d at = start;
  double heading = 0;
  double t = 0;
  for (std::size_t i = 0; i < actions.size(); ++i) {
    const Action* next = i + 1 < actions.size() ? &actions[i + 1] : nullptr;
    const BodyStep s = plan_step(actions[i], next, at, heading, t, speed_);
    heading = s.heading;
    at = s.to;
    t += s.action.duration_s;
    steps_.push_back(s);
  }
  // The loop turns from the last step's heading into the first one's.
  if (!steps_.empty()) steps_.front().prev_heading = steps_.back().heading;
  cycle_s_ = std::max(t, 1e-3);
}

Pose ScriptedWorker::pose_at(double t_s) const {
  double tc = std::fmod(t_s, cycle_s_);
  if (tc < 0) tc += cycle_s_;
  std::size_t k = 0;
  while (k + 1 < steps_.size() && steps_[k + 1].start_s <= tc) ++k;
  return body_pose(steps_[k], tc, h_);
}

}  // namespace hybridcell::humans
