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

}  // namespace hybridcell::safety::app
