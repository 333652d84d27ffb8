#include "hybridcell/hw/robot_link.hpp"

namespace hybridcell::hw {

// The one name table of LinkStatus: lower-case identifiers, because safety_mcu prints them as
// values of its key=value log lines (`last_link_error=`, which scripts/soak_logs.awk reads).
const char* to_string(LinkStatus s) {
  switch (s) {
    case LinkStatus::kOk:
      return "ok";
    case LinkStatus::kWrongState:
      return "wrong_state";
    case LinkStatus::kTimeout:
      return "timeout";
    case LinkStatus::kDisconnected:
      return "disconnected";
    case LinkStatus::kProtocolError:
      return "protocol_error";
    case LinkStatus::kCrcError:
      return "crc_error";
    case LinkStatus::kCounterError:
      return "counter_error";
    case LinkStatus::kBusOff:
      return "bus_off";
    case LinkStatus::kStaleData:
      return "stale_data";
    case LinkStatus::kConfigError:
      return "config_error";
  }
  return "unknown";
}

}  // namespace hybridcell::hw
