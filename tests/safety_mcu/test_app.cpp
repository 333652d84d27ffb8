// safety_mcu's configuration and start-up refusals: parsed in process, and the real executable
// started with bad files (exit status 2 and a message naming the problem).
#include <unistd.h>

#include <string>

#include "app_config.hpp"
#include "app_test_files.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::safety;
using namespace hybridcell::safety::test;

namespace {

// Runs safety_mcu on `config` for 0.2 s, returns its exit status and what it printed.
int run_safety_mcu(const std::string& config, std::string* output) {
  return test::run_safety_mcu({"--config", config, "--run-for", "0.2"}, config + ".out", output);
}

}  // namespace

TEST_GROUP(AppConfig){};

TEST(AppConfig, LoadsTheShippedConfigurationWithItsRobot) {
  app::AppConfig c;
  std::string error;
  CHECK_TRUE_TEXT(
      app::parse_app_config(shipped(), std::string(HC_SOURCE_DIR) + "/config", &c, &error),
      error.c_str());
  LONGS_EQUAL(4000, c.cycle_period_us);
  LONGS_EQUAL(6, c.robot.joint_count);
  CHECK_FALSE(c.monitor.tri_modal);
  LONGS_EQUAL(500'000, c.monitor.hold_time_us);
  // safety_mcu's share of the reaction time: the larger of two cycles plus the fieldbus
  // transaction (9.5 ms) and the controller's 8 ms watchdog plus a cycle (12 ms).
  DOUBLES_EQUAL(0.008 + 0.004, c.monitor.rollout.extra_reaction_s, 1e-12);
  LONGS_EQUAL(8'000, c.monitor.max_write_gap_us);  // the command in force at most T_r's share old
}

TEST(AppConfig, AddsACyclePerToleratedLinkErrorToTheReactionTime) {
  app::AppConfig c;
  std::string error;
  const std::string t = replace_line(shipped(), "max_consecutive_link_errors",
                                     "max_consecutive_link_errors = 4");
  CHECK_TRUE_TEXT(app::parse_app_config(t, std::string(HC_SOURCE_DIR) + "/config", &c, &error),
                  error.c_str());
  DOUBLES_EQUAL(2 * 0.004 + 0.0015 + 3 * 0.004, c.monitor.rollout.extra_reaction_s, 1e-12);
}

TEST(AppConfig, ParsesTheSpeedScalingModeAndItsKeys) {
  app::AppConfig c;
  std::string error;
  CHECK_TRUE(app::parse_app_config(shipped(), std::string(HC_SOURCE_DIR) + "/config", &c, &error));
  CHECK_FALSE(c.monitor.speed_scaling);  // the shipped mode stays bimodal for now
  DOUBLES_EQUAL(0.1, c.monitor.scaling.min_fraction, 1e-12);
  DOUBLES_EQUAL(0.25, c.monitor.scaling.override_ramp_s, 1e-12);
  std::string t = replace_line(shipped(), "mode", "mode = scaling");
  t = replace_line(t, "scaling_min_fraction", "scaling_min_fraction = 0.2");
  t = replace_line(t, "scaling_rise_per_s", "scaling_rise_per_s = 0.8");
  CHECK_TRUE_TEXT(app::parse_app_config(t, std::string(HC_SOURCE_DIR) + "/config", &c, &error),
                  error.c_str());
  CHECK_TRUE(c.monitor.speed_scaling);
  CHECK_FALSE(c.monitor.tri_modal);
  DOUBLES_EQUAL(0.2, c.monitor.scaling.min_fraction, 1e-12);
  DOUBLES_EQUAL(0.8, c.monitor.scaling.rise_per_s, 1e-12);
  const std::string bad = replace_line(shipped(), "mode", "mode = scaled");
  CHECK_FALSE(app::parse_app_config(bad, std::string(HC_SOURCE_DIR) + "/config", &c, &error));
  CHECK_TRUE(error.find("'mode'") != std::string::npos);
}

TEST(AppConfig, AppliesTheCellPlacementOfTheRobotBase) {
  app::AppConfig c;
  std::string error;
  const std::string t =
      replace_line(shipped(), "robot_base.position_m", "robot_base.position_m = 1.5 -0.5 0.8");
  CHECK_TRUE_TEXT(app::parse_app_config(t, std::string(HC_SOURCE_DIR) + "/config", &c, &error),
                  error.c_str());
  DOUBLES_EQUAL(1.5, c.robot.base_position.x(), 1e-12);
  DOUBLES_EQUAL(0.8, c.robot.base_position.z(), 1e-12);
}

TEST(AppConfig, NamesTheFieldOfEveryKindOfBadValue) {
  const std::string base = shipped();
  const std::string dir = std::string(HC_SOURCE_DIR) + "/config";
  struct Case {
    const char* key;
    const char* line;
    const char* expect;
  };
  const Case cases[] = {
      {"cycle_period_us", "cycle_period_us = 10", "cycle_period_us"},
      {"time_base", "time_base = gps", "time_base"},
      {"fieldbus", "fieldbus = profibus", "'fieldbus' must be 'modbus' or 'can'"},
      {"mode", "mode = quadmodal", "'mode'"},
      {"human_speed_m_s", "human_speed_m_s = 1.0", "human_speed_m_s"},
      {"hold_time_s", "hold_time_s = abc", "hold_time_s"},
      {"bind_port", "bind_port = 70000", "bind_port"},
      {"rollout_intervals", "rollout_intervals = 2.5", "rollout_intervals"},
      {"robot_file", "robot_file = robots/none.robot", "robot_file"},
  };
  for (const Case& c : cases) {
    app::AppConfig out;
    std::string error;
    CHECK_FALSE(app::parse_app_config(replace_line(base, c.key, c.line), dir, &out, &error));
    CHECK_TRUE_TEXT(error.find(c.expect) != std::string::npos, error.c_str());
  }
  app::AppConfig out;
  std::string error;
  CHECK_FALSE(app::parse_app_config(base + "hold_time = 1\n", dir, &out, &error));
  CHECK_TRUE_TEXT(error.find("unknown key 'hold_time'") != std::string::npos, error.c_str());
}

TEST(AppConfig, RequiresAKeyFileUnlessUnauthenticatedIsAllowedExplicitly) {
  const std::string dir = std::string(HC_SOURCE_DIR) + "/config";
  std::string t = replace_line(shipped(), "key_file", "# no key");
  app::AppConfig out;
  std::string error;
  CHECK_FALSE(app::parse_app_config(t, dir, &out, &error));
  CHECK_TRUE_TEXT(error.find("key_file") != std::string::npos, error.c_str());
  CHECK_TRUE(app::parse_app_config(t + "allow_unauthenticated = true\n", dir, &out, &error));
}

TEST_GROUP(SafetyMcuProcess){};

TEST(SafetyMcuProcess, ExitsWithAMessageNamingABadField) {
  const std::string cfg =
      make_setup(replace_line(shipped(), "hold_time_s", "hold_time_s = -3"), 0600);
  std::string out;
  LONGS_EQUAL(2, run_safety_mcu(cfg, &out));
  CHECK_TRUE_TEXT(out.find("'hold_time_s' = -3 is outside") != std::string::npos, out.c_str());
}

TEST(SafetyMcuProcess, RefusesToStartWithAKeyFileReadableByOthers) {
  const std::string cfg = make_setup(shipped(), 0644);
  std::string out;
  LONGS_EQUAL(2, run_safety_mcu(cfg, &out));
  CHECK_TRUE_TEXT(out.find("accessible by group or others") != std::string::npos, out.c_str());
}

TEST(SafetyMcuProcess, RefusesAKeyFileThatIsNotHex) {
  const std::string cfg = make_setup(shipped(), 0600);
  write_file(cfg.substr(0, cfg.rfind('/')) + "/key", "not a key\n", 0600);
  std::string out;
  LONGS_EQUAL(2, run_safety_mcu(cfg, &out));
  CHECK_TRUE_TEXT(out.find("key") != std::string::npos, out.c_str());
}

TEST(SafetyMcuProcess, FailsClearlyWhenTheRobotLinkNeverAnswers) {
  // Nothing listens on this Modbus port: the process must not run without a robot state.
  std::string t = replace_line(shipped(), "modbus.port", "modbus.port = 1");
  t = replace_line(t, "bind_port", "bind_port = " + std::to_string(40000 + getpid() % 20000));
  const std::string cfg = make_setup(t, 0600);
  std::string out;
  const int rc = run_safety_mcu(cfg, &out);
  LONGS_EQUAL(2, rc);
  CHECK_TRUE_TEXT(
      out.find("robot link") != std::string::npos || out.find("not available") != std::string::npos,
      out.c_str());
}
