#include "hybridcell/planning/removal.hpp"

#include <cmath>

#include <CppUTest/TestHarness.h>

using namespace hybridcell::planning;

namespace {

Eigen::Isometry3d at(double x, double y, double z) {
  return Eigen::Isometry3d(Eigen::Translation3d(x, y, z));
}

Mesh box(double cx, double cy, double cz, double hx, double hy, double hz) {
  return make_box(Eigen::Vector3d(hx, hy, hz), at(cx, cy, cz));
}

// A cup (floor, four walls, a lid with a 40 mm square hole in one corner) around a 20 mm
// cube: no straight line frees the cube, a two-segment path does.
Mesh cup_with_corner_hole() {
  Mesh m = box(0, 0, -0.005, 0.07, 0.07, 0.005);
  m.append(box(-0.065, 0, 0.03, 0.005, 0.07, 0.03));
  m.append(box(0.065, 0, 0.03, 0.005, 0.07, 0.03));
  m.append(box(0, -0.065, 0.03, 0.06, 0.005, 0.03));
  m.append(box(0, 0.065, 0.03, 0.06, 0.005, 0.03));
  m.append(box(-0.025, 0, 0.065, 0.045, 0.07, 0.005));  // x in [-0.07, 0.02]
  m.append(
      box(0.045, -0.025, 0.065, 0.025, 0.045, 0.005));      // x in [0.02, 0.07], y in [-0.07, 0.02]
  m.append(box(0.065, 0.045, 0.065, 0.005, 0.025, 0.005));  // x in [0.06, 0.07], y in [0.02, 0.07]
  m.append(box(0.04, 0.065, 0.065, 0.02, 0.005, 0.005));    // x in [0.02, 0.06], y in [0.06, 0.07]
  return m;
}

struct Scene {
  Mesh a;
  Mesh b;
  std::unique_ptr<CollisionScene> scene;
  Scene(Mesh first, Mesh second, double tol = 0.0005) : a(std::move(first)), b(std::move(second)) {
    scene = std::make_unique<CollisionScene>(
        std::vector<const Mesh*>{&a, &b},
        std::vector<Eigen::Isometry3d>{Eigen::Isometry3d::Identity(),
                                       Eigen::Isometry3d::Identity()},
        tol);
  }
};

}  // namespace

TEST_GROUP(CollisionScene){};

TEST(CollisionScene, TouchingFacesAreNotACollision) {
  Scene s(box(0, 0, 0, 0.01, 0.01, 0.01), box(0.02, 0, 0, 0.01, 0.01, 0.01));
  CHECK_FALSE(s.scene->collides({1}, Displacement::Identity(), {0}));
}

TEST(CollisionScene, OverlapDeeperThanTheToleranceIsACollision) {
  Scene s(box(0, 0, 0, 0.01, 0.01, 0.01), box(0.018, 0, 0, 0.01, 0.01, 0.01));
  CHECK(s.scene->collides({1}, Displacement::Identity(), {0}));
}

TEST(CollisionScene, ShrinkMovesEveryBoxFaceInwardsByTheOffset) {
  const Mesh shrunk = shrink_mesh(box(0, 0, 0, 0.01, 0.02, 0.03), 0.001);
  const Bounds b = bounds_of(shrunk, Eigen::Isometry3d::Identity());
  DOUBLES_EQUAL(0.009, b.max.x(), 1e-12);
  DOUBLES_EQUAL(-0.019, b.min.y(), 1e-12);
  DOUBLES_EQUAL(0.029, b.max.z(), 1e-12);
  // A negative offset grows the mesh by the same rule (used for contact normals).
  const Bounds g =
      bounds_of(shrink_mesh(box(0, 0, 0, 0.01, 0.02, 0.03), -0.001), Eigen::Isometry3d::Identity());
  DOUBLES_EQUAL(0.011, g.max.x(), 1e-12);
  DOUBLES_EQUAL(-0.031, g.min.z(), 1e-12);
}

TEST(CollisionScene, ContactNormalsOfABlockOnAPlatePointAlongZ) {
  Scene s(box(0, 0, -0.005, 0.05, 0.05, 0.005), box(0, 0, 0.01, 0.01, 0.01, 0.01));
  const auto normals = s.scene->contact_normals({1}, {0});
  CHECK(!normals.empty());
  bool vertical = false;
  for (const auto& n : normals) vertical = vertical || std::abs(std::abs(n.z()) - 1.0) < 1e-6;
  CHECK(vertical);
  // Far apart, nothing touches.
  Scene far(box(0, 0, -0.005, 0.05, 0.05, 0.005), box(0, 0, 0.5, 0.01, 0.01, 0.01));
  CHECK(far.scene->contact_normals({1}, {0}).empty());
}

