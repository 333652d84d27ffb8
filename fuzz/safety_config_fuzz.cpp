// libFuzzer target: arbitrary text as safety_mcu's configuration file (config/safety_mcu.conf).
// Relative robot_file paths resolve against the shipped config folder (HC_FUZZ_CONFIG_DIR), so
// the fuzzer reaches the checks behind the robot file. An accepted configuration must hold
// values the loop can run with; a refused one must say why.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "app_config.hpp"

using namespace hybridcell::safety::app;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  AppConfig config;
  std::string error;
  if (!parse_app_config(text, HC_FUZZ_CONFIG_DIR, &config, &error)) {
    if (error.empty()) __builtin_trap();
    return 0;
  }
  if (config.cycle_period_us == 0) __builtin_trap();
  if (config.robot.joint_count < 1 || config.robot.joint_count > hybridcell::safety::kMaxRobotJoints)
    __builtin_trap();
  if (config.key_file.empty() && !config.allow_unauthenticated) __builtin_trap();
  if (config.max_frame_age_us == 0 || config.monitor.human_watchdog_us == 0) __builtin_trap();
  if (!std::isfinite(config.report_every_s) || !std::isfinite(config.run_for_s)) __builtin_trap();
  return 0;
}
