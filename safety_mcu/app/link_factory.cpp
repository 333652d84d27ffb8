#include "link_factory.hpp"

#include "hybridcell/hw/can_link.hpp"
#include "hybridcell/hw/modbus_link.hpp"

namespace hybridcell::safety::app {

std::unique_ptr<hw::RobotLink> make_robot_link(const AppConfig& config, std::string* error) {
  (void)error;  // constructing a link cannot fail; configure() reports bad parameters
  if (config.fieldbus == Fieldbus::kModbus) {
    hw::ModbusLinkConfig c;
    c.host = config.modbus_host;
    c.port = config.modbus_port;
    c.unit_id = config.modbus_unit_id;
    c.response_timeout_us = config.fieldbus_timeout_us;
    return std::make_unique<hw::ModbusLink>(c);
  }
  hw::CanLinkConfig c;
  c.interface = config.can_interface;
  c.joint_count = static_cast<std::uint8_t>(config.robot.joint_count);
  return std::make_unique<hw::CanLink>(c);
}

const char* link_status_name(hw::LinkStatus s) {
  switch (s) {
    case hw::LinkStatus::kOk:
      return "ok";
    case hw::LinkStatus::kWrongState:
      return "wrong_state";
    case hw::LinkStatus::kTimeout:
      return "timeout";
    case hw::LinkStatus::kDisconnected:
      return "disconnected";
    case hw::LinkStatus::kProtocolError:
      return "protocol_error";
    case hw::LinkStatus::kCrcError:
      return "crc_error";
    case hw::LinkStatus::kCounterError:
      return "counter_error";
    case hw::LinkStatus::kBusOff:
      return "bus_off";
    case hw::LinkStatus::kStaleData:
      return "stale_data";
    case hw::LinkStatus::kConfigError:
      return "config_error";
  }
  return "unknown";
}

}  // namespace hybridcell::safety::app
