// safety_mcu's configuration file: one `key = value` file (format: docs/safety.md) naming the
// robot description, the cell placement, thresholds, cycle period, network endpoints, the
// fieldbus and the key file. Parsed and validated once at start; every error names the key.
#pragma once

#include <cstdint>
#include <string>

#include "hybridcell/protocol/udp.hpp"
#include "hybridcell/safety/robot_model.hpp"
#include "hybridcell/safety/safety_monitor.hpp"

namespace hybridcell::safety::app {

enum class TimeBase : std::uint8_t { kMonotonic, kRealtime };
enum class Fieldbus : std::uint8_t { kModbus, kCan };

struct AppConfig {
  std::string robot_file;  // resolved against the config file's folder when relative
  RobotModel robot;        // loaded from robot_file, with the cell placement applied
  std::uint32_t cycle_period_us = 4000;
  TimeBase time_base = TimeBase::kMonotonic;

  protocol::UdpConfig udp;  // bind = this process, peer = planner_host
  std::uint16_t own_id = 2;
  std::uint16_t host_id = 1;
  std::string key_file;                // empty only with allow_unauthenticated
  bool allow_unauthenticated = false;  // CRC-only channel; never on a real cell
  std::uint64_t max_frame_age_us = 50'000;
  std::uint32_t heartbeat_every_cycles = 25;

  Fieldbus fieldbus = Fieldbus::kModbus;
  std::string modbus_host = "127.0.0.1";
  std::uint16_t modbus_port = 1502;
  int modbus_unit_id = 1;
  std::uint32_t fieldbus_timeout_us = 1500;
  std::string can_interface = "vcan0";

  MonitorConfig monitor;

  // The local reset and start inputs (control_socket.hpp): a Unix datagram socket at this path
  // (empty: none; then nothing can reset a FAULT), taking commands only from user control_uid.
  std::string control_socket;
  long long control_uid = -1;
  // The separate stop output (hardwired_stop.hpp); empty: none (the fieldbus stop 1 only).
  std::string hardwired_stop_file;

  int rt_priority = 80;  // SCHED_FIFO priority; 0: do not ask
  int cpu = -1;          // CPU to pin the loop to; -1: do not pin
  bool lock_memory = true;
  double report_every_s = 10;  // loop-timing log line period
  double run_for_s = 0;        // 0: run until SIGINT/SIGTERM
};

// Parses the text of a configuration file; `base_dir` resolves relative paths. Returns false
// with `*error` naming the key (and line) on the first problem. Loads the robot file.
[[nodiscard]] bool parse_app_config(const std::string& text, const std::string& base_dir,
                                    AppConfig* out, std::string* error);
[[nodiscard]] bool load_app_config(const std::string& path, AppConfig* out, std::string* error);

}  // namespace hybridcell::safety::app
