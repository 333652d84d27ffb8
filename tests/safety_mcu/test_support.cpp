#include "test_support.hpp"

#include <stdexcept>

namespace hybridcell::safety::testing {

RobotModel load_shipped_robot(const char* file) {
  RobotModel m;
  std::string error;
  if (!load_robot_model(std::string(HC_SOURCE_DIR) + "/config/robots/" + file, &m, &error)) {
    throw std::runtime_error(error);
  }
  return m;
}

protocol::HumanSpheres human_at(double x, double y, std::uint64_t capture_us, int count, float r) {
  protocol::HumanSpheres msg;
  msg.capture_time_us = capture_us;
  msg.human_count = 1;
  protocol::Human& h = msg.humans[0];
  h.id = 7;
  h.state = protocol::TrackingState::kTracked;
  h.sphere_count = static_cast<std::uint8_t>(count);
  for (int i = 0; i < count; ++i) {
    h.spheres[i] = protocol::Sphere{static_cast<float>(x), static_cast<float>(y),
                                    0.2F + 0.07F * static_cast<float>(i), r, 255};
  }
  return msg;
}

RobotState state_at(const RobotModel& m, const JointVector& q) {
  RobotState s;
  s.joint_count = static_cast<std::uint8_t>(m.joint_count);
  s.q = q;
  s.mode = ControllerMode::kAut;
  s.program = ProgramState::kRunning;
  return s;
}

hw::LinkStatus FakeRobotLink::configure() {
  state_ = hw::LinkState::kInactive;
  return hw::LinkStatus::kOk;
}
hw::LinkStatus FakeRobotLink::activate() {
  state_ = hw::LinkState::kActive;
  return hw::LinkStatus::kOk;
}
hw::LinkStatus FakeRobotLink::deactivate() {
  state_ = hw::LinkState::kInactive;
  return hw::LinkStatus::kOk;
}
hw::LinkStatus FakeRobotLink::finalize() {
  state_ = hw::LinkState::kFinalized;
  return hw::LinkStatus::kOk;
}
hw::LinkStatus FakeRobotLink::read(std::uint64_t /*now_us*/, RobotState* s) {
  if (state_ != hw::LinkState::kActive) return hw::LinkStatus::kWrongState;
  ++counters_.reads;
  if (during_read) during_read();
  if (fail_reads_with != hw::LinkStatus::kOk) return fail_reads_with;
  *s = robot;
  s->command_echo = last_command.heartbeat;  // a controller that takes every command
  return hw::LinkStatus::kOk;
}
hw::LinkStatus FakeRobotLink::write(std::uint64_t /*now_us*/, const StopCommand& cmd) {
  if (state_ != hw::LinkState::kActive) return hw::LinkStatus::kWrongState;
  ++counters_.writes;
  if (fail_writes_with != hw::LinkStatus::kOk) return fail_writes_with;
  last_command = cmd;
  return hw::LinkStatus::kOk;
}

}  // namespace hybridcell::safety::testing
