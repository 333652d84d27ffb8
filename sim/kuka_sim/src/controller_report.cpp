// What ControllerModel reports, and the behaviour faults that change it (controller_model.hpp).
#include "hybridcell/sim/controller_model.hpp"

namespace hybridcell::sim {

using safety::StopState;

void ControllerModel::set_behaviour_fault(BehaviourFault fault, double now_s, double duration_s) {
  fault_ = fault;
  fault_ends_ = fault != BehaviourFault::kNone && duration_s > 0.0;
  fault_until_s_ = fault_ends_ ? now_s + duration_s : 0.0;
  // kFreezeState reports the state of this instant, whatever it was when set.
  frozen_q_ = q_;
  frozen_qd_ = qd_;
}

hw::ControllerReport ControllerModel::report() const {
  hw::ControllerReport r = true_report();
  if (fault_ == BehaviourFault::kQdZero) r.robot.qd.fill(0.0);
  if (fault_ == BehaviourFault::kFreezeState) {
    r.robot.q = frozen_q_;
    r.robot.qd = frozen_qd_;
  }
  return r;
}

hw::ControllerReport ControllerModel::true_report() const {
  hw::ControllerReport r;
  r.robot.joint_count = static_cast<std::uint8_t>(robot_.joint_count);
  r.robot.q = q_;
  r.robot.qd = qd_;
  r.robot.mode = config_.mode;
  r.robot.program = !drives_on_   ? safety::ProgramState::kStopped
                    : job_active_ ? (stop_ == StopState::kNone ? safety::ProgramState::kRunning
                                                               : safety::ProgramState::kStopped)
                                  : safety::ProgramState::kIdle;
  r.robot.stop = stop_;
  r.robot.controller_heartbeat = heartbeat_;
  r.robot.override_pct = have_command_ ? cmd_.override_pct : 0;
  r.command_echo = command_echo_;
  r.flags = static_cast<std::uint16_t>((drives_on_ ? hw::kFlagDrivesOn : 0) |
                                       (watchdog_tripped_ ? hw::kFlagWatchdogTripped : 0) |
                                       (bad_command_ ? hw::kFlagCommandCrcError : 0));
  return r;
}

hw::MotionStatus ControllerModel::job_status() const {
  hw::MotionStatus s = last_status_;
  if (job_active_) {
    s.job_id = job_.id;
    s.state = hw::JobState::kRunning;
  }
  s.joint_count = static_cast<std::uint8_t>(robot_.joint_count);
  s.q = q_;
  s.gripper_closed = gripper_closed_;
  return s;
}

std::deque<hw::MotionStatus> ControllerModel::take_events() {
  std::deque<hw::MotionStatus> out;
  out.swap(events_);
  return out;
}

}  // namespace hybridcell::sim
