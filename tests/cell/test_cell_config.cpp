#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "hybridcell/cell/cell_config.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::cell;

namespace {

const std::string kSim = std::string(HC_SOURCE_DIR) + "/config/cell/jet_engine_sim.json";

nlohmann::json shipped() {
  std::ifstream in(kSim);
  return nlohmann::json::parse(in);
}

// Parses `j` as if it were the shipped file (same folder, so relative paths resolve) and returns
// the error message, or "" when it loads.
std::string error_of(const nlohmann::json& j) {
  try {
    (void)parse_cell_config(j.dump(), kSim);
  } catch (const CellConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_GROUP(CellConfig){};

TEST(CellConfig, LoadsTheShippedSimulatedCell) {
  const CellConfig c = load_cell_config(kSim);
  DOUBLES_EQUAL(1.9, c.robot_base_m.x(), 1e-12);
  DOUBLES_EQUAL(180, c.robot_base_rpy_deg.z(), 1e-12);
  STRCMP_EQUAL("bin", c.cp1.role.c_str());
  STRCMP_EQUAL("robot_intake", c.cp2.role.c_str());
  LONGS_EQUAL(30300, c.endpoints.scan.port);
  LONGS_EQUAL(6, c.home_q_rad.size());
  CHECK(c.timings.human_step_confirm_s > 0);  // fallback if the simulated worker's tap is lost
}

TEST(CellConfig, LoadsTheHardwareCellWithTheSameLayout) {
  const CellConfig hw = load_cell_config(std::string(HC_SOURCE_DIR) + "/config/cell/jet_engine_hw.json");
  const CellConfig sim = load_cell_config(kSim);
  STRCMP_EQUAL("openni2", hw.cp1.sensors.front().source.c_str());
  STRCMP_EQUAL("kuka_krc4", hw.robot_kind.c_str());
  CHECK(hw.robot_base_m.isApprox(sim.robot_base_m));
  CHECK(hw.cp2.anchor_m.isApprox(sim.cp2.anchor_m));
  DOUBLES_EQUAL(0, hw.timings.human_step_confirm_s, 0);  // a person confirms on the screen
}

TEST(CellConfig, LoadsTheHardwareCellsConfirmButtonAndNoneForTheSimulatedCell) {
  const CellConfig hw =
      load_cell_config(std::string(HC_SOURCE_DIR) + "/config/cell/jet_engine_hw.json");
  CHECK_TRUE(hw.confirm_button.enabled);
  STRCMP_EQUAL("192.168.10.40", hw.confirm_button.modbus.host.c_str());
  LONGS_EQUAL(502, hw.confirm_button.modbus.port);
  LONGS_EQUAL(0, hw.confirm_button.discrete_input);
  CHECK_FALSE(load_cell_config(kSim).confirm_button.enabled);
}

TEST(CellConfig, RefusesAConfirmButtonWithoutAModuleOrWithABadInput) {
  auto j = shipped();
  j["confirm_button"] = {{"discrete_input", 3}};
  STRCMP_CONTAINS("confirm_button.modbus: missing", error_of(j).c_str());
  j["confirm_button"] = {{"modbus", "10.0.0.5:502"}, {"discrete_input", -1}};
  STRCMP_CONTAINS("confirm_button.discrete_input", error_of(j).c_str());
  j["confirm_button"] = {{"modbus", "10.0.0.5:502"}, {"unit_id", 0}};
  STRCMP_CONTAINS("confirm_button.unit_id", error_of(j).c_str());
  j["confirm_button"] = "10.0.0.5:502";
  STRCMP_CONTAINS("confirm_button: must be an object", error_of(j).c_str());
}

TEST(CellConfig, NamesTheFileWhenItIsMissing) {
  try {
    (void)load_cell_config("/nonexistent/cell.json");
    FAIL("no error");
  } catch (const CellConfigError& e) {
    STRCMP_CONTAINS("/nonexistent/cell.json", e.what());
  }
}

TEST(CellConfig, RefusesTextThatIsNotJson) {
  try {
    (void)parse_cell_config("{ \"format\": ", kSim);
    FAIL("no error");
  } catch (const CellConfigError& e) {
    STRCMP_CONTAINS("not valid JSON", e.what());
  }
}

// Found by the cell_config fuzz target in its first ctest run: nlohmann throws out_of_range, not
// parse_error, for a number beyond a double, and it escaped as an unnamed exception.
TEST(CellConfig, RefusesANumberTooLargeForADoubleAsNotValidJson) {
  auto j = shipped();
  std::string text = j.dump();
  text.replace(text.find("\"table\":{"), 9, "\"table\":{\"big\":1e99999,");
  try {
    (void)parse_cell_config(text, kSim);
    FAIL("no error");
  } catch (const CellConfigError& e) {
    STRCMP_CONTAINS("not valid JSON", e.what());
    STRCMP_CONTAINS("number overflow", e.what());
  }
}

TEST(CellConfig, NamesTheKeyPathOfAMissingKey) {
  auto j = shipped();
  j["robot"].erase("base_position_m");
  STRCMP_CONTAINS("robot.base_position_m: missing", error_of(j).c_str());
}

TEST(CellConfig, NamesTheKeyPathOfAWrongType) {
  auto j = shipped();
  j["fixture"]["yaw_deg"] = "zero";
  STRCMP_CONTAINS("fixture.yaw_deg: must be a number", error_of(j).c_str());
}

TEST(CellConfig, NamesTheElementOfANonFiniteVector) {
  auto j = shipped();
  j["table"]["center_m"][1] = 1e300;
  STRCMP_CONTAINS("table.center_m[1]", error_of(j).c_str());
}

TEST(CellConfig, RefusesARegionWhoseMinimumIsAboveItsMaximum) {
  auto j = shipped();
  j["control_points"][0]["region_min_m"][0] = 5.0;
  STRCMP_CONTAINS("control_points[0].region_min_m", error_of(j).c_str());
}

TEST(CellConfig, RefusesAPortOutsideTheValidRange) {
  auto j = shipped();
  j["endpoints"]["motion"] = "127.0.0.1:70000";
  STRCMP_CONTAINS("endpoints.motion", error_of(j).c_str());
  j["endpoints"]["motion"] = "no-port";
  STRCMP_CONTAINS("endpoints.motion", error_of(j).c_str());
}

TEST(CellConfig, RefusesAnIntakeThatIsNotOnTheRobotsTable) {
  auto j = shipped();
  j["control_points"][1]["place_m"] = {0.0, 0.0, 0.8};
  STRCMP_CONTAINS("place_m", error_of(j).c_str());
}

TEST(CellConfig, RefusesAMissingManifestFile) {
  auto j = shipped();
  j["manifest"] = "no/such/manifest.json";
  STRCMP_CONTAINS("manifest: no such file", error_of(j).c_str());
}

TEST(CellConfig, RefusesAnUnknownDepthSource) {
  auto j = shipped();
  j["control_points"][0]["sensors"][1]["source"] = "webcam";
  STRCMP_CONTAINS("control_points[0].sensors[1].source", error_of(j).c_str());
}

TEST(CellConfig, RefusesAControlPointWithBothOneSensorAndASensorList) {
  auto j = shipped();
  j["control_points"][0]["sensor"] = j["control_points"][0]["sensors"][0];
  STRCMP_CONTAINS("exactly one of \"sensor\" and \"sensors\"", error_of(j).c_str());
}

TEST(CellConfig, RefusesAnEmptySensorList) {
  auto j = shipped();
  j["control_points"][0]["sensors"] = nlohmann::json::array();
  STRCMP_CONTAINS("control_points[0].sensors", error_of(j).c_str());
}

TEST(CellConfig, RefusesATimingOutOfRange) {
  auto j = shipped();
  j["timings"]["robot_plan_period_s"] = 1.0;  // safety_mcu needs >= 5 Hz
  STRCMP_CONTAINS("timings.robot_plan_period_s", error_of(j).c_str());
}

TEST(CellConfig, IgnoresKeysItDoesNotKnow) {
  auto j = shipped();
  j["world"] = {{"anything", 1}};
  STRCMP_EQUAL("", error_of(j).c_str());
}

// Found by the cell_config fuzz target's contract (fuzz/cell_config_fuzz.cpp): each of these
// used to load, then either ran with a value the user did not write or stopped the robot driver
// after the cell had started.
TEST(CellConfig, RefusesMoreHomeAnglesThanTheRobotDriverCanHold) {
  auto j = shipped();
  for (int i = 0; i < 2; ++i) j["robot"]["home_q_rad"].push_back(0.0);  // 8 angles
  STRCMP_CONTAINS("robot.home_q_rad: must be an array of 1..7 angles", error_of(j).c_str());
}

TEST(CellConfig, RefusesTimingsThatAreNotAnObject) {
  auto j = shipped();
  j["timings"] = 5;  // was ignored: every timing silently took its default
  STRCMP_CONTAINS("timings: must be an object", error_of(j).c_str());
}

TEST(CellConfig, RefusesACountThatIsNotAWholeNumber) {
  auto j = shipped();
  j["timings"]["scan_frames"] = 2.5;  // was cut to 2
  STRCMP_CONTAINS("timings.scan_frames: must be a whole number", error_of(j).c_str());
  j = shipped();
  j["control_points"][0]["decision"]["agree_scans"] = 1.5;
  STRCMP_CONTAINS("control_points[0].decision.agree_scans: must be a whole number", error_of(j).c_str());
}

TEST(CellConfig, AvoidsPeopleUnlessTheCellFileSwitchesItOffAndRefusesAnyOtherWord) {
  CHECK(load_cell_config(kSim).avoid_people);
  auto j = shipped();
  j["robot"]["avoid_people"] = "maybe";
  STRCMP_CONTAINS("robot.avoid_people must be \"on\" or \"off\", got \"maybe\"",
                  error_of(j).c_str());
}
