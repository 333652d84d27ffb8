// Builds the robot link the configuration names (`fieldbus = modbus|can`). The links come from
// hw_adapters/fieldbus (target hc_fieldbus), which hc_safety_app always links.
#pragma once

#include <memory>
#include <string>

#include "app_config.hpp"
#include "hybridcell/hw/robot_link.hpp"

namespace hybridcell::safety::app {

// nullptr with `*error` set when the link is not available or not constructible.
std::unique_ptr<hw::RobotLink> make_robot_link(const AppConfig& config, std::string* error);

// Name of a link status as safety_mcu logs it: hw::to_string's.
inline const char* link_status_name(hw::LinkStatus s) { return hw::to_string(s); }

}  // namespace hybridcell::safety::app
