// libFuzzer target: the robot controller's answers as ModbusLink and CanLink decode them (and
// the command blocks kuka_sim decodes). The first byte picks the message kind and whether the
// checksum is repaired first (random bytes almost never carry a valid CRC); the rest is the
// message. Whatever decodes must be in range and re-encode to exactly the bytes received:
// a decoder that accepted something its own encoder cannot produce would be trusting noise.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "hybridcell/hw/crc.hpp"
#include "hybridcell/hw/fieldbus_map.hpp"

using namespace hybridcell::hw;
using hybridcell::safety::kMaxRobotJoints;

namespace {

template <std::size_t N>
std::uint16_t words_crc(const std::array<std::uint16_t, N>& w, std::size_t count) {
  std::array<std::uint8_t, 2 * N> b{};
  for (std::size_t i = 0; i < count; ++i) {
    b[2 * i] = static_cast<std::uint8_t>(w[i] >> 8);
    b[2 * i + 1] = static_cast<std::uint8_t>(w[i] & 0xFF);
  }
  return crc16_ccitt(std::span<const std::uint8_t>(b.data(), 2 * count));
}

template <std::size_t N>
std::array<std::uint16_t, N> words(const std::uint8_t* p, std::size_t n, bool repair) {
  std::array<std::uint16_t, N> w{};
  for (std::size_t i = 0; i < N && 2 * i + 1 < n; ++i) {
    w[i] = static_cast<std::uint16_t>((p[2 * i] << 8) | p[2 * i + 1]);  // registers: big-endian
  }
  if (repair) w[N - 1] = words_crc(w, N - 1);
  return w;
}

void check_robot(const hybridcell::safety::RobotState& r) {
  if (r.joint_count < 1 || r.joint_count > kMaxRobotJoints || r.override_pct > 100) __builtin_trap();
  for (std::size_t j = 0; j < kMaxRobotJoints; ++j) {
    if (!std::isfinite(r.q[j]) || !std::isfinite(r.qd[j])) __builtin_trap();
  }
}

void modbus_state(const std::uint8_t* p, std::size_t n, bool repair) {
  const auto in = words<modbus_map::kStateCount>(p, n, repair);
  ControllerReport rep;
  if (modbus_map::decode_state(in, &rep) != MapStatus::kOk) return;
  check_robot(rep.robot);
  modbus_map::StateBlock out{};
  modbus_map::encode_state(rep, &out);
  if (out != in) __builtin_trap();
}

void modbus_command(const std::uint8_t* p, std::size_t n, bool repair) {
  const auto in = words<modbus_map::kCommandCount>(p, n, repair);
  hybridcell::safety::StopCommand cmd;
  if (modbus_map::decode_command(in, &cmd) != MapStatus::kOk) return;
  if (cmd.override_pct > 100) __builtin_trap();
  modbus_map::CommandBlock out{};
  modbus_map::encode_command(cmd, &out);
  if (out != in) __builtin_trap();
}

can_map::Frame can_frame(const std::uint8_t* p, bool repair) {
  can_map::Frame f;
  f.id = can_map::kStatusId + (p[0] & 0x0F) - 0x80 * (p[0] >> 7);  // status, joints, command
  f.len = (p[1] & 0x80) != 0 ? static_cast<std::uint8_t>(p[1] & 0x0F) : can_map::kFrameLength;
  std::memcpy(f.data.data(), p + 2, 8);
  if (repair) f.data[7] = can_map::frame_crc(f);
  return f;
}

// A cycle's worth of frames, decoded the way CanLink::read does it, into one report.
void can_frames(const std::uint8_t* p, std::size_t n, bool repair) {
  ControllerReport rep;
  for (; n >= 10; p += 10, n -= 10) {
    const can_map::Frame f = can_frame(p, repair);
    std::uint8_t counter = 0;
    hybridcell::safety::StopCommand cmd;
    if (f.id == can_map::kCommandId) {
      if (can_map::decode_command(f, &cmd, &counter) != MapStatus::kOk) continue;
      if (cmd.override_pct > 100) __builtin_trap();
      if (can_map::encode_command(cmd, counter).data != f.data) __builtin_trap();
    } else if (f.id == can_map::kStatusId) {
      if (can_map::decode_status(f, &rep, &counter) != MapStatus::kOk) continue;
      check_robot(rep.robot);
      can_map::Frame again = can_map::encode_status(rep, counter);
      if (again.data != f.data) __builtin_trap();
    } else {
      if (can_map::decode_joint(f, &rep, &counter) != MapStatus::kOk) continue;
      const std::uint8_t j = static_cast<std::uint8_t>(f.id - can_map::kJointBaseId);
      if (j >= kMaxRobotJoints) __builtin_trap();
      if (can_map::encode_joint(rep, j, counter).data != f.data) __builtin_trap();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool repair = (data[0] & 0x04) != 0;
  switch (data[0] & 0x03) {
    case 0:
      modbus_state(data + 1, size - 1, repair);
      break;
    case 1:
      modbus_command(data + 1, size - 1, repair);
      break;
    default:
      can_frames(data + 1, size - 1, repair);
      break;
  }
  return 0;
}
