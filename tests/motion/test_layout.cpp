// The cell config reader: the shipped layout, and clear messages naming the bad key.
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "hybridcell/motion/cell_layout.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;

namespace {

std::string write_temp(const std::string& text) {
  char name[] = "/tmp/hc_motion_layout_XXXXXX";
  const int fd = mkstemp(name);
  if (fd >= 0) close(fd);
  std::ofstream(name) << text;
  return name;
}

std::string shipped() {
  std::ifstream in(HC_SOURCE_DIR "/config/cell/jet_engine_sim.json");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string load_error(const std::string& text) {
  const std::string path = write_temp(text);
  motion::CellLayout l;
  std::string err;
  CHECK_FALSE(motion::load_cell_layout(path, &l, &err));
  std::remove(path.c_str());
  return err;
}

}  // namespace

TEST_GROUP(CellLayout){};

TEST(CellLayout, ReadsTheShippedJetEngineCell) {
  motion::CellLayout l;
  std::string err;
  CHECK_TEXT(motion::load_cell_layout(HC_SOURCE_DIR "/config/cell/jet_engine_sim.json", &l, &err),
             err.c_str());
  DOUBLES_EQUAL(1.9, l.base_position_m.x(), 1e-12);
  DOUBLES_EQUAL(180.0, l.base_rpy_deg.z(), 1e-12);
  LONGS_EQUAL(6, l.home_joint_count);
  DOUBLES_EQUAL(0.8, l.fixture_pose.translation().z(), 1e-12);
  DOUBLES_EQUAL(-0.35, l.cp2_place_m.y(), 1e-12);
  CHECK(l.manifest_path.find("data/jet_engine/manifest.json") != std::string::npos);
  CHECK(l.robot_path.find("config/robots/kr6r900sixx.robot") != std::string::npos);
}

TEST(CellLayout, PlacesTheRobotBaseFromTheLayout) {
  motion::CellLayout l;
  l.base_position_m = {1.9, 0.0, 0.8};
  l.base_rpy_deg = {0, 0, 180};
  safety::RobotModel m;
  motion::apply_base(l, &m);
  DOUBLES_EQUAL(0.8, m.base_position.z(), 1e-12);
  DOUBLES_EQUAL(-1.0, (m.base_rotation * Eigen::Vector3d::UnitX()).x(), 1e-12);
}

TEST(CellLayout, NamesTheKeyOfAMalformedValue) {
  std::string text = shipped();
  const std::string key = "\"base_position_m\": [";
  const auto at = text.find(key);
  CHECK(at != std::string::npos);
  text.replace(at, key.size(), "\"base_position_m\": [\"high\", ");
  const std::string err = load_error(text);
  CHECK_TEXT(err.find("robot.base_position_m: expected 3 numbers") != std::string::npos,
             err.c_str());
}

TEST(CellLayout, NamesAMissingControlPoint2) {
  std::string text = shipped();
  const auto at = text.find("\"cp2\"");
  CHECK(at != std::string::npos);
  text.replace(at, 5, "\"cpX\"");
  const std::string err = load_error(text);
  CHECK_TEXT(err.find("control_points") != std::string::npos, err.c_str());
}

TEST(CellLayout, RejectsBrokenJsonAndAMissingFile) {
  CHECK(load_error("{ \"robot\": ").find("not valid JSON") != std::string::npos);
  motion::CellLayout l;
  std::string err;
  CHECK_FALSE(motion::load_cell_layout("/nonexistent/cell.json", &l, &err));
  CHECK(err.find("cannot open") != std::string::npos);
}
