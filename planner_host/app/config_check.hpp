// `planner_host --check-config [the arguments it is started with]`: loads and checks every file
// the cell configuration names, as run_host would, without planning, opening a socket or
// starting a thread: the assembly manifest, the robot description, the tracker configuration
// and sensor calibration, the channel key (present, 64 hex digits, not readable by group or
// others) and the display's page folder. Allocates; start-up only.
#pragma once

#include <string>

#include "host.hpp"
#include "hybridcell/cell/cell_config.hpp"

namespace hybridcell::cell {

// Returns "" when everything loads, else the first problem, starting with what it concerns
// (`manifest`, `robot.file`, `tracking`, `skeleton_sensors`, `key_file`, `web_root`). `*report`
// gets one line per file checked.
[[nodiscard]] std::string check_host_config(const CellConfig& config, const HostOptions& options,
                                            std::string* report);

}  // namespace hybridcell::cell
