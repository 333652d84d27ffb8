// The parts of the simulated cell: bin layout, the worker's and the robot's operations, and
// that nothing is ever invented.
#include <string>

#include "hybridcell/world/parts_world.hpp"
#include "world_fixture.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::world;

TEST_GROUP(PartsWorld){};

TEST(PartsWorld, LaysEveryManifestPartOutInTheBinWithoutOverlap) {
  const PartsWorld w(test::shipped_config(), 3);
  const std::vector<PartState> parts = w.snapshot();
  LONGS_EQUAL(12, parts.size());  // 11 product parts and the THIRD COMPRESSOR look-alike
  for (std::size_t i = 0; i < parts.size(); ++i) {
    CHECK(parts[i].where == Where::kBin);
    const parts::Box bi = parts::bounding_box(parts::transformed(parts[i].mesh->vertices, parts[i].pose));
    DOUBLES_EQUAL(test::shipped_config().cp1.surface_m.z(), bi.min.z(), 1e-9);  // resting on the bin top
    for (std::size_t j = i + 1; j < parts.size(); ++j) {
      const parts::Box bj = parts::bounding_box(parts::transformed(parts[j].mesh->vertices, parts[j].pose));
      const double d = (bi.center() - bj.center()).head<2>().norm();
      CHECK(d > 0.5 * (bi.size().head<2>().maxCoeff() + bj.size().head<2>().maxCoeff()) * 0.7);
    }
  }
}

TEST(PartsWorld, NeverMovesAPartThatIsNotWhereTheOperationNeedsIt) {
  PartsWorld w(test::shipped_config(), 3);
  std::string error;
  CHECK_FALSE(w.take("FLUX CAPACITOR", &error));
  CHECK(error.find("no part") != std::string::npos);
  CHECK_FALSE(w.put_at_cp2("MAIN FAN", *w.cp2_default_pose("MAIN FAN"), &error));  // not in the hand
  CHECK_FALSE(w.robot_take("MAIN FAN", &error));                                     // not at cp2
  CHECK_FALSE(w.robot_assemble("MAIN FAN", &error));                                 // in the bin
  CHECK(w.find("MAIN FAN")->where == Where::kBin);
  CHECK_TRUE(w.take("MAIN FAN", &error));
  CHECK_FALSE(w.take("SHROUD", &error));  // one part in the hand at a time
  CHECK(error.find("already holds") != std::string::npos);
}

TEST(PartsWorld, FollowsAPartFromTheBinThroughControlPoint2IntoTheAssembly) {
  std::vector<std::string> events;
  PartsWorld w(test::shipped_config(), 3, [&](const std::string& kind, const PartState& p, const std::string&) {
    events.push_back(kind + ":" + p.name);
  });
  std::string error;
  CHECK_TRUE(w.take("SHROUD", &error));
  STRCMP_EQUAL("SHROUD", w.held()->c_str());
  const parts::Similarity at = *w.cp2_default_pose("SHROUD");
  CHECK_TRUE(w.put_at_cp2("SHROUD", at, &error));
  CHECK_FALSE(w.held().has_value());
  CHECK_TRUE(w.robot_take("SHROUD", &error));
  CHECK(w.find("SHROUD")->where == Where::kGripper);
  CHECK_TRUE(w.robot_assemble("SHROUD", &error));
  const PartState s = *w.find("SHROUD");
  CHECK(s.where == Where::kFixture);
  CHECK((s.pose.translation - w.assembled_pose("SHROUD")->translation).norm() < 1e-12);
  LONGS_EQUAL(4, events.size());
  STRCMP_EQUAL("taken:SHROUD", events[0].c_str());
  STRCMP_EQUAL("assembled:SHROUD", events[3].c_str());
}

