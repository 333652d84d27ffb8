// Geometry the planner must refuse, with the reason named, instead of planning it or blaming
// "no path found" (issue 23): parts overlapping in the assembled pose, a part entirely inside
// another, and, with strict checking, any mesh warning.
#include "hybridcell/planning/planner.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::planning;

namespace {

Eigen::Isometry3d at(double x, double y, double z) {
  return Eigen::Isometry3d(Eigen::Translation3d(x, y, z));
}

// A base plate 0.2 x 0.2 x 0.02 m with its top at z = 0, and one more box part "BOX".
Manifest plate_and_box(const Eigen::Vector3d& half, const Eigen::Isometry3d& pose) {
  Manifest m;
  m.source = "test.json";
  m.name = "plate and box";
  PartSpec plate;
  plate.name = "PLATE";
  plate.mesh_file = "plate.stl";
  plate.mesh = make_box({0.1, 0.1, 0.01}, at(0, 0, -0.01));
  PartSpec box;
  box.name = "BOX";
  box.mesh_file = "box.stl";
  box.mesh = make_box(half, Eigen::Isometry3d::Identity());
  box.pose = pose;
  m.parts = {plate, box};
  m.base = "PLATE";
  return m;
}

const GeometryIssue* find_kind(const PlanResult& r, const std::string& kind) {
  for (const GeometryIssue& i : r.issues) {
    if (i.kind == kind) return &i;
  }
  return nullptr;
}

}  // namespace

TEST_GROUP(GeometryRefusal){};

TEST(GeometryRefusal, ABoxRestingOnThePlatePlansWithoutFindings) {
  const Manifest m = plate_and_box({0.02, 0.02, 0.02}, at(0, 0, 0.02));
  Planner planner(m, config_from(m));
  const PlanResult r = planner.plan();
  CHECK_TEXT(r.status == PlanStatus::kComplete, r.message.c_str());
  LONGS_EQUAL(0, r.issues.size());
}

TEST(GeometryRefusal, PartsOverlappingInTheAssembledPoseAreRefusedNamingBoth) {
  const Manifest m = plate_and_box({0.02, 0.02, 0.02}, at(0, 0, 0.01));  // 10 mm into the plate
  Planner planner(m, config_from(m));
  const PlanResult r = planner.plan();
  CHECK(r.status == PlanStatus::kInvalidGeometry);
  const GeometryIssue* i = find_kind(r, "overlap");
  CHECK(i != nullptr);
  STRCMP_EQUAL(
      "test.json: part 'PLATE' (plate.stl): overlaps part 'BOX' (box.stl) in the "
      "assembled pose by more than the contact tolerance (0.5 mm)",
      i->message.c_str());
  STRCMP_CONTAINS("overlaps part 'BOX'", r.message.c_str());
}

TEST(GeometryRefusal, ABoxEntirelyInsideAnotherPartIsBlamedOnTheOverlapNotOnThePath) {
  const Manifest m = plate_and_box({0.005, 0.005, 0.005}, at(0, 0, -0.01));
  Planner planner(m, config_from(m));
  const PlanResult r = planner.plan();
  CHECK_TEXT(r.status == PlanStatus::kInvalidGeometry, r.message.c_str());
  const GeometryIssue* i = find_kind(r, "inside");
  CHECK(i != nullptr);
  STRCMP_EQUAL("BOX", i->part.c_str());
  STRCMP_EQUAL(
      "test.json: part 'BOX' (box.stl): lies entirely inside part 'PLATE' (plate.stl) "
      "in the assembled pose",
      i->message.c_str());
}

TEST(GeometryRefusal, AMeshWarningPlansUnlessStrict) {
  Manifest m = plate_and_box({0.02, 0.02, 0.02}, at(0, 0, 0.02));
  m.parts[1].mesh.triangles.pop_back();  // a hole in the box's last face
  PlannerConfig lax = config_from(m);
  Planner planner(m, lax);
  const PlanResult r = planner.plan();
  CHECK_TEXT(r.status == PlanStatus::kComplete, r.message.c_str());
  CHECK(find_kind(r, "open-mesh") != nullptr);
  PlannerConfig strict = lax;
  strict.strict_geometry = true;
  Planner strict_planner(m, strict);
  const PlanResult s = strict_planner.plan();
  CHECK(s.status == PlanStatus::kInvalidGeometry);
  STRCMP_CONTAINS("(warning): test.json: part 'BOX' (box.stl): mesh is open", s.message.c_str());
}

TEST(GeometryRefusal, TheWindingNumberTellsInsideFromOutside) {
  const Mesh cube = make_box({0.01, 0.01, 0.01}, Eigen::Isometry3d::Identity());
  DOUBLES_EQUAL(1.0, winding_number(cube, Eigen::Vector3d(0.001, 0.002, -0.003)), 1e-9);
  DOUBLES_EQUAL(0.0, winding_number(cube, Eigen::Vector3d(0.02, 0, 0)), 1e-9);
  const Mesh tube = make_tube(0.01, 0.02, 0, 0.05, 24);
  DOUBLES_EQUAL(0.0, winding_number(tube, Eigen::Vector3d(0, 0, 0.025)), 1e-9);  // in the bore
  DOUBLES_EQUAL(1.0, winding_number(tube, Eigen::Vector3d(0.015, 0, 0.025)), 1e-9);
}
