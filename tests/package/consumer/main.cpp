// A user's program built against the installed package: one authenticated protocol frame
// encoded and decoded, one stop command through the Modbus command block and back, and a robot
// model loaded and posed by the safety core. Exit 0 when all three agree with what went in.
// Usage: hybridcell_consumer ROBOT_FILE
#include <array>
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <variant>

#include "hybridcell/hw/fieldbus_map.hpp"
#include "hybridcell/protocol/frame.hpp"
#include "hybridcell/safety/kinematics.hpp"
#include "hybridcell/safety/robot_model.hpp"

namespace {

namespace protocol = hybridcell::protocol;
namespace safety = hybridcell::safety;
namespace modbus_map = hybridcell::hw::modbus_map;

bool frame_round_trip() {
  protocol::Key key;
  key.present = true;
  key.bytes.fill(0x5a);
  protocol::FrameHeader header;
  header.source_id = 1;
  header.destination_id = 2;
  header.connection_id = 42;
  header.sequence = 1;
  header.timestamp_us = 1000;
  protocol::Heartbeat beat;
  beat.counter = 7;
  std::array<std::uint8_t, protocol::kMaxFrameSize> buffer{};
  std::size_t written = 0;
  if (protocol::encode(header, beat, key, buffer, &written) != protocol::DecodeStatus::kOk) {
    std::puts("consumer: encode failed");
    return false;
  }
  protocol::Frame frame;
  const protocol::DecodeStatus s =
      protocol::decode(std::span<const std::uint8_t>(buffer.data(), written), key, &frame);
  const auto* decoded = std::get_if<protocol::Heartbeat>(&frame.payload);
  if (s != protocol::DecodeStatus::kOk || decoded == nullptr || decoded->counter != 7 ||
      frame.header.sequence != 1) {
    std::printf("consumer: decode gave %s\n", protocol::to_string(s));
    return false;
  }
  std::printf("consumer: heartbeat frame of %zu bytes round-trips\n", written);
  return true;
}

bool command_round_trip() {
  safety::StopCommand command;
  command.safety_stop_1 = false;
  command.safety_stop_2 = true;
  command.override_pct = 30;
  command.heartbeat = 99;
  modbus_map::CommandBlock block{};
  modbus_map::encode_command(command, &block);
  safety::StopCommand back;
  if (modbus_map::decode_command(block, &back) != hybridcell::hw::MapStatus::kOk ||
      back.safety_stop_1 || !back.safety_stop_2 || back.override_pct != 30 ||
      back.heartbeat != 99) {
    std::puts("consumer: the Modbus command block does not round-trip");
    return false;
  }
  std::puts("consumer: stop command round-trips through the Modbus command block");
  return true;
}

bool robot_pose(const std::string& path) {
  safety::RobotModel model;
  std::string error;
  if (!safety::load_robot_model(path, &model, &error)) {
    std::printf("consumer: %s\n", error.c_str());
    return false;
  }
  safety::RobotPose pose;
  safety::forward_kinematics(model, safety::JointVector{}, &pose);
  const double reach = (pose.tool_point - model.base_position).norm();
  if (pose.joint_count != model.joint_count || !(reach > 0) || reach > model.reach_m + 1e-9) {
    std::printf("consumer: tool point %.3f m from the base, reach %.3f m\n", reach, model.reach_m);
    return false;
  }
  std::printf("consumer: %s, tool point %.3f m from the base at zero posture\n", model.name.c_str(),
              reach);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::puts("usage: hybridcell_consumer ROBOT_FILE");
    return 2;
  }
  const bool frame_ok = frame_round_trip();
  const bool command_ok = command_round_trip();
  const bool pose_ok = robot_pose(argv[1]);
  return frame_ok && command_ok && pose_ok ? 0 : 1;
}
