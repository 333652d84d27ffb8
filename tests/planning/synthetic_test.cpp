#include "hybridcell/planning/synthetic.hpp"
#include "hybridcell/planning/planner.hpp"
#include "hybridcell/planning/precedence.hpp"

#include <algorithm>

#include <CppUTest/TestHarness.h>

using namespace hybridcell::planning;

TEST_GROUP(TowerAssembly){};

TEST(TowerAssembly, HasExactlyTheRequestedPartCount) {
  for (int n : {4, 9, 20, 40, 80}) LONGS_EQUAL(n, make_tower_assembly(n).parts.size());
  CHECK_THROWS(std::invalid_argument, make_tower_assembly(3));
}

TEST(TowerAssembly, TwentyPartsPlanCompletelyAndTheDefaultOrderReplays) {
  const Manifest m = make_tower_assembly(20);
  Planner planner(m, config_from(m));
  const PlanResult r = planner.plan();
  CHECK(r.status == PlanStatus::kComplete);
  std::vector<int> seq = {r.base};
  for (int p : lowest_first_order(r.parts, r.before)) seq.push_back(p);
  LONGS_EQUAL(20, seq.size());
  LONGS_EQUAL(-1, planner.replay(seq, r));
  // Every ring needs its peg first, and every bridge comes after the caps it covers.
  const auto pos = [&](const std::string& name) {
    return std::find(seq.begin(), seq.end(), m.find(name)) - seq.begin();
  };
  CHECK(pos("T1 PEG") < pos("T1 RING 1"));
  CHECK(pos("T1 CAP") < pos("BRIDGE 1"));
  CHECK(pos("T2 CAP") < pos("BRIDGE 1"));
  // Reversed, the same parts cannot be placed.
  std::vector<int> reversed = seq;
  std::reverse(reversed.begin() + 1, reversed.end());
  CHECK(planner.replay(reversed, r) >= 0);
}

TEST(TowerAssembly, PlansTheSameForTheSameSeed) {
  const Manifest m = make_tower_assembly(40);
  Planner a(m, config_from(m));
  Planner b(m, config_from(m));
  const PlanResult ra = a.plan();
  const PlanResult rb = b.plan();
  CHECK(ra.before == rb.before);
  CHECK(ra.set_layers == rb.set_layers);
}

namespace {

Mesh box(double cx, double cy, double cz, double hx, double hy, double hz) {
  return make_box(Eigen::Vector3d(hx, hy, hz), Eigen::Isometry3d(Eigen::Translation3d(cx, cy, cz)));
}

// A cup whose lid has a hole in one corner, and a cube inside: the cube goes in along a
// two-segment path only, so the plan must come from the motion planner.
Manifest cup_and_cube() {
  Mesh cup = box(0, 0, -0.005, 0.07, 0.07, 0.005);
  cup.append(box(-0.065, 0, 0.03, 0.005, 0.07, 0.03));
  cup.append(box(0.065, 0, 0.03, 0.005, 0.07, 0.03));
  cup.append(box(0, -0.065, 0.03, 0.06, 0.005, 0.03));
  cup.append(box(0, 0.065, 0.03, 0.06, 0.005, 0.03));
  cup.append(box(-0.025, 0, 0.065, 0.045, 0.07, 0.005));
  cup.append(box(0.045, -0.025, 0.065, 0.025, 0.045, 0.005));
  cup.append(box(0.065, 0.045, 0.065, 0.005, 0.025, 0.005));
  cup.append(box(0.04, 0.065, 0.065, 0.02, 0.005, 0.005));
  Manifest m;
  m.name = "cup and cube";
  m.base = "CUP";
  m.planning.test_budget_s = 5.0;
  PartSpec c;
  c.name = "CUP";
  c.mesh = cup;
  m.parts.push_back(c);
  PartSpec k;
  k.name = "CUBE";
  k.mesh = box(0, 0, 0.01, 0.01, 0.01, 0.01);
  m.parts.push_back(k);
  return m;
}

}  // namespace

