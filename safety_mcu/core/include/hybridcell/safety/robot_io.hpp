// The plain types safety_mcu reads from and commands to the robot controller. The fieldbus
// adapters (hw_adapters/) translate these to and from Modbus registers and CAN frames; the core
// never sees a bus.
#pragma once

#include <array>
#include <cstdint>

namespace hybridcell::safety {

inline constexpr std::size_t kMaxRobotJoints = 7;

enum class ControllerMode : std::uint8_t {
  kUnknown = 0,
  kT1 = 1,   // manual reduced speed
  kT2 = 2,   // manual high speed
  kAut = 3,  // automatic
  kExt = 4,  // automatic external
};

enum class ProgramState : std::uint8_t {
  kUnknown = 0,
  kIdle = 1,
  kRunning = 2,
  kStopped = 3,
  kError = 4
};

// Which safety stop the controller reports as active (acknowledged).
enum class StopState : std::uint8_t {
  kNone = 0,
  kStop2Ramping = 1,  // safe operational stop requested, robot decelerating along its path
  kStop2Holding = 2,  // at standstill, monitored, drives on
  kStop1Braking = 3,  // braking, drives will be switched off
  kStop1Off = 4,      // drives off
  kStop0 = 5,         // emergency stop: drives off immediately
};

// One sample of the robot's state, as read from the fieldbus in this cycle.
struct RobotState {
  std::uint8_t joint_count = 0;              // 6 for KR 6 R900, 7 for LBR iiwa
  std::array<double, kMaxRobotJoints> q{};   // joint positions, rad
  std::array<double, kMaxRobotJoints> qd{};  // joint velocities, rad/s
  ControllerMode mode = ControllerMode::kUnknown;
  ProgramState program = ProgramState::kUnknown;
  StopState stop = StopState::kNone;
  std::uint16_t controller_heartbeat = 0;  // increments every controller cycle
  std::uint8_t override_pct = 0;           // the controller's active override
  // Filled by the link: the heartbeat of the last command the controller accepted (compared in
  // its low 8 bits, all CAN carries), and whether it flags the last command block as bad.
  std::uint16_t command_echo = 0;
  bool command_error = false;
  // How long the controller's heartbeat had stood still when this state was read (µs): the
  // state describes the robot that long ago (issue 19 §2), filled by the link.
  std::uint64_t age_us = 0;
};

// What safety_mcu commands this cycle. Stop bits are active-high requests; the fieldbus map
// encodes them fail-safe (a lost or zeroed command block means stop).
struct StopCommand {
  bool safety_stop_1 = true;      // stop category 1: brake, then drives off (FAULT)
  bool safety_stop_2 = true;      // stop category 2: safe operational stop, drives on (STOP)
  std::uint8_t override_pct = 0;  // 0..100, speed override for SLOW; 100 in RUN
  bool reset_request = false;     // a reset_pulse_us pulse per local reset edge, only while no
                                  // fault cause remains
  std::uint16_t heartbeat = 0;    // increments every safety cycle; the controller stops if frozen
  // The separate, hardwired stop (on a KR C4: a safe input of X11, docs/safety.md), set when a
  // commanded stop was not obeyed: the fieldbus alone is not trusted then.
  bool hardwired_stop = false;
};

}  // namespace hybridcell::safety
