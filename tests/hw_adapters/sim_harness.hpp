// Test helpers: an in-process kuka_sim on free ports, the robot file it shares with
// safety_mcu, a monotonic clock in µs, and a bounded "drive the link until" loop.
#pragma once

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "hybridcell/hw/robot_link.hpp"
#include "hybridcell/sim/kuka_sim.hpp"
#include "process_util.hpp"

namespace hybridcell::test {

inline std::string robot_file() {
  const char* env = std::getenv("HC_ROBOT_FILE");
  return env != nullptr ? env : HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot";
}

inline safety::RobotModel load_robot() {
  safety::RobotModel m;
  std::string error;
  if (!safety::load_robot_model(robot_file(), &m, &error)) throw std::runtime_error(error);
  return m;
}

inline std::uint64_t now_us() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}

// timing_slack(): the factor on wall-clock bounds, from tests/common/process_util.hpp.

inline void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

// A sim with Modbus and the motion channel on free loopback ports, CAN on `can` if given.
inline std::unique_ptr<sim::KukaSim> start_sim(const std::string& can = "",
                                               sim::KukaSimConfig config = {}) {
  config.modbus_port = 0;
  config.motion_port = 0;
  // The controller's own watchdog trips on a test thread descheduled that long (emulated VM).
  config.controller.heartbeat_timeout_s *= timing_slack();
  config.can_interface = can;
  config.log_path.assign(1, '-');  // (operator= trips a GCC 12 -Wrestrict false positive)
  auto s = std::make_unique<sim::KukaSim>(config, load_robot());
  std::string error;
  if (!s->start(&error)) throw std::runtime_error(error);
  return s;
}

// A released, full-speed command with a fresh heartbeat.
inline safety::StopCommand run_command(std::uint16_t heartbeat, std::uint8_t override_pct = 100) {
  safety::StopCommand c;
  c.safety_stop_1 = false;
  c.safety_stop_2 = false;
  c.override_pct = override_pct;
  c.heartbeat = heartbeat;
  return c;
}

// Runs a 4 ms safety cycle (read + write `make_cmd(cycle)`) until `done(status_of_read)` or
// `max_cycles`. Returns the number of cycles it took, or -1.
inline int cycle_until(hw::RobotLink& link, int max_cycles,
                       const std::function<safety::StopCommand(int)>& make_cmd,
                       const std::function<bool(hw::LinkStatus, const safety::RobotState&)>& done,
                       safety::RobotState* last = nullptr) {
  safety::RobotState st;
  int seen[16] = {};
  for (int i = 0; i < max_cycles; ++i) {
    const hw::LinkStatus r = link.read(now_us(), &st);
    (void)link.write(now_us(), make_cmd(i));
    ++seen[static_cast<int>(r) & 15];
    if (last != nullptr && r == hw::LinkStatus::kOk) *last = st;
    if (done(r, st)) return i;
    sleep_ms(4);
  }
  // What the link said meanwhile, for the failure message.
  std::fprintf(stderr, "cycle_until: condition not met in %d cycles; last stop state %d; reads:",
               max_cycles, static_cast<int>(st.stop));
  for (int k = 0; k < 16; ++k) {
    if (seen[k] != 0)
      std::fprintf(stderr, " %s=%d", hw::to_string(static_cast<hw::LinkStatus>(k)), seen[k]);
  }
  std::fprintf(stderr, "\n");
  return -1;
}

}  // namespace hybridcell::test