TEST_GROUP(Removal){};

TEST(Removal, ABlockInATiltedSlotLeavesAlongTheSlot) {
  // A slot whose walls run at 30 degrees to x: only the slot direction (a contact and face
  // normal direction, no axis) frees the block.
  Eigen::Isometry3d tilt = Eigen::Isometry3d::Identity();
  tilt.rotate(Eigen::AngleAxisd(0.5235987755982988, Eigen::Vector3d::UnitZ()));
  Mesh slot = make_box(Eigen::Vector3d(0.1, 0.0105, 0.005), tilt * at(0, 0, -0.005));
  slot.append(make_box(Eigen::Vector3d(0.1, 0.005, 0.015), tilt * at(0, 0.0155, 0.01)));
  slot.append(make_box(Eigen::Vector3d(0.1, 0.005, 0.015), tilt * at(0, -0.0155, 0.01)));
  slot.append(make_box(Eigen::Vector3d(0.1, 0.0205, 0.005), tilt * at(0, 0, 0.0255)));  // roof
  Scene s(slot, make_box(Eigen::Vector3d(0.01, 0.01, 0.01), tilt * at(0, 0, 0.01)));
  RemovalConfig c;
  c.use_motion_planning = false;
  const RemovalResult r = directional_removal(*s.scene, {1}, {0}, c);
  CHECK_TEXT(r.outcome == RemovalOutcome::kRemovable, r.note.c_str());
  const Eigen::Vector3d dir = r.path.back().translation().normalized();
  DOUBLES_EQUAL(1.0, std::abs(dir.dot(tilt.rotation() * Eigen::Vector3d::UnitX())), 1e-6);
}

TEST(Removal, ABlockOnAFloorComesOffStraightUp) {
  Scene s(box(0, 0, -0.005, 0.05, 0.05, 0.005), box(0, 0, 0.01, 0.01, 0.01, 0.01));
  const RemovalResult r = directional_removal(*s.scene, {1}, {0}, {});
  CHECK(r.outcome == RemovalOutcome::kRemovable);
  CHECK(r.method == RemovalMethod::kDirectional);
  CHECK(r.path.back().translation().z() > 0.02);
  CHECK(path_is_free(*s.scene, {1}, r.path, {0}, 0.002));
}

TEST(Removal, ACubeInACupWithACornerHoleNeedsTheMotionPlanner) {
  Scene s(cup_with_corner_hole(), box(0, 0, 0.01, 0.01, 0.01, 0.01));
  RemovalConfig c;
  c.test_budget_s = 5.0;
  CHECK(directional_removal(*s.scene, {1}, {0}, c).outcome == RemovalOutcome::kUnknown);
  seed_motion_planner(1);
  const RemovalResult r = test_removal(*s.scene, {1}, {0}, c);
  CHECK_TEXT(r.outcome == RemovalOutcome::kRemovable, r.note.c_str());
  CHECK(r.method == RemovalMethod::kTranslationRrt || r.method == RemovalMethod::kSe3Rrt);
  CHECK(path_is_free(*s.scene, {1}, r.path, {0}, 0.002));
  // The path really leaves the cup: at its end the cube's box is clear of the cup's box.
  const Bounds end = displaced_bounds(*s.scene, {1}, r.path.back());
  const Bounds& cup = s.scene->assembled_bounds(0);
  CHECK((end.min.array() > cup.max.array()).any() || (end.max.array() < cup.min.array()).any());
}

TEST(Removal, ASealedBoxGivesUnknownNeverInfeasible) {
  Mesh sealed = cup_with_corner_hole();
  sealed.append(box(0.04, 0.04, 0.065, 0.02, 0.02, 0.005));  // plug the hole
  Scene s(sealed, box(0, 0, 0.01, 0.01, 0.01, 0.01));
  RemovalConfig c;
  c.test_budget_s = 0.2;
  const RemovalResult r = test_removal(*s.scene, {1}, {0}, c);
  CHECK(r.outcome == RemovalOutcome::kUnknown);
  CHECK(r.path.empty());
  CHECK_TEXT(r.note.find("found no path") != std::string::npos, r.note.c_str());
  // Issue 23: the note names the budget that ran out, and never calls the part infeasible.
  STRCMP_CONTAINS("budget of 0.2 s (planning.test_budget_s", r.note.c_str());
  CHECK(r.note.find("infeasible") == std::string::npos);
}

