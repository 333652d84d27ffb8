// The fieldbus maps between safety_mcu and the robot controller (docs/fieldbus.md is the
// normative text; this header is its executable form, shared by the links and kuka_sim).
//
// Fail-safe encoding: the command carries *release* bits (1 = that stop is released), their
// bitwise complement, and a CRC. A zeroed, lost, stuck or corrupted command block therefore
// decodes either as "both stops requested" or as an error, and every error means stop.
//
// Scaling on the wire: joint positions int32 in µrad, joint velocities int16 in mrad/s,
// override in percent (0..100), heartbeats uint16 wrapping. Modbus words are big-endian
// registers; CAN payloads are little-endian.
//
// All functions are pure, never allocate, never throw; cost is a few hundred ns.
#pragma once

#include <array>
#include <cstdint>

#include "hybridcell/safety/robot_io.hpp"

namespace hybridcell::hw {

enum class MapStatus : std::uint8_t {
  kOk = 0,
  kCrcError,      // checksum mismatch (includes an all-zero block)
  kInconsistent,  // flags and their complement disagree, or reserved bits set
  kOutOfRange,    // a field outside its documented range (override > 100, joint count 0 or > 7)
  kWrongLength,   // CAN frame not 8 bytes
};
const char* to_string(MapStatus s);

// Command release bits (word 0 / byte 0).
inline constexpr std::uint8_t kReleaseStop1 = 1U << 0;
inline constexpr std::uint8_t kReleaseStop2 = 1U << 1;
inline constexpr std::uint8_t kResetRequest = 1U << 2;
inline constexpr std::uint8_t kCommandFlagMask = 0x07;

// State flags (Modbus state word 7).
inline constexpr std::uint16_t kFlagDrivesOn = 1U << 0;
inline constexpr std::uint16_t kFlagWatchdogTripped = 1U << 1;
inline constexpr std::uint16_t kFlagCommandCrcError = 1U << 2;

// What the controller reports besides the plain robot state.
struct ControllerReport {
  safety::RobotState robot;
  std::uint16_t command_echo = 0;  // heartbeat of the last command the controller accepted
  std::uint16_t flags = 0;         // kFlag* bits
};

// ---- Modbus TCP ----------------------------------------------------------------------
namespace modbus_map {
inline constexpr int kCommandAddress = 0;  // holding registers 0..4, written with FC16 at once
inline constexpr int kCommandCount = 5;
inline constexpr int kStateAddress = 0;  // input registers 0..29, read with FC04 at once
inline constexpr int kStateCount = 30;
inline constexpr int kStateJointQ = 8;    // 7 × (hi, lo) int32 µrad
inline constexpr int kStateJointQd = 22;  // 7 × int16 mrad/s
inline constexpr int kStateCrc = 29;

using CommandBlock = std::array<std::uint16_t, kCommandCount>;
using StateBlock = std::array<std::uint16_t, kStateCount>;

void encode_command(const safety::StopCommand& cmd, CommandBlock* out);
[[nodiscard]] MapStatus decode_command(const CommandBlock& in, safety::StopCommand* cmd);
void encode_state(const ControllerReport& report, StateBlock* out);
[[nodiscard]] MapStatus decode_state(const StateBlock& in, ControllerReport* report);
}  // namespace modbus_map

// ---- SocketCAN (classical frames, 11-bit ids) -----------------------------------------
namespace can_map {
inline constexpr std::uint32_t kCommandId = 0x100;    // safety_mcu -> controller
inline constexpr std::uint32_t kStatusId = 0x180;     // controller -> safety_mcu, sent last
inline constexpr std::uint32_t kJointBaseId = 0x181;  // + joint index 0..6, sent before status
inline constexpr std::uint8_t kFrameLength = 8;

struct Frame {
  std::uint32_t id = 0;
  std::uint8_t len = 0;
  std::array<std::uint8_t, 8> data{};
};

// CRC-8/AUTOSAR over (id low byte, id high byte, data[0..6]); stored in data[7].
[[nodiscard]] std::uint8_t frame_crc(const Frame& f);

// `counter` is the sender's rolling counter (data[6]), +1 per frame of that id, wrapping.
[[nodiscard]] Frame encode_command(const safety::StopCommand& cmd, std::uint8_t counter);
[[nodiscard]] MapStatus decode_command(const Frame& f, safety::StopCommand* cmd,
                                       std::uint8_t* counter);

// One controller cycle is joint_count joint frames then the status frame, all with the
// cycle's counter. A receiver commits a snapshot when the status frame completes a set.
[[nodiscard]] Frame encode_joint(const ControllerReport& r, std::uint8_t joint,
                                 std::uint8_t counter);
[[nodiscard]] Frame encode_status(const ControllerReport& r, std::uint8_t counter);
// Decodes into `report` (the joint's q/qd, or the status fields) and returns the counter.
[[nodiscard]] MapStatus decode_joint(const Frame& f, ControllerReport* report,
                                     std::uint8_t* counter);
[[nodiscard]] MapStatus decode_status(const Frame& f, ControllerReport* report,
                                      std::uint8_t* counter);
}  // namespace can_map

// Wire scaling, saturating (a value beyond the wire range is sent as the range limit).
[[nodiscard]] std::int32_t rad_to_urad(double q);
[[nodiscard]] std::int16_t radps_to_mradps(double qd);

}  // namespace hybridcell::hw