TEST_GROUP(CurvedPath){};

TEST(CurvedPath, APartThatNeedsACurvedPathIsPlannedByTheMotionPlanner) {
  const Manifest m = cup_and_cube();
  Planner planner(m, config_from(m));
  const PlanResult r = planner.plan();
  CHECK_TEXT(r.status == PlanStatus::kComplete, r.message.c_str());
  const RemovalResult& cube = r.removal[1];
  CHECK(cube.method == RemovalMethod::kTranslationRrt || cube.method == RemovalMethod::kSe3Rrt);
  CHECK(cube.path.size() >= 3);
  LONGS_EQUAL(-1, planner.replay({0, 1}, r));
}

TEST_GROUP(BadGeometry){};

TEST(BadGeometry, PartsThatInterpenetrateInTheCadPoseAreRefusedWithTheReason) {
  Manifest m;
  m.name = "overlapping";
  m.base = "PLATE";
  m.planning.test_budget_s = 0.05;
  PartSpec plate;
  plate.name = "PLATE";
  plate.mesh = box(0, 0, -0.005, 0.05, 0.05, 0.005);
  PartSpec block;
  block.name = "BLOCK";
  block.mesh = box(0, 0, 0.0, 0.01, 0.01, 0.01);  // sunk 10 mm into the plate
  m.parts = {plate, block};
  Planner planner(m, config_from(m));
  const PlanResult r = planner.plan();
  // Issue 23: refused before planning, not left UNKNOWN after a search.
  CHECK(r.status == PlanStatus::kInvalidGeometry);
  CHECK(r.before.empty());
  CHECK(!r.issues.empty());
  STRCMP_EQUAL("overlap", r.issues[0].kind.c_str());
  STRCMP_CONTAINS("part 'PLATE' (): overlaps part 'BLOCK' ()", r.message.c_str());
}

TEST(BadGeometry, AManifestWithoutProductPartsIsRejected) {
  Manifest m = make_tower_assembly(4);
  for (PartSpec& p : m.parts) p.in_product = false;
  m.base.clear();
  CHECK_THROWS(ManifestError, Planner(m, config_from(m)));
}

TEST_GROUP(TwistLockAssembly){};

TEST(TwistLockAssembly, HasTheRackAndOneKeyPerLock) {
  const Manifest m = make_twist_lock_assembly(40);
  LONGS_EQUAL(41, m.parts.size());
  STRCMP_EQUAL("RACK", m.base.c_str());
  CHECK(m.find("KEY 40") >= 0);
}

TEST(TwistLockAssembly, NoStraightMoveFreesAKeyButATurnedOneComesOutThroughItsSlot) {
  // Two locks (about 5 s on 2 cores): each key's removal is found by the SE(3) search and turns.
  const Manifest m = make_twist_lock_assembly(2);
  PlannerConfig c = config_from(m);
  c.time_budget_s = 200;
  Planner planner(m, c);
  const PlanResult r = planner.plan();
  CHECK_TEXT(r.status == PlanStatus::kComplete, r.message.c_str());
  for (const char* key : {"KEY 1", "KEY 2"}) {
    const RemovalResult& rm = r.removal[static_cast<std::size_t>(m.find(key))];
    CHECK_TEXT(rm.method == RemovalMethod::kSe3Rrt, key);
    CHECK_TEXT(path_rotation_deg(rm.path) >= 45.0, key);
  }
  // The straight sweep alone (every axis and face normal) frees no key.
  std::vector<const Mesh*> meshes;
  std::vector<Eigen::Isometry3d> poses;
  for (const PartSpec& p : m.parts) {
    meshes.push_back(&p.mesh);
    poses.push_back(p.pose);
  }
  CollisionScene scene(meshes, poses, c.contact_tolerance_m);
  const RemovalResult straight =
      directional_removal(scene, {m.find("KEY 1")}, {m.find("RACK"), m.find("KEY 2")}, c.removal);
  CHECK(straight.outcome == RemovalOutcome::kUnknown);
}
