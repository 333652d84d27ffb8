#include "hybridcell/hw/fieldbus_map.hpp"

#include <cmath>
#include <limits>

#include "hybridcell/hw/crc.hpp"

namespace hybridcell::hw {
namespace {

using safety::ControllerMode;
using safety::ProgramState;
using safety::StopState;

std::uint8_t command_flags(const safety::StopCommand& cmd) {
  std::uint8_t f = 0;
  if (!cmd.safety_stop_1) f |= kReleaseStop1;
  if (!cmd.safety_stop_2) f |= kReleaseStop2;
  if (cmd.reset_request) f |= kResetRequest;
  return f;
}

// Shared by both maps: flags, complement, override range.
MapStatus apply_flags(std::uint8_t flags, std::uint8_t complement, std::uint8_t override_pct,
                      safety::StopCommand* cmd) {
  if (static_cast<std::uint8_t>(~flags) != complement || (flags & ~kCommandFlagMask) != 0) {
    return MapStatus::kInconsistent;
  }
  if (override_pct > 100) return MapStatus::kOutOfRange;
  cmd->safety_stop_1 = (flags & kReleaseStop1) == 0;
  cmd->safety_stop_2 = (flags & kReleaseStop2) == 0;
  cmd->reset_request = (flags & kResetRequest) != 0;
  cmd->override_pct = override_pct;
  return MapStatus::kOk;
}

bool enums_in_range(std::uint16_t mode, std::uint16_t program, std::uint16_t stop,
                    std::uint16_t joints, std::uint16_t override_pct) {
  return mode <= static_cast<std::uint16_t>(ControllerMode::kExt) &&
         program <= static_cast<std::uint16_t>(ProgramState::kError) &&
         stop <= static_cast<std::uint16_t>(StopState::kStop0) && joints >= 1 &&
         joints <= safety::kMaxRobotJoints && override_pct <= 100;
}

void apply_enums(std::uint16_t mode, std::uint16_t program, std::uint16_t stop,
                 std::uint16_t joints, std::uint16_t override_pct, safety::RobotState* r) {
  r->mode = static_cast<ControllerMode>(mode);
  r->program = static_cast<ProgramState>(program);
  r->stop = static_cast<StopState>(stop);
  r->joint_count = static_cast<std::uint8_t>(joints);
  r->override_pct = static_cast<std::uint8_t>(override_pct);
}

std::uint16_t block_crc(const std::uint16_t* words, std::size_t count) {
  std::array<std::uint8_t, std::size_t{2} * modbus_map::kStateCount> bytes{};
  for (std::size_t i = 0; i < count; ++i) {
    bytes[2 * i] = static_cast<std::uint8_t>(words[i] >> 8);
    bytes[2 * i + 1] = static_cast<std::uint8_t>(words[i] & 0xFF);
  }
  return crc16_ccitt(std::span<const std::uint8_t>(bytes.data(), 2 * count));
}

void put_le16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
std::uint16_t get_le16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

}  // namespace

const char* to_string(MapStatus s) {
  switch (s) {
    case MapStatus::kOk:
      return "ok";
    case MapStatus::kCrcError:
      return "crc error";
    case MapStatus::kInconsistent:
      return "inconsistent flags";
    case MapStatus::kOutOfRange:
      return "field out of range";
    case MapStatus::kWrongLength:
      return "wrong frame length";
  }
  return "unknown";
}

std::int32_t rad_to_urad(double q) {
  const double v = std::round(q * 1e6);
  if (!(v > -2147483648.0)) return std::numeric_limits<std::int32_t>::min();  // also NaN
  if (v > 2147483647.0) return std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(v);
}

std::int16_t radps_to_mradps(double qd) {
  const double v = std::round(qd * 1e3);
  if (!(v > -32768.0)) return std::numeric_limits<std::int16_t>::min();
  if (v > 32767.0) return std::numeric_limits<std::int16_t>::max();
  return static_cast<std::int16_t>(v);
}

namespace modbus_map {

void encode_command(const safety::StopCommand& cmd, CommandBlock* out) {
  const std::uint8_t f = command_flags(cmd);
  (*out)[0] = f;
  (*out)[1] = static_cast<std::uint8_t>(~f);
  (*out)[2] = cmd.override_pct > 100 ? 100 : cmd.override_pct;
  (*out)[3] = cmd.heartbeat;
  (*out)[4] = block_crc(out->data(), 4);
}

MapStatus decode_command(const CommandBlock& in, safety::StopCommand* cmd) {
  if (block_crc(in.data(), 4) != in[4]) return MapStatus::kCrcError;
  if (in[0] > 0xFF || in[1] > 0xFF || in[2] > 0xFF) return MapStatus::kInconsistent;
  const MapStatus s =
      apply_flags(static_cast<std::uint8_t>(in[0]), static_cast<std::uint8_t>(in[1]),
                  static_cast<std::uint8_t>(in[2]), cmd);
  if (s == MapStatus::kOk) cmd->heartbeat = in[3];
  return s;
}

void encode_state(const ControllerReport& rep, StateBlock* out) {
  const safety::RobotState& r = rep.robot;
  out->fill(0);
  (*out)[0] = r.controller_heartbeat;
  (*out)[1] = r.joint_count;
  (*out)[2] = static_cast<std::uint16_t>(r.mode);
  (*out)[3] = static_cast<std::uint16_t>(r.program);
  (*out)[4] = static_cast<std::uint16_t>(r.stop);
  (*out)[5] = r.override_pct;
  (*out)[6] = rep.command_echo;
  (*out)[7] = rep.flags;
  for (std::size_t j = 0; j < safety::kMaxRobotJoints; ++j) {
    const auto q = static_cast<std::uint32_t>(rad_to_urad(r.q[j]));
    (*out)[kStateJointQ + 2 * j] = static_cast<std::uint16_t>(q >> 16);
    (*out)[kStateJointQ + 2 * j + 1] = static_cast<std::uint16_t>(q & 0xFFFF);
    (*out)[kStateJointQd + j] = static_cast<std::uint16_t>(radps_to_mradps(r.qd[j]));
  }
  (*out)[kStateCrc] = block_crc(out->data(), kStateCrc);
}

MapStatus decode_state(const StateBlock& in, ControllerReport* rep) {
  if (block_crc(in.data(), kStateCrc) != in[kStateCrc]) return MapStatus::kCrcError;
  if (!enums_in_range(in[2], in[3], in[4], in[1], in[5])) return MapStatus::kOutOfRange;
  safety::RobotState& r = rep->robot;
  apply_enums(in[2], in[3], in[4], in[1], in[5], &r);
  r.controller_heartbeat = in[0];
  rep->command_echo = in[6];
  rep->flags = in[7];
  for (std::size_t j = 0; j < safety::kMaxRobotJoints; ++j) {
    const std::uint32_t raw =
        (static_cast<std::uint32_t>(in[kStateJointQ + 2 * j]) << 16) | in[kStateJointQ + 2 * j + 1];
    r.q[j] = static_cast<double>(static_cast<std::int32_t>(raw)) * 1e-6;
    r.qd[j] = static_cast<double>(static_cast<std::int16_t>(in[kStateJointQd + j])) * 1e-3;
  }
  return MapStatus::kOk;
}

}  // namespace modbus_map

namespace can_map {

std::uint8_t frame_crc(const Frame& f) {
  std::array<std::uint8_t, 9> bytes{};
  bytes[0] = static_cast<std::uint8_t>(f.id & 0xFF);
  bytes[1] = static_cast<std::uint8_t>((f.id >> 8) & 0xFF);
  for (std::size_t i = 0; i < 7; ++i) bytes[2 + i] = f.data[i];
  return crc8_autosar(bytes);
}

namespace {
Frame sealed(std::uint32_t id, Frame f, std::uint8_t counter) {
  f.id = id;
  f.len = kFrameLength;
  f.data[6] = counter;
  f.data[7] = frame_crc(f);
  return f;
}
MapStatus check(const Frame& f, std::uint8_t* counter) {
  if (f.len != kFrameLength) return MapStatus::kWrongLength;
  if (frame_crc(f) != f.data[7]) return MapStatus::kCrcError;
  *counter = f.data[6];
  return MapStatus::kOk;
}
}  // namespace

Frame encode_command(const safety::StopCommand& cmd, std::uint8_t counter) {
  Frame f;
  const std::uint8_t flags = command_flags(cmd);
  f.data[0] = flags;
  f.data[1] = static_cast<std::uint8_t>(~flags);
  f.data[2] = cmd.override_pct > 100 ? 100 : cmd.override_pct;
  put_le16(&f.data[3], cmd.heartbeat);
  return sealed(kCommandId, f, counter);
}

MapStatus decode_command(const Frame& f, safety::StopCommand* cmd, std::uint8_t* counter) {
  if (f.id != kCommandId) return MapStatus::kInconsistent;
  const MapStatus s = check(f, counter);
  if (s != MapStatus::kOk) return s;
  if (f.data[5] != 0) return MapStatus::kInconsistent;
  const MapStatus a = apply_flags(f.data[0], f.data[1], f.data[2], cmd);
  if (a == MapStatus::kOk) cmd->heartbeat = get_le16(&f.data[3]);
  return a;
}

Frame encode_joint(const ControllerReport& r, std::uint8_t joint, std::uint8_t counter) {
  Frame f;
  const auto q = static_cast<std::uint32_t>(rad_to_urad(r.robot.q[joint]));
  put_le16(&f.data[0], static_cast<std::uint16_t>(q & 0xFFFF));
  put_le16(&f.data[2], static_cast<std::uint16_t>(q >> 16));
  put_le16(&f.data[4], static_cast<std::uint16_t>(radps_to_mradps(r.robot.qd[joint])));
  return sealed(kJointBaseId + joint, f, counter);
}

Frame encode_status(const ControllerReport& rep, std::uint8_t counter) {
  const safety::RobotState& r = rep.robot;
  Frame f;
  f.data[0] = static_cast<std::uint8_t>(static_cast<unsigned>(r.mode) |
                                        (static_cast<unsigned>(r.program) << 4));
  f.data[1] = static_cast<std::uint8_t>(static_cast<unsigned>(r.stop) |
                                        (static_cast<unsigned>(r.joint_count) << 4));
  f.data[2] = r.override_pct;
  put_le16(&f.data[3], r.controller_heartbeat);
  f.data[5] = static_cast<std::uint8_t>(rep.command_echo & 0xFF);
  return sealed(kStatusId, f, counter);
}

MapStatus decode_joint(const Frame& f, ControllerReport* rep, std::uint8_t* counter) {
  if (f.id < kJointBaseId || f.id >= kJointBaseId + safety::kMaxRobotJoints) {
    return MapStatus::kInconsistent;
  }
  const MapStatus s = check(f, counter);
  if (s != MapStatus::kOk) return s;
  const std::size_t j = f.id - kJointBaseId;
  const std::uint32_t raw =
      get_le16(&f.data[0]) | (static_cast<std::uint32_t>(get_le16(&f.data[2])) << 16);
  rep->robot.q[j] = static_cast<double>(static_cast<std::int32_t>(raw)) * 1e-6;
  rep->robot.qd[j] = static_cast<double>(static_cast<std::int16_t>(get_le16(&f.data[4]))) * 1e-3;
  return MapStatus::kOk;
}

MapStatus decode_status(const Frame& f, ControllerReport* rep, std::uint8_t* counter) {
  if (f.id != kStatusId) return MapStatus::kInconsistent;
  const MapStatus s = check(f, counter);
  if (s != MapStatus::kOk) return s;
  const std::uint16_t mode = f.data[0] & 0x0F;
  const std::uint16_t program = f.data[0] >> 4;
  const std::uint16_t stop = f.data[1] & 0x0F;
  const std::uint16_t joints = f.data[1] >> 4;
  if (!enums_in_range(mode, program, stop, joints, f.data[2])) return MapStatus::kOutOfRange;
  apply_enums(mode, program, stop, joints, f.data[2], &rep->robot);
  rep->robot.controller_heartbeat = get_le16(&f.data[3]);
  rep->command_echo = f.data[5];
  return MapStatus::kOk;
}

}  // namespace can_map
}  // namespace hybridcell::hw
