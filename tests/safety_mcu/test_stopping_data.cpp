// The ISO 10218-1 Annex B stopping data file: parsing, errors that name the line and key, the
// envelope over categories, payloads and extensions, and the conservative lookup.
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "hybridcell/safety/kv_text.hpp"
#include "hybridcell/safety/robot_model.hpp"
#include "hybridcell/safety/stopping_data.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::safety;

namespace {

const std::string kRobots = std::string(HC_SOURCE_DIR) + "/config/robots/";

// A one-axis table: STOP 0 and 1, one payload and extension step.
std::string small_table(const std::string& stop1_time = "0.20 0.35 0.50") {
  return "axes = 1\nspeeds_pct = 33 66 100\npayloads_pct = 100\nextensions_pct = 100\n"
         "stop0.a1.p100.e100.time_s = 0.10 0.40 0.45\n"
         "stop0.a1.p100.e100.angle_deg = 5 20 40\n"
         "stop1.a1.p100.e100.time_s = " + stop1_time + "\n"
         "stop1.a1.p100.e100.angle_deg = 6 25 50\n";
}

}  // namespace

TEST_GROUP(StoppingData){};

TEST(StoppingData, TheShippedRobotLoadsItsAnnexBTable) {
  RobotModel m;
  std::string error;
  CHECK_TRUE_TEXT(load_robot_model(kRobots + "kr6r900sixx.robot", &m, &error), error.c_str());
  LONGS_EQUAL(3, m.stopping.axis_count);
  LONGS_EQUAL(3, m.stopping.speed_count);
  DOUBLES_EQUAL(0.66, m.stopping.speed_fraction[1], 1e-12);
  // The envelope is the worst column: STOP 1, full payload and extension, as the robot file's
  // stop1 entry says at 100 % speed.
  DOUBLES_EQUAL(m.stop[1].time_s[0], m.stopping.time_s[0][2], 1e-12);
  DOUBLES_EQUAL(m.stop[1].angle_rad[0], m.stopping.angle_rad[0][2], 1e-12);
}

TEST(StoppingData, KeepsTheLargestTimeOverTheCategories) {
  StoppingTable t;
  std::string error;
  CHECK_TRUE_TEXT(parse_stopping_table(small_table(), 6, &t, &error), error.c_str());
  DOUBLES_EQUAL(0.40, t.time_s[0][1], 1e-12);  // STOP 0 is the slower at 66 %
  DOUBLES_EQUAL(0.50, t.time_s[0][2], 1e-12);  // STOP 1 at 100 %
  DOUBLES_EQUAL(50 * std::numbers::pi / 180, t.angle_rad[0][2], 1e-12);
}

TEST(StoppingData, NamesTheLineAndKeyOfARowThatGetsFasterWithTheSpeed) {
  StoppingTable t;
  std::string error;
  CHECK_FALSE(parse_stopping_table(small_table("0.20 0.35 0.30"), 6, &t, &error));
  STRCMP_CONTAINS("line 7: stop1.a1.p100.e100.time_s", error.c_str());
}

TEST(StoppingData, RefusesAMissingRowAndAnUnknownKey) {
  StoppingTable t;
  std::string error;
  std::string text = small_table();
  text.replace(text.find("stop1.a1.p100.e100.angle_deg"), 4, "stop9");
  CHECK_FALSE(parse_stopping_table(text, 6, &t, &error));
  STRCMP_CONTAINS("stop1.a1.p100.e100.angle_deg", error.c_str());
  CHECK_FALSE(parse_stopping_table(small_table() + "colour = red\n", 6, &t, &error));
  STRCMP_CONTAINS("unknown key 'colour'", error.c_str());
}

TEST(StoppingData, ARobotFileNamingAMissingTableFailsWithItsPath) {
  std::string text, error;
  CHECK_TRUE(read_text_file(kRobots + "kr6r900sixx.robot", &text, &error));
  text.replace(text.find("stopping_data = kr6r900sixx.stopping"), 36,
               "stopping_data = nowhere.stopping");
  const std::string path = "/tmp/hc_stopping_data_test.robot";
  {
    FILE* f = std::fopen(path.c_str(), "w");
    CHECK_TRUE(f != nullptr);
    std::fputs(text.c_str(), f);
    std::fclose(f);
  }
  RobotModel m;
  CHECK_FALSE(load_robot_model(path, &m, &error));
  STRCMP_CONTAINS("/tmp/nowhere.stopping", error.c_str());
  std::remove(path.c_str());
}

TEST(StoppingData, LookupIsNeverBelowTheTableAtOrBelowTheSpeed) {
  StoppingTable t;
  std::string error;
  CHECK_TRUE(parse_stopping_table(small_table(), 6, &t, &error));
  std::mt19937 rng(99);
  std::printf("\n[StoppingData] seed 99\n");
  std::uniform_real_distribution<double> u(0, 1.2);
  for (int i = 0; i < 2000; ++i) {
    const double p = u(rng);
    const double time = table_stopping_time_s(t, 0, p, 0.03);
    for (std::size_t k = 0; k < t.speed_count; ++k) {
      if (t.speed_fraction[k] <= p) CHECK_TRUE(time >= t.time_s[0][k]);
    }
  }
  DOUBLES_EQUAL(0.40, table_stopping_time_s(t, 0, 0.66, 0.03), 1e-12);  // a table point
  DOUBLES_EQUAL(0.60, table_stopping_time_s(t, 0, 1.2, 0.03), 1e-12);   // beyond: scaled
  DOUBLES_EQUAL(0.0, table_stopping_time_s(t, 1, 0.5, 0.03), 1e-12);    // no such axis
}