TEST(PartsWorld, ACorrectionTurnsThePartAboutItsCentreAndKeepsItOnTheTable) {
  PartsWorld w(test::shipped_config(), 3);
  std::string error;
  CHECK_TRUE(w.take("FRONT SHAFT", &error));
  CHECK_TRUE(w.put_at_cp2("FRONT SHAFT", *w.cp2_default_pose("FRONT SHAFT"), &error));
  const Eigen::Vector3d before = w.centre_of(*w.find("FRONT SHAFT"));
  const Eigen::Matrix3d quarter = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  CHECK_TRUE(w.adjust_at_cp2("FRONT SHAFT", quarter, Eigen::Vector3d(0.03, 0, 0), &error));
  const PartState after = *w.find("FRONT SHAFT");
  CHECK((w.centre_of(after) - before - Eigen::Vector3d(0.03, 0, 0)).norm() < 1e-9);
  CHECK((after.pose.rotation - quarter).norm() < 1e-9);
  const parts::Box b = parts::bounding_box(parts::transformed(after.mesh->vertices, after.pose));
  DOUBLES_EQUAL(test::shipped_config().cp2.surface_m.z(), b.min.z(), 1e-9);
}

TEST(PartsWorld, AReturnedPartGoesBackToItsSlot) {
  PartsWorld w(test::shipped_config(), 3);
  std::string error;
  const parts::Similarity slot = w.find("THIRD COMPRESSOR")->pose;
  CHECK_TRUE(w.take("THIRD COMPRESSOR", &error));
  CHECK_TRUE(w.return_to_bin("THIRD COMPRESSOR", &error));
  const PartState p = *w.find("THIRD COMPRESSOR");
  CHECK(p.where == Where::kBin);
  CHECK((p.pose.translation - slot.translation).norm() < 1e-12);
}

TEST_GROUP(WorldConfig){};

namespace {

// Loads a copy of the shipped config with the first `from` replaced by `to`; the error, or "".
std::string error_of_edit(const std::string& from, const std::string& to) {
  const std::string dir = std::string(HC_SOURCE_DIR) + "/config/cell/";
  const std::string path = "/tmp/hc_world_bad_config.json";
  std::string text;
  {
    std::FILE* f = std::fopen((dir + "jet_engine_sim.json").c_str(), "rb");
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
    std::fclose(f);
  }
  const std::size_t at = text.find(from);
  CHECK_TRUE_TEXT(at != std::string::npos, from.c_str());
  text.replace(at, from.size(), to);
  // Relative paths in the copy must still resolve: point them at the shipped folder.
  for (std::size_t p; (p = text.find("\"../")) != std::string::npos;) text.replace(p, 4, "\"" + dir + "../");
  std::FILE* f = std::fopen(path.c_str(), "wb");
  std::fwrite(text.data(), 1, text.size(), f);
  std::fclose(f);
  try {
    (void)load_world_config(path);
  } catch (const WorldConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(WorldConfig, NamesTheKeyPathOfABadValue) {
  CHECK(error_of_edit("\"place_m\"", "\"plaice_m\"").find("control_points[1].place_m: missing") != std::string::npos);
  try {
    (void)load_world_config("/nonexistent/cell.json");
    FAIL("a missing file loaded");
  } catch (const WorldConfigError& e) {
    CHECK(std::string(e.what()).find("cannot open") != std::string::npos);
  }
}

TEST(WorldConfig, RefusesADepthSensorLookingStraightDown) {
  // look_at() takes +z as the image's up, so a vertical view has no image axes.
  const std::string e = error_of_edit("\"look_at_m\": [\n            -1.2,\n            0.56,", "\"look_at_m\": [\n            -1.2,\n            0.53,");
  CHECK_TRUE_TEXT(e.find("control_points[0].sensors[0].look_at_m: straight below") != std::string::npos, e.c_str());
}

TEST(WorldConfig, RefusesAControlPointWithBothOneSensorAndASensorList) {
  const std::string e = error_of_edit("\"sensors\": [", "\"sensor\": {\"position_m\": [0, 0, 2], \"look_at_m\": [0, 1, 0]},\n\"sensors\": [");
  CHECK_TRUE_TEXT(e.find("exactly one of") != std::string::npos, e.c_str());
}
