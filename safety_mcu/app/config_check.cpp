#include "config_check.hpp"

#include <arpa/inet.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>

#include "hybridcell/protocol/key_file.hpp"
#include "hybridcell/safety/rollout.hpp"
#include "hybridcell/safety/separation.hpp"
#include "link_factory.hpp"

namespace hybridcell::safety::app {
namespace {

void line(std::string* out, const char* name, double value, const char* unit, const char* how) {
  char buf[256];
  (void)std::snprintf(buf, sizeof buf, "  %-22s = %8.4f %-3s %s\n", name, value, unit, how);
  *out += buf;
}

// The folder a socket or output file is created in must exist: the loop creates the file.
bool folder_exists(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
  struct stat st {};
  return stat(dir.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

bool check_files(const AppConfig& c, ConfigCheck* r) {
  if (!c.key_file.empty()) {
    protocol::Key key;
    std::string e;
    if (!protocol::load_key_file(c.key_file, &key, &e)) {
      r->error = "key_file: " + e;
      return false;
    }
  }
  if (!c.control_socket.empty() && !folder_exists(c.control_socket)) {
    r->error = "control_socket: the folder of '" + c.control_socket + "' does not exist";
    return false;
  }
  if (!c.hardwired_stop_file.empty() && !folder_exists(c.hardwired_stop_file)) {
    r->error = "hardwired_stop_file: the folder of '" + c.hardwired_stop_file + "' does not exist";
    return false;
  }
  return true;
}

RobotState at_full_speed(const RobotModel& m) {
  RobotState full;
  full.joint_count = static_cast<std::uint8_t>(m.joint_count);
  for (std::size_t j = 0; j < m.joint_count; ++j) full.qd[j] = m.joints[j].max_speed_rad_s;
  return full;
}

// What the parser cannot see from one key: the roll-out must last as long as the longest stop
// the robot file tabulates (STOP 0/1/2 at full speed), or it ends before the robot stands.
bool check_robot(const AppConfig& c, ConfigCheck* r) {
  const RobotModel& m = c.robot;
  const double h = stopping_horizon_s(m, c.monitor.rollout, at_full_speed(m));
  for (std::size_t cat = 0; cat < kStopCategoryCount; ++cat) {
    for (std::size_t j = 0; j < m.joint_count; ++j) {
      const double t = m.stop[cat].time_s[j];
      if (t <= h + 1e-9) continue;
      char buf[200];
      (void)std::snprintf(
          buf, sizeof buf,
          "robot_file: stop%zu.time_s of joint %zu is %.3f s, longer than the roll-out "
          "horizon at full speed (%.3f s): max_decel of that joint is too optimistic",
          cat, j + 1, t, h);
      r->error = buf;
      return false;
    }
  }
  return true;
}

// The robot link judges its own parameters: a Modbus link's configure() only checks them (the
// connection is activate()'s). A CAN link's configure() binds its socket, so for CAN only the
// interface's presence is checked.
bool check_fieldbus(const AppConfig& c, ConfigCheck* r) {
  if (c.fieldbus == Fieldbus::kCan) {
    struct stat st {};
    if (stat(("/sys/class/net/" + c.can_interface).c_str(), &st) != 0) {
      r->error = "can.interface: no network interface '" + c.can_interface + "' on this machine";
      return false;
    }
    return true;
  }
  std::string e;
  const std::unique_ptr<hw::RobotLink> link = make_robot_link(c, &e);
  if (link && link->configure() == hw::LinkStatus::kOk) {
    (void)link->finalize();
    return true;
  }
  in_addr addr{};
  r->error = inet_pton(AF_INET, c.modbus_host.c_str(), &addr) != 1
                 ? "modbus.host: '" + c.modbus_host + "' is no IPv4 address"
                 : "fieldbus_timeout_us: " + std::to_string(c.fieldbus_timeout_us) +
                       " refused by the Modbus link (below 2000 us: modbus_link.hpp)";
  return false;
}

void derive_separation(const AppConfig& c, ConfigCheck* r) {
  const RobotModel& m = c.robot;
  const RolloutConfig& ro = c.monitor.rollout;
  const SeparationConfig& s = c.monitor.separation;
  const double tr = m.reaction_time_s + ro.extra_reaction_s;
  const double h = stopping_horizon_s(m, ro, at_full_speed(m));
  const double age = static_cast<double>(c.monitor.human_watchdog_us) * 1e-6;
  const double shc = approach_distance_m(s, age + h);
  const bool near = s.human_speed_near_m_s * (age + h) + s.intrusion_m <= s.approach_transition_m;
  std::string& o = r->report;
  char head[160];
  (void)std::snprintf(head, sizeof head, "robot '%s': %zu joints, reach %.3f m, cycle %u us\n",
                      m.name.c_str(), m.joint_count, m.reach_m, c.cycle_period_us);
  o += head;
  o += "separation S_p = S_h + C + Z_d + Z_r (S_r + S_s are the roll-out's swept volume), worst "
       "case (all joints at full speed, data as old as the watchdog allows):\n";
  line(&o, "T_ctrl", m.reaction_time_s, "s", "robot file reaction_time_s");
  line(&o, "T_mcu", ro.extra_reaction_s, "s", "extra_reaction_s (derived, docs/safety.md)");
  line(&o, "T_r", tr, "s", "T_ctrl + T_mcu");
  line(&o, "T_s", h - tr, "s", "common braking time at full speed (stopping data)");
  line(&o, "H", h, "s", "T_r + T_s: the roll-out horizon");
  line(&o, "data age", age, "s", "human_watchdog_s: older data means STOP");
  line(&o, "T", age + h, "s", "data age + H");
  line(&o, "K", near ? s.human_speed_near_m_s : s.human_speed_m_s, "m/s",
       near ? "ISO 13855: S <= 0.5 m with K_near" : "ISO 13855: S > 0.5 m, human_speed_m_s");
  line(&o, "C", s.intrusion_m, "m", "intrusion_m");
  line(&o, "S_h + C", shc, "m", "K x T + C, within ISO 13855's bounds");
  line(&o, "Z_d", s.tracking_uncertainty_m, "m",
       "tracking_uncertainty_m: the floor; the tracker's reported uncertainty where larger");
  line(&o, "Z_r", s.robot_uncertainty_m, "m", "robot_uncertainty_m");
  line(&o, "S_p", shc + s.tracking_uncertainty_m + s.robot_uncertainty_m, "m",
       "kept between any human sphere and the swept robot (at the floor Z_d)");
}

void add_notices(const AppConfig& c, ConfigCheck* r) {
  const long cpus = sysconf(_SC_NPROCESSORS_CONF);
  if (c.cpu >= 0 && cpus > 0 && c.cpu >= cpus) {
    r->report += "notice: cpu = " + std::to_string(c.cpu) + " but this machine has " +
                 std::to_string(cpus) + " CPUs; the loop will run unpinned\n";
  }
  if (c.key_file.empty()) r->report += "notice: unauthenticated channel (allow_unauthenticated)\n";
  if (c.control_socket.empty()) r->report += "notice: no control_socket: a FAULT cannot be reset\n";
}

}  // namespace

ConfigCheck check_app_config(const AppConfig& config) {
  ConfigCheck r;
  if (!check_files(config, &r) || !check_robot(config, &r) || !check_fieldbus(config, &r)) {
    return r;
  }
  derive_separation(config, &r);
  add_notices(config, &r);
  return r;
}

ConfigCheck check_config_file(const std::string& path) {
  AppConfig c;
  ConfigCheck r;
  if (!load_app_config(path, &c, &r.error)) return r;
  return check_app_config(c);
}

}  // namespace hybridcell::safety::app
