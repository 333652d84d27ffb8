// `safety_mcu --check-config FILE`: everything start-up would find wrong, found without starting.
// Runs after parse_app_config (which already checked every key's range and loaded the robot
// file) and adds what only the running system shows: the key file (present, 64 hex digits,
// not readable by group or others, readable by this user: the unit runs the check as the
// service user), the robot file against the roll-out (its tabulated stops must end within the
// horizon), the fieldbus parameters as the link itself judges them, the folders the control
// socket and the hardwired stop output are created in, and the CPU the loop is pinned to.
// It opens no socket, starts no thread and touches neither the fieldbus nor the scheduler.
//
// The report is the separation distance derived term by term for the worst case the loop can
// meet (every joint at full speed when braking begins, the human data as old as the watchdog
// allows), so a person who edits a threshold sees what it does to the distance the robot keeps.
// Allocates; configuration time only.
#pragma once

#include <string>

#include "app_config.hpp"

namespace hybridcell::safety::app {

struct ConfigCheck {
  std::string report;  // one "name = value  (how)" line per derived term, then notices
  std::string error;   // the first problem, starting with the field's name; empty when ok
  bool ok() const { return error.empty(); }
};

// Checks `config` as loaded by load_app_config. Never fails on what the loop merely tries and
// reports (a CPU the machine lacks, a refused real-time priority): those become notices.
[[nodiscard]] ConfigCheck check_app_config(const AppConfig& config);

// The whole of --check-config: load_app_config, then check_app_config. A load error is the
// parser's message (it names the key and the line).
[[nodiscard]] ConfigCheck check_config_file(const std::string& path);

}  // namespace hybridcell::safety::app