TEST(Removal, TheMotionPlannerReportsProgressWhileItSearches) {
  Mesh sealed = cup_with_corner_hole();
  sealed.append(
      box(0.04, 0.04, 0.065, 0.02, 0.02, 0.005));  // plug the hole: it searches to the end
  Scene s(sealed, box(0, 0, 0.01, 0.01, 0.01, 0.01));
  RemovalConfig c;
  c.test_budget_s = 0.6;
  std::vector<RemovalProgress> seen;
  c.progress = [&](const RemovalProgress& p) { seen.push_back(p); };
  const RemovalResult r = rrt_removal(*s.scene, {1}, {0}, c);
  CHECK(r.outcome == RemovalOutcome::kUnknown);
  // Progress comes after every round of slices: a 0.6 s search reports several times, and the
  // trees grow between reports.
  CHECK(seen.size() >= 3);
  CHECK(seen.back().states > seen.front().states);
  for (const RemovalProgress& p : seen) DOUBLES_EQUAL(0.6, p.budget_s, 1e-12);
}

TEST(Removal, AResumedSearchContinuesItsTreesInsteadOfStartingAgain) {
  Mesh sealed = cup_with_corner_hole();
  sealed.append(box(0.04, 0.04, 0.065, 0.02, 0.02, 0.005));
  Scene s(sealed, box(0, 0, 0.01, 0.01, 0.01, 0.01));
  RemovalConfig c;
  long states = 0;
  c.progress = [&](const RemovalProgress& p) { states = p.states; };
  RemovalSearch search(*s.scene, {1}, {0}, c);
  const RemovalResult first = search.run(0.2);
  CHECK(first.outcome == RemovalOutcome::kUnknown);
  const long after_first = states;
  const RemovalResult second = search.run(0.2);
  CHECK(second.outcome == RemovalOutcome::kUnknown);
  CHECK(states > after_first);                      // the trees grew on, from where they were
  CHECK(second.search_s >= first.search_s + 0.15);  // time searched accumulates
  STRCMP_CONTAINS("budget of 0.4 s", second.note.c_str());
}

TEST(Removal, AMotionPlannedPathIsSimplifiedAndReplaysFree) {
  Scene s(cup_with_corner_hole(), box(0, 0, 0.01, 0.01, 0.01, 0.01));
  RemovalConfig c;
  c.test_budget_s = 10.0;
  seed_motion_planner(3);
  const RemovalResult r = rrt_removal(*s.scene, {1}, {0}, c);
  CHECK_TEXT(r.outcome == RemovalOutcome::kRemovable, r.note.c_str());
  CHECK(r.raw_waypoints >= 2);
  CHECK(r.path.size() <= r.raw_waypoints);
  CHECK(r.search_s > 0.0);
  CHECK(path_is_free(*s.scene, {1}, r.path, {0}, c.step_m));
  // Up, across under the lid, out through the hole: a few waypoints after shortcutting, not a
  // random walk (the raw RRT-Connect path has tens on this cup).
  CHECK_TEXT(r.path.size() <= 8, std::to_string(r.path.size()).c_str());
}

// The SE(3) search's metric and check spacing are in metres of travel of the part's farthest
// point, so the same problem scaled from metres to millimetres-sized parts behaves alike: here
// the cup scaled down 10x (a 2 mm cube, 0.2 mm step) is solved as the full-size one is.
TEST(Removal, ThePlannerSolvesTheSameCupAtATenthOfTheSize) {
  const auto scaled = [](Mesh m) {
    for (Eigen::Vector3d& v : m.vertices) v *= 0.1;
    return m;
  };
  Scene s(scaled(cup_with_corner_hole()), scaled(box(0, 0, 0.01, 0.01, 0.01, 0.01)), 0.00005);
  RemovalConfig c;
  c.step_m = 0.0002;
  c.margin_m = 0.002;
  c.test_budget_s = 10.0;
  seed_motion_planner(3);
  const RemovalResult r = rrt_removal(*s.scene, {1}, {0}, c);
  CHECK_TEXT(r.outcome == RemovalOutcome::kRemovable, r.note.c_str());
  CHECK(path_is_free(*s.scene, {1}, r.path, {0}, c.step_m));
}

TEST(Removal, APartThatStartsInsideItsNeighbourIsReportedNotPlanned) {
  Scene s(box(0, 0, 0, 0.01, 0.01, 0.01), box(0.005, 0, 0, 0.01, 0.01, 0.01));
  const RemovalResult r = test_removal(*s.scene, {1}, {0}, {});
  CHECK(r.outcome == RemovalOutcome::kUnknown);
  CHECK(r.note.find("overlaps") != std::string::npos);
}
