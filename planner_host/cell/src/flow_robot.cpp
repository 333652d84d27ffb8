// CellFlow, the robot's track: one pick-and-place at a time, from CP2 into the assembly, and a
// failed job's alarm and retry.
#include <cmath>

#include "flow_state.hpp"

namespace hybridcell::cell {

void CellFlow::Impl::dispatch_robot(std::vector<Decision>& out, std::vector<RobotRequest>* requests,
                                    double t) {
  if (robot_part >= 0 || cp2_part < 0 || cp2_requested || finish_part >= 0 ||
      robot_failed_part >= 0)
    return;
  RobotRequest r;
  r.part = name(cp2_part);
  r.pick = cp2_pose;
  r.place = info(cp2_part).target;
  const auto& path = info(cp2_part).insertion_path_m;
  if (path.size() >= 2) {
    const auto& a = path[path.size() - 2];
    const auto& b = path.back();
    const double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (n > 1e-9) r.insertion_direction = {d[0] / n, d[1] / n, d[2] / n};
  }
  for (int p : order) r.assembled.push_back(name(p));
  robot_part = cp2_part;
  cp2_requested = true;
  emit(out, t, "robot_request", cp2_part,
       "Robot: pick " + name(cp2_part) + " at control point 2 and assemble it");
  if (requests != nullptr) requests->push_back(std::move(r));
}

void CellFlow::Impl::mark_assembled(int p, std::vector<Decision>& out, double t) {
  assembled |= bit(p);
  committed |= bit(p);
  order.push_back(p);
  emit(out, t, "assembled", p,
       name(p) + " is in the assembly (" + std::to_string(order.size()) + " parts)");
  if (!info(p).finishing.empty()) {
    finish_part = p;
    finish_index = 0;
  }
}

void CellFlow::Impl::on_robot(const CellInput& in, std::vector<Decision>& out,
                              std::vector<RobotRequest>* requests) {
  const int p = plan.index_of(in.part);
  if (p < 0 || p != robot_part) {
    emit(out, in.t_s, "ignored", -1,
         std::string("robot reported ") + to_string(in.kind) + " for " + in.part +
             " while its job is " + (robot_part >= 0 ? name(robot_part) : "none"));
    return;
  }
  if (in.kind == InputKind::kRobotPicked) {
    if (cp2_part == p) cp2_part = -1;
    emit(out, in.t_s, "robot_picked", p, "Robot holds " + name(p) + "; control point 2 is free");
    return;
  }
  if (in.kind == InputKind::kRobotFailed) {
    ++stats.robot_failures;
    robot_part = -1;
    robot_failed_part = p;
    robot_failed_since = in.t_s;
    robot_alarm_id = "robot-failed-" + std::to_string(++alarm_count);
    robot_alarm_text =
        "ROBOT could not assemble " + name(p) + ": " + in.detail + ". Operator: check the cell.";
    emit(out, in.t_s, "robot_failed", p, robot_alarm_text);
    return;
  }
  robot_part = -1;
  if (cp2_part == p) cp2_part = -1;
  mark_assembled(p, out, in.t_s);
  if (human == Human::kAwaitRobot && finish_part == p) {
    human = Human::kFinish;
    step_since = in.t_s;
  }
  dispatch_robot(out, requests, in.t_s);
  if (complete()) {
    human = Human::kDone;
    emit(out, in.t_s, "complete", -1,
         "Assembly complete: " + std::to_string(order.size()) + " parts");
  }
}

void CellFlow::Impl::retry_robot(std::vector<Decision>& out, std::vector<RobotRequest>* requests,
                                 double t) {
  const int p = robot_failed_part;
  robot_failed_part = -1;
  robot_alarm_id.clear();
  emit(out, t, "robot_retry", p, "Robot retries " + name(p));
  cp2_part = p;
  cp2_requested = false;
  dispatch_robot(out, requests, t);
}

}  // namespace hybridcell::cell
