// The worker's reading of the display: state messages, malformed ones, correction lines.
#include <cmath>
#include <string>

#include "hybridcell/world/display_view.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::world;

namespace {
const char* kState = R"({"schema":"hybridcell-display/1","type":"state","sequence":7,
  "instruction":{"step":4,"step_count":22,"text":"Place MAIN FAN on ASSEMBLY TABLE","part_name":"MAIN FAN",
                 "kind":"place_intake","place":{"position_m":[1.3,-0.35,0.8],"quaternion_wxyz":[1,0,0,0]},
                 "confirm_id":""},
  "assembled":[{"name":"FRONT SHROUD SAFETY","mesh_url":"","pose":{"position_m":[1.35,0.35,0.8],"quaternion_wxyz":[1,0,0,0]}}],
  "alerts":[{"severity":"alarm","id":"a1","text":"WRONG PART: return THIRD COMPRESSOR to the bin"}],
  "pose_correction":"","pose_corrections":[],
  "safety":{"mode":"STOP"},"top_view":{"robot_links":[[[1.9,0],[1.5,0.1]]]}})";
}  // namespace

TEST_GROUP(DisplayView){};

TEST(DisplayView, ReadsTheInstructionItsPlacePoseAndTheAlerts) {
  DisplayView v;
  std::string error;
  CHECK_TRUE(parse_display_view(kState, &v, &error));
  CHECK(v.kind == StepKind::kPlace);
  STRCMP_EQUAL("cp2", v.destination.c_str());
  STRCMP_EQUAL("MAIN FAN", v.part_name.c_str());
  CHECK_TRUE(v.place_pose.has_value());
  DOUBLES_EQUAL(-0.35, v.place_pose->translation.y(), 1e-12);
  LONGS_EQUAL(1, v.alerts.size());
  STRCMP_EQUAL("alarm", v.alerts[0].severity.c_str());
  LONGS_EQUAL(1, v.assembled.size());
  LONGS_EQUAL(4, v.robot_links_flat.size());
  STRCMP_EQUAL("STOP", v.safety_mode.c_str());
}

TEST(DisplayView, RefusesMalformedMessagesWithAReason) {
  DisplayView v;
  std::string error;
  CHECK_FALSE(parse_display_view("{not json", &v, &error));
  CHECK(error.find("not JSON") != std::string::npos);
  CHECK_FALSE(parse_display_view(R"({"schema":"hybridcell-display/1","type":"control_refused"})", &v, &error));
  CHECK_FALSE(parse_display_view(R"({"schema":"other/2","type":"state"})", &v, &error));
  CHECK(error.find("schema") != std::string::npos);
  CHECK_FALSE(parse_display_view(R"({"schema":"hybridcell-display/1","type":"state","instruction":[1,2]})", &v, &error));
  CHECK_FALSE(parse_display_view(R"({"schema":"hybridcell-display/1","type":"state","instruction":{"step":"four"}})", &v, &error));
}

TEST(DisplayView, IgnoresAnAbsurdPlacePose) {
  DisplayView v;
  std::string error;
  std::string s = kState;
  s.replace(s.find("[1.3,-0.35,0.8]"), 15, "[1e9,-0.35,0.8]");
  CHECK_TRUE(parse_display_view(s, &v, &error));
  CHECK_FALSE(v.place_pose.has_value());
}

TEST(DisplayView, TakesTheKindFromTheTextWhenTheFieldIsEmpty) {
  CHECK(kind_from_text("Pick up MAIN FAN") == StepKind::kPick);
  CHECK(kind_from_text("Place MAIN FAN on ASSEMBLY TABLE") == StepKind::kPlace);
  CHECK(kind_from_text("Secure REAR BEARING on the REAR SHAFT by hand") == StepKind::kFinish);
  CHECK(kind_from_text("Wait while the robot assembles SHROUD") == StepKind::kWait);
  CHECK(kind_from_text("Return THIRD COMPRESSOR to the bin") == StepKind::kReturn);
}

TEST_GROUP(Corrections){};

TEST(Corrections, ARotationLineTurnsAboutTheVerticalInTheStatedSense) {
  Correction c;
  CHECK_TRUE(parse_corrections("rotate 90 degrees about the vertical axis (counter-clockwise seen from above)",
                               Eigen::Vector3d::UnitX(), &c));
  DOUBLES_EQUAL(M_PI / 2, c.yaw_rad, 1e-12);
  CHECK_TRUE(parse_corrections("rotate 45 degrees about the vertical axis (clockwise seen from above)",
                               Eigen::Vector3d::UnitX(), &c));
  DOUBLES_EQUAL(-M_PI / 4, c.yaw_rad, 1e-12);
}

TEST(Corrections, MoveLinesShiftTowardTheRobotAndToTheSides) {
  Correction c;
  // The robot is at -y of the part here: "toward the robot" is -y, "left" (facing it) is +x.
  CHECK_TRUE(parse_corrections("move 3 cm toward the robot\nmove 2 cm to the left", -Eigen::Vector3d::UnitY(), &c));
  DOUBLES_EQUAL(0.02, c.shift_m.x(), 1e-12);
  DOUBLES_EQUAL(-0.03, c.shift_m.y(), 1e-12);
  LONGS_EQUAL(2, c.understood.size());
  CHECK_TRUE(parse_corrections("move 4 cm away from the robot; move 1 cm to the right", Eigen::Vector3d::UnitX(), &c));
  DOUBLES_EQUAL(-0.04, c.shift_m.x(), 1e-12);
  DOUBLES_EQUAL(-0.01, c.shift_m.y(), 1e-12);
}

TEST(Corrections, TextWithoutAnyKnownPhraseIsNotActedOn) {
  Correction c;
  CHECK_FALSE(parse_corrections("make it nicer", Eigen::Vector3d::UnitX(), &c));
  CHECK_TRUE(parse_corrections("turn the part upside down", Eigen::Vector3d::UnitX(), &c));
  CHECK_TRUE(c.flip);
}
