// `safety_mcu --check-config`: the shipped configuration passes with its separation derived term
// by term; each broken file is refused with the field named; nothing is opened while checking.
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <string>

// Before app_test_files.hpp, which includes CppUTest: its operator new macros break Eigen.
#include "config_check.hpp"

#include "app_test_files.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::safety;
using namespace hybridcell::safety::test;

namespace {

std::string folder_of(const std::string& path) { return path.substr(0, path.rfind('/')); }

// check_config_file's error for `text` set up with a key of `key_mode`.
std::string error_for(const std::string& text, mode_t key_mode = 0600) {
  const app::ConfigCheck c = app::check_config_file(make_setup(text, key_mode));
  return c.error;
}

void check_names(const std::string& error, const std::string& field) {
  CHECK_TRUE_TEXT(!error.empty(), ("accepted, expected a problem with " + field).c_str());
  CHECK_TRUE_TEXT(error.find(field) != std::string::npos, error.c_str());
}

}  // namespace

TEST_GROUP(CheckConfig){};

TEST(CheckConfig, AcceptsTheShippedConfigurationAndDerivesItsSeparationTermByTerm) {
  const app::ConfigCheck c = app::check_config_file(make_setup(shipped(), 0600));
  CHECK_TRUE_TEXT(c.ok(), c.error.c_str());
  for (const char* term : {"T_ctrl", "T_mcu", "T_r", "T_s", "H ", "data age", "K ", "C ", "S_h + C",
                           "Z_d", "Z_r", "S_p"}) {
    CHECK_TRUE_TEXT(c.report.find(term) != std::string::npos, (term + c.report).c_str());
  }
  // docs/safety.md: T_r = 0.042 s for the shipped robot and loop.
  CHECK_TRUE_TEXT(c.report.find("T_r                    =   0.0420 s") != std::string::npos,
                  c.report.c_str());
}

TEST(CheckConfig, RefusesAKeyFileTheGroupCanRead) {
  check_names(error_for(shipped(), 0640), "key_file");
}

TEST(CheckConfig, RefusesAMissingKeyFile) {
  const std::string cfg = make_setup(shipped(), 0600);
  CHECK_EQUAL(0, unlink((folder_of(cfg) + "/key").c_str()));
  check_names(app::check_config_file(cfg).error, "key_file");
}

TEST(CheckConfig, RefusesAMissingRobotFile) {
  const std::string cfg = make_setup(shipped(), 0600);
  std::string t = replace_line(read_all(cfg), "robot_file", "robot_file = no_such.robot");
  write_file(cfg, t, 0600);
  check_names(app::check_config_file(cfg).error, "robot_file");
}

TEST(CheckConfig, RefusesARobotWhoseTabulatedStopOutlastsTheRollOut) {
  // Braking twice as hard as the stopping data shows: the roll-out would end before the robot.
  const std::string cfg = make_setup(shipped(), 0600);
  const std::string dir = folder_of(cfg);
  std::string robot = read_all(std::string(HC_SOURCE_DIR) + "/config/robots/kr6r900sixx.robot");
  robot = replace_line(robot, "joint.1.max_decel_deg_s2", "joint.1.max_decel_deg_s2 = 2000");
  robot = replace_line(robot, "joint.2.max_decel_deg_s2", "joint.2.max_decel_deg_s2 = 2000");
  robot = replace_line(robot, "joint.3.max_decel_deg_s2", "joint.3.max_decel_deg_s2 = 2000");
  robot = replace_line(robot, "joint.4.max_decel_deg_s2", "joint.4.max_decel_deg_s2 = 2000");
  robot = replace_line(robot, "joint.5.max_decel_deg_s2", "joint.5.max_decel_deg_s2 = 2000");
  robot = replace_line(robot, "joint.6.max_decel_deg_s2", "joint.6.max_decel_deg_s2 = 2000");
  // The Annex B table would still lengthen the braking time; this robot has none.
  robot = replace_line(robot, "stopping_data", "# no stopping_data");
  write_file(dir + "/fast.robot", robot, 0644);
  write_file(cfg, replace_line(read_all(cfg), "robot_file", "robot_file = fast.robot"), 0600);
  const std::string e = app::check_config_file(cfg).error;
  check_names(e, "robot_file");
  check_names(e, "time_s");
}

TEST(CheckConfig, RefusesAFieldbusTimeoutTheModbusLinkRefuses) {
  // Within the parser's range (100..100000 us), but the Modbus link wants less than 2 ms: a
  // start would fail at the link's configure().
  check_names(
      error_for(replace_line(shipped(), "fieldbus_timeout_us", "fieldbus_timeout_us = 20000")),
      "fieldbus_timeout_us");
  check_names(error_for(replace_line(shipped(), "modbus.host", "modbus.host = robot.local")),
              "modbus.host");
}

TEST(CheckConfig, RefusesACanInterfaceThisMachineLacks) {
  std::string t = replace_line(shipped(), "fieldbus", "fieldbus = can");
  t = replace_line(t, "can.interface", "can.interface = nosuchcan7");
  check_names(error_for(t), "can.interface");
}

TEST(CheckConfig, RefusesAControlSocketInAMissingFolder) {
  check_names(error_for(replace_line(shipped(), "control_socket",
                                     "control_socket = /nonexistent/dir/safety_mcu.ctl")),
              "control_socket");
}

TEST(CheckConfig, RefusesAValueOutOfRangeAndAnUnknownKeyByName) {
  check_names(error_for(replace_line(shipped(), "hold_time_s", "hold_time_s = 99")), "hold_time_s");
  check_names(error_for(shipped() + "hold_tme_s = 1\n"), "hold_tme_s");
}

TEST_GROUP(CheckConfigProcess){};

TEST(CheckConfigProcess, ValidatesWithoutOpeningTheSocketsItWouldUse) {
  // The configured UDP port is taken and no Modbus server exists: a start would fail on both,
  // the check must not notice either, and must not create the control socket.
  const int taken = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  CHECK_EQUAL(0, bind(taken, reinterpret_cast<sockaddr*>(&a), sizeof a));
  CHECK_EQUAL(0, getsockname(taken, reinterpret_cast<sockaddr*>(&a), &len));
  std::string t =
      replace_line(shipped(), "bind_port", "bind_port = " + std::to_string(ntohs(a.sin_port)));
  t = replace_line(t, "modbus.port", "modbus.port = 1");
  const std::string cfg = make_setup(t, 0600);
  std::string out;
  LONGS_EQUAL(0, run_safety_mcu({"--check-config", cfg}, cfg + ".out", &out));
  CHECK_TRUE_TEXT(out.find("config ok") != std::string::npos, out.c_str());
  CHECK_TRUE_TEXT(out.find("S_p") != std::string::npos, out.c_str());
  struct stat st {};
  CHECK_TRUE(stat((folder_of(cfg) + "/safety_mcu.ctl").c_str(), &st) != 0);
  close(taken);
}

TEST(CheckConfigProcess, ExitsTwoNamingTheFieldOnABrokenFile) {
  const std::string cfg =
      make_setup(replace_line(shipped(), "cycle_period_us", "cycle_period_us = 10"), 0600);
  std::string out;
  LONGS_EQUAL(2, run_safety_mcu({"--check-config", cfg}, cfg + ".out", &out));
  CHECK_TRUE_TEXT(out.find("cycle_period_us") != std::string::npos, out.c_str());
}
