// A worker who is told what to do as the cell goes on: a sim/humans Performer whose actions are
// appended while it runs (walk, pick, place, reach, idle), each starting when the previous one
// ends or now, whichever is later, with the procedural body of worker_body.hpp. Between
// actions the worker stands still in the last pose, so the joints move continuously.
//
// Times are the caller's clock (sim_world: CLOCK_MONOTONIC seconds). Thread-safe: pose_at() is
// called by the sensor loop while the worker's mind appends. Allocates in append() only.
#pragma once

#include <mutex>
#include <vector>

#include "hybridcell/humans/performer.hpp"
#include "hybridcell/humans/worker_body.hpp"

namespace hybridcell::world {

struct ScheduledAction {
  humans::Action action;
  double start_s = 0;
  double end_s = 0;
};

class ReactiveWorker final : public humans::Performer {
 public:
  ReactiveWorker(const Eigen::Vector2d& start, double heading_rad, double now_s, double stature_m = 1.75,
                 double walk_speed_mps = 1.2);

  // Appends the actions (walks plan their stand points against the action after them) and
  // returns when each starts and ends.
  std::vector<ScheduledAction> append(const std::vector<humans::Action>& actions, double now_s);

  humans::Pose pose_at(double t_s) const override;
  [[nodiscard]] double busy_until() const;       // end of the last appended action
  [[nodiscard]] Eigen::Vector2d root_at_end() const;  // where the worker stands after it

 private:
  mutable std::mutex mutex_;
  std::vector<humans::BodyStep> steps_;  // in time order; the first is an idle at the start
  double stature_m_;
  double speed_;
};

}  // namespace hybridcell::world
