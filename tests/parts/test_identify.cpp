#include <cmath>
#include <cstdio>

#include "hybridcell/parts/control_points.hpp"
#include "hybridcell/parts/identify.hpp"
#include "test_meshes.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::parts;
using hybridcell::scanner::rest_on_table;

namespace {

struct Assembly {
  std::vector<TriangleMesh> meshes = {test::bladed_disc(0.06, 12, 0.03), test::bladed_disc(0.06, 9, 0.03),
                                      test::bladed_disc(0.07, 16, 0.04), test::bracket()};
  std::vector<std::string> names = {"DISC 12", "DISC 9", "DISC 16", "BRACKET"};
  std::vector<PartModel> models;
  Assembly() {
    const std::vector<Symmetry> sym = {test::cyclic(12), test::cyclic(9), test::cyclic(16), Symmetry{}};
    for (std::size_t i = 0; i < meshes.size(); ++i) models.push_back(make_part_model(names[i], meshes[i], 6000, sym[i]));
  }
};

const Assembly& assembly() {
  static const Assembly a;
  return a;
}

}  // namespace

TEST_GROUP(Identify) {
  test::TableScene scene;
  IdentifyConfig cfg;
  Identification identify(const TriangleMesh& mesh, const Similarity& pose, std::uint64_t seed) {
    const auto scan = scene.scan({{&mesh, pose}}, 0.8, 0.3 + 0.7 * static_cast<double>(seed), seed);
    return identify_cluster(test::points_with_label(scan, 1), scan.sensor_origin, assembly().models, cfg);
  }
};

TEST(Identify, NamesEachPartOfTheAssemblyFromAVirtualScanAt80cm) {
  for (std::size_t i = 0; i < assembly().meshes.size(); ++i) {
    const TriangleMesh& m = assembly().meshes[i];
    const Identification id = identify(m, rest_on_table(m, Eigen::Matrix3d::Identity(), 0.5 + static_cast<double>(i), {0, 0}, 0), i + 1);
    STRCMP_EQUAL(assembly().names[i].c_str(), id.part.c_str());
    CHECK(id.known);
    CHECK(id.margin >= cfg.min_margin);
    CHECK(id.ranking.front().misfit_m2 < cfg.accept_mse_m2);
    CHECK_EQUAL(assembly().models.size(), id.ranking.size());
  }
}

TEST(Identify, PruningCandidatesKeepsTheAnswerTheWinnersFitAndTheMargin) {
  IdentifyConfig full = cfg;
  full.prune_factor = 0;  // every candidate refined
  int pruned = 0;
  for (std::size_t i = 0; i < assembly().meshes.size(); ++i) {
    const TriangleMesh& m = assembly().meshes[i];
    const auto scan = scene.scan({{&m, rest_on_table(m, Eigen::Matrix3d::Identity(), 1.1 + static_cast<double>(i), {0, 0}, 0)}},
                                 0.8, 0.6, 40 + i);
    const Points cluster = test::points_with_label(scan, 1);
    const Identification a = identify_cluster(cluster, scan.sensor_origin, assembly().models, cfg);
    const Identification b = identify_cluster(cluster, scan.sensor_origin, assembly().models, full);
    STRCMP_EQUAL(b.part.c_str(), a.part.c_str());
    STRCMP_EQUAL(assembly().names[i].c_str(), a.part.c_str());
    DOUBLES_EQUAL(b.ranking.front().mse_m2, a.ranking.front().mse_m2, 1e-15);  // same fit, bit for bit
    CHECK(a.margin >= cfg.min_margin);
    for (const auto& c : a.ranking) {
      pruned += c.pruned ? 1 : 0;
      // A pruned candidate's true MSE is above the bound it reports (the pruning rule).
      if (c.pruned)
        for (const auto& d : b.ranking)
          if (d.name == c.name) CHECK(d.mse_m2 >= c.mse_m2 || d.scale_flag);
    }
  }
  CHECK(pruned > 0);  // else this test shows nothing
}

TEST(Identify, SkippingRestartsKeepsTheAnswerAndTheWinnersFit) {
  IdentifyConfig full = cfg;
  full.restart_skip_factor = 0;  // every candidate runs its random restarts
  int skipped = 0;
  for (std::size_t i = 0; i < assembly().meshes.size(); ++i) {
    const TriangleMesh& m = assembly().meshes[i];
    const auto scan = scene.scan({{&m, rest_on_table(m, Eigen::Matrix3d::Identity(), 2.3 + static_cast<double>(i), {0, 0}, 0)}},
                                 0.8, 1.7, 60 + i);
    const Points cluster = test::points_with_label(scan, 1);
    const Identification a = identify_cluster(cluster, scan.sensor_origin, assembly().models, cfg);
    const Identification b = identify_cluster(cluster, scan.sensor_origin, assembly().models, full);
    STRCMP_EQUAL(assembly().names[i].c_str(), a.part.c_str());
    STRCMP_EQUAL(b.part.c_str(), a.part.c_str());
    DOUBLES_EQUAL(b.ranking.front().mse_m2, a.ranking.front().mse_m2, 1e-15);  // the winner searched alike
    CHECK_FALSE(a.ranking.front().restarts_skipped);
    for (const auto& c : a.ranking) {
      skipped += c.restarts_skipped ? 1 : 0;
      if (c.restarts_skipped) CHECK(c.restart_lag > cfg.restart_skip_factor);
    }
  }
  CHECK(skipped > 0);  // else this test shows nothing
}

TEST(Identify, TheTwistSweepTurnsACyclicPartLeftHalfABladePitchOffIntoPlace) {
  const PartModel& disc = assembly().models[1];  // DISC 9: 40 degree pitch
  const TriangleMesh& mesh = assembly().meshes[1];
  const Similarity truth = rest_on_table(mesh, Eigen::Matrix3d::Identity(), 0.7, {0, 0}, 0);
  const auto scan = scene.scan({{&mesh, truth}}, 0.8, 0.9, 71);
  const Points cluster = test::points_with_label(scan, 1);
  const std::vector<double> w = noise_weights(cluster, scan.sensor_origin, cfg.noise, nullptr);
  WeopaConfig rigid = cfg.weopa.fit;
  rigid.estimate_scale = false;
  // The true scan -> model transform, turned by half a pitch about the disc's axis: a saddle of
  // the twist, where a local fit has nothing to pull it back.
  const Eigen::Matrix3d half(Eigen::AngleAxisd(M_PI / 9, disc.symmetry.axis));
  Similarity start = truth.inverse();
  start.rotation = half * start.rotation;
  start.translation = half * (start.translation - disc.symmetry.center) + disc.symmetry.center;
  // A local fit from there stays off (it only tilts the disc).
  const WeopaResult local = fit_weopa(cluster, w, disc.cloud.tree, start, rigid);
  CHECK(rotation_error_rad(local.transform.inverse().rotation, truth.rotation, disc.symmetry) > 5 * M_PI / 180);
  WeopaConfig probe = rigid;
  probe.max_iterations = 0;
  const WeopaResult at_start = fit_weopa(cluster, w, disc.cloud.tree, start, probe);
  bool corrected = false;
  const WeopaResult swept = twist_sweep(cluster, w, disc, at_start, rigid, 16, &corrected);
  CHECK(corrected);
  CHECK(swept.mse_m2 < local.mse_m2);
  CHECK(rotation_error_rad(swept.transform.inverse().rotation, truth.rotation, disc.symmetry) < 2 * M_PI / 180);
  CHECK(translation_error_m(swept.transform.inverse(), truth, disc.symmetry) < 0.003);
  // A part without cyclic symmetry is returned as it came.
  const WeopaResult same = twist_sweep(cluster, w, assembly().models[3], local, rigid, 16, &corrected);
  CHECK_FALSE(corrected);
  DOUBLES_EQUAL(local.mse_m2, same.mse_m2, 0);
}

TEST(Identify, APartNotInTheAssemblyIsUnknown) {
  const TriangleMesh block = make_cylinder(0.025, 0.12, 24);  // a shaft: no disc or bracket is this tall
  const Identification id = identify(block, rest_on_table(block, Eigen::Matrix3d::Identity(), 0.4, {0, 0}, 0), 7);
  STRCMP_EQUAL("unknown", id.part.c_str());
  CHECK_FALSE(id.known);
  CHECK(!id.reason.empty());
}

TEST(Identify, TheScaleFlagFiresOnAWronglySizedPart) {
  TriangleMesh big;
  Similarity grow;
  grow.scale = 1.3;
  append_mesh(big, assembly().meshes[3], grow);  // a bracket printed 30 % too large
  const Identification id = identify(big, rest_on_table(big, Eigen::Matrix3d::Identity(), 1.0, {0, 0}, 0), 8);
  STRCMP_EQUAL("unknown", id.part.c_str());
  bool flagged = false;
  for (const auto& r : id.ranking)
    if (r.name == "BRACKET") {
      flagged = r.scale_flag;
      DOUBLES_EQUAL(1.3, r.scale, 0.05);
    }
  CHECK(flagged);
}

// A flat ring (24 tangential slabs) seen obliquely from one side: its outline barely pins the
// scale, which used to slide to s ~ 0.92 and flag the right part as a different one.
TEST(Identify, AOneSidedFlatRingIsNotScaleFlaggedAsADifferentPart) {
  TriangleMesh ring;
  for (int i = 0; i < 24; ++i) {
    Similarity p;
    p.rotation = Eigen::AngleAxisd(2 * M_PI * i / 24, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.translation = p.rotation * Eigen::Vector3d(0.055, 0, 0.006);
    append_mesh(ring, make_box({0.012, 0.0155, 0.012}), p);
  }
  const std::vector<PartModel> models = {make_part_model("RING", ring, 6000, Symmetry{}), assembly().models[0],
                                         assembly().models[3]};
  for (std::uint64_t k = 0; k < 4; ++k) {
    const Similarity pose = rest_on_table(ring, Eigen::Matrix3d::Identity(), 0.3 * static_cast<double>(k), {0, 0}, 0);
    const auto scan = scene.scan({{&ring, pose}}, 0.8, 0.4 + 1.5 * static_cast<double>(k), 30 + k);
    const Identification id = identify_cluster(test::points_with_label(scan, 1), scan.sensor_origin, models, cfg);
    STRCMP_EQUAL("RING", id.part.c_str());
    CHECK_FALSE(id.ranking.front().scale_flag);
  }
}

TEST(Identify, AnEmptyClusterIsUnknownWithAReason) {
  const Identification id = identify_cluster(Points{}, Eigen::Vector3d::Zero(), assembly().models, cfg);
  CHECK_FALSE(id.known);
  STRCMP_CONTAINS("fewer than", id.reason.c_str());
}

TEST_GROUP(ControlPoint2) {
  test::TableScene scene;
  IdentifyConfig id_cfg;
  Cp2Config cfg;  // robot along +x
  const TriangleMesh& bracket = assembly().meshes[3];
  Similarity required = rest_on_table(bracket, Eigen::Matrix3d::Identity(), 0.0, {0.0, 0.0}, 0.0);

  Cp2Decision placed_at(const Similarity& actual, const std::string& expected = "BRACKET") {
    const auto scan = scene.scan({{&bracket, actual}}, 0.8, 2.2, 11);
    const Identification id =
        identify_cluster(test::points_with_label(scan, 1), scan.sensor_origin, assembly().models, id_cfg);
    return check_placement(id, expected, required, assembly().models[3].symmetry, cfg);
  }
};

TEST(ControlPoint2, SaysPickAndPlaceWhenThePartIsWhereTheRobotNeedsIt) {
  const Cp2Decision d = placed_at(required);
  CHECK(d.action == Cp2Action::kPickAndPlace);
  STRCMP_EQUAL("pick and place", d.message.c_str());
  CHECK(d.position_error_m < cfg.position_tolerance_m);
  CHECK(d.corrections.empty());
}

TEST(ControlPoint2, AsksToRotate90DegreesAboutTheVerticalAxis) {
  const Cp2Decision d = placed_at(rest_on_table(bracket, Eigen::Matrix3d::Identity(), -M_PI / 2, {0.0, 0.0}, 0.0));
  CHECK(d.action == Cp2Action::kWait);
  DOUBLES_EQUAL(90.0, d.rotation_error_rad * 180 / M_PI, 4.0);
  CHECK(!d.corrections.empty());
  STRCMP_CONTAINS("rotate 90 degrees about the vertical axis (counter-clockwise", d.corrections.front().c_str());
}

TEST(ControlPoint2, AsksToMove3cmTowardTheRobot) {
  const Cp2Decision d = placed_at(rest_on_table(bracket, Eigen::Matrix3d::Identity(), 0.0, {-0.03, 0.0}, 0.0));
  CHECK(d.action == Cp2Action::kWait);
  CHECK_EQUAL(1U, d.corrections.size());
  STRCMP_EQUAL("move 3 cm toward the robot", d.corrections.front().c_str());
}

TEST(ControlPoint2, AcceptsACyclicPartTurnedByOneBladePitch) {
  const TriangleMesh& disc = assembly().meshes[1];
  const Similarity need = rest_on_table(disc, Eigen::Matrix3d::Identity(), 0.0, {0, 0}, 0);
  const auto scan = scene.scan({{&disc, rest_on_table(disc, Eigen::Matrix3d::Identity(), 2 * M_PI / 9, {0, 0}, 0)}}, 0.8, 1.0, 12);
  const Identification id = identify_cluster(test::points_with_label(scan, 1), scan.sensor_origin, assembly().models, id_cfg);
  const Cp2Decision d = check_placement(id, "DISC 9", need, assembly().models[1].symmetry, cfg);
  CHECK(d.action == Cp2Action::kPickAndPlace);
}

TEST(ControlPoint2, HandsTheRobotTheSymmetricPoseClosestToTheRequiredOne) {
  // A flip-symmetric disc estimated upside down and twisted is placed correctly; the robot must
  // get the equivalent pose the grasp needs, not one that approaches from below the table.
  Symmetry sym;
  sym.kind = SymmetryKind::kCyclic;
  sym.order = 12;
  sym.center = Eigen::Vector3d(0, 0, 0.01);
  sym.flip = true;
  Similarity need;
  need.translation = Eigen::Vector3d(1.3, -0.35, 0.82);
  Identification id;
  id.known = true;
  id.part = "DISC 12";
  CandidateScore c;
  c.name = id.part;
  const Eigen::Matrix3d flip(Eigen::AngleAxisd(M_PI, sym.flip_axis));
  const Eigen::Matrix3d twist(Eigen::AngleAxisd(2 * M_PI / 12, sym.axis));
  c.pose.rotation = need.rotation * flip * twist;
  c.pose.translation = need.apply(sym.center) - c.pose.rotation * sym.center;
  id.ranking.push_back(c);
  const Cp2Decision d = check_placement(id, "DISC 12", need, sym, cfg);
  CHECK(d.action == Cp2Action::kPickAndPlace);
  CHECK((d.measured_pose.rotation - need.rotation).norm() < 1e-9);
  CHECK((d.measured_pose.apply(sym.center) - need.apply(sym.center)).norm() < 1e-9);
  // The same when the decision is "wait" (the cell's CP2 watch words every move itself).
  Cp2Config strict = cfg;
  strict.position_tolerance_m = 0;
  id.ranking.front().pose.translation.x() += 0.01;
  const Cp2Decision w = check_placement(id, "DISC 12", need, sym, strict);
  CHECK(w.action == Cp2Action::kWait);
  CHECK((w.measured_pose.rotation - need.rotation).norm() < 1e-9);
}

TEST(ControlPoint2, WaitsWhenTheWrongPartIsPlaced) {
  const Cp2Decision d = placed_at(required, "DISC 12");
  CHECK(d.action == Cp2Action::kWait);
  STRCMP_CONTAINS("replace BRACKET with DISC 12", d.corrections.front().c_str());
}

TEST_GROUP(ControlPoint1){};

TEST(ControlPoint1, ReportsWhichPartLeftTheBin) {
  test::TableScene scene;
  const TriangleMesh& a = assembly().meshes[0];
  const TriangleMesh& b = assembly().meshes[3];
  const Similarity pa = rest_on_table(a, Eigen::Matrix3d::Identity(), 0.2, {-0.1, 0.0}, 0);
  const Similarity pb = rest_on_table(b, Eigen::Matrix3d::Identity(), 0.7, {0.12, 0.02}, 0);
  const auto before = scene.scan({{&a, pa}, {&b, pb}}, 0.9, 0.5, 21);
  const auto after = scene.scan({{&a, pa}}, 0.9, 0.5, 22);
  Cp1Config cfg;
  cfg.bin = Region{{-0.4, -0.4, -0.01}, {0.4, 0.4, 0.3}};
  const std::vector<Points> cb = {test::points_with_label(before, 1), test::points_with_label(before, 2)};
  const std::vector<Points> ca = {test::points_with_label(after, 1)};
  const Cp1Event e = detect_taken_part(cb, ca, before.sensor_origin, assembly().models, IdentifyConfig{}, cfg);
  CHECK(e.kind == Cp1Kind::kPartTaken);
  STRCMP_EQUAL("BRACKET", e.identification.part.c_str());
  CHECK(detect_taken_part(cb, cb, before.sensor_origin, assembly().models, IdentifyConfig{}, cfg).kind ==
        Cp1Kind::kNothingTaken);
  const Cp1Event hand = identify_in_hand(cb, centroid(cb[0]) + Eigen::Vector3d(0, 0, 0.05), before.sensor_origin,
                                         assembly().models, IdentifyConfig{}, cfg);
  CHECK(hand.kind == Cp1Kind::kPartInHand);
  STRCMP_EQUAL("DISC 12", hand.identification.part.c_str());
}

TEST_GROUP(Silhouette){};

TEST(Silhouette, AModelNoLargerThanTheSeenSurfaceLiesWhollyInsideIt) {
  // The top of a 10 cm plate seen from 1 m above; its model (all faces) projects inside it.
  const TriangleMesh plate = make_box({0.10, 0.10, 0.01});
  Points top;
  for (const Eigen::Vector3d& p : sample_surface(plate, 4000, 3))
    if (p.z() > 0.0049) top.push_back(p);
  const double c = silhouette_coverage(top, {0.02, 0.01, 1.0}, sample_surface(plate, 3000, 4), Similarity{}, 0.01);
  CHECK(c > 0.97);
}

TEST(Silhouette, AModelLargerThanTheSeenSurfaceMostlyFallsOutsideIt) {
  // The same small plate's top against a 30 cm plate whose surface contains it: nine times the
  // footprint, so about a ninth of the model (plus the one-cell slack) projects inside.
  const TriangleMesh small = make_box({0.10, 0.10, 0.01});
  const TriangleMesh big = make_box({0.30, 0.30, 0.01});
  Points top;
  for (const Eigen::Vector3d& p : sample_surface(small, 4000, 3))
    if (p.z() > 0.0049) top.push_back(p);
  const double c = silhouette_coverage(top, {0.0, 0.0, 1.0}, sample_surface(big, 3000, 4), Similarity{}, 0.01);
  CHECK(c < 0.25);
  CHECK(c > 0.05);
}

TEST(Silhouette, IsZeroForAnEmptyClusterOrModel) {
  const Points some = {{0, 0, 0}, {0.01, 0, 0}};
  DOUBLES_EQUAL(0.0, silhouette_coverage({}, {0, 0, 1}, some, Similarity{}, 0.01), 0.0);
  DOUBLES_EQUAL(0.0, silhouette_coverage(some, {0, 0, 1}, {}, Similarity{}, 0.01), 0.0);
  DOUBLES_EQUAL(0.0, silhouette_coverage(some, {0, 0, 1}, some, Similarity{}, 0.0), 0.0);
}

TEST(Identify, TheSilhouetteCheckKeepsEachPartOfTheAssemblyUnflagged) {
  cfg.min_silhouette_coverage = 0.8;
  for (std::size_t i = 0; i < assembly().meshes.size(); ++i) {
    const TriangleMesh& m = assembly().meshes[i];
    const Identification id = identify(m, rest_on_table(m, Eigen::Matrix3d::Identity(), 0.5, {0, 0}, 0), 40 + i);
    STRCMP_EQUAL(assembly().names[i].c_str(), id.part.c_str());
    CHECK_FALSE(id.ranking.front().silhouette_flag);
    CHECK(id.ranking.front().silhouette_coverage > 0.9);
  }
}

// Issue 24: the global stage's seeds and the pose verdict.
TEST_GROUP(PoseVerdict) {
  test::TableScene scene;
  TriangleMesh bracket = test::bracket();
  PartModel model = make_part_model("BRACKET", bracket, 6000, Symmetry{});
  Similarity truth = rest_on_table(bracket, Eigen::Matrix3d::Identity(), 2.5, {0, 0}, 0);
  Points cluster;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  void setup() override {
    const auto scan = scene.scan({{&bracket, truth}}, 0.8, 1.3, 24);
    cluster = test::points_with_label(scan, 1);
    origin = scan.sensor_origin;
  }
  [[nodiscard]] bool near_truth(const Similarity& part_to_scan, double deg, double m) const {
    return rotation_error_rad(part_to_scan.rotation, truth.rotation, Symmetry{}) <
               deg * M_PI / 180.0 &&
           translation_error_m(part_to_scan, truth, Symmetry{}) < m;
  }
};

TEST(PoseVerdict, ASeedAtTheTruePoseIsFoundWhereTheOnlyOtherStartMissesIt) {
  IdentifyConfig cfg;
  cfg.weopa.max_restarts = 1;  // one start only: the seed when given, else the centroid match
  const Identification unseeded = identify_cluster(cluster, origin, {model}, cfg);
  CHECK_FALSE(near_truth(unseeded.ranking.front().pose, 5, 0.01));
  const Identification seeded =
      identify_cluster(cluster, origin, {model}, cfg, {{truth.inverse()}});
  CHECK(near_truth(seeded.ranking.front().pose, 2, 0.005));
  CHECK(seeded.known);
}

TEST(PoseVerdict, APoseTurnedUpsideDownIsCorrectedByTheHalfTurnProbe) {
  double var = 0;
  const std::vector<double> w = noise_weights(cluster, origin, KinectNoiseModel{}, &var);
  WeopaConfig rigid;
  rigid.estimate_scale = false;
  // The true scan -> model map, turned half about the model's first principal axis.
  const Similarity t = truth.inverse();
  const Eigen::Matrix3d r(Eigen::AngleAxisd(M_PI, model.cloud.axes.col(0)));
  Similarity flipped = t;
  flipped.rotation = r * t.rotation;
  flipped.translation = r * (t.translation - model.cloud.centroid) + model.cloud.centroid;
  // The flipped pose as a fit result (its error, no steps), as the refinement would hand it over.
  WeopaConfig score = rigid;
  score.max_iterations = 0;
  const WeopaResult fit = fit_weopa(cluster, w, model.cloud.tree, flipped, score);
  CHECK_FALSE(near_truth(fit.transform.inverse(), 5, 0.01));
  const FlipProbe probe = flip_probe(cluster, w, model, fit, rigid);
  CHECK(probe.corrected);
  const Similarity best = probe.best.transform.inverse();
  std::printf("half-turn probe: %.2f deg, %.1f mm from the truth\n",
              rotation_error_rad(best.rotation, truth.rotation, Symmetry{}) * 180 / M_PI,
              translation_error_m(best, truth, Symmetry{}) * 1e3);
  CHECK(near_truth(best, 5, 0.01));
  CHECK(probe.alternative_mse_m2 > 2 * probe.best.mse_m2);  // the bracket's view pins its pose
}

TEST(PoseVerdict, ABoxWhoseHalfTurnFitsAsWellIsUncertainWithBothErrorsInTheReason) {
  // A plain box with no stated symmetry: every half turn about its axes fits equally, so no scan
  // can pin its pose and "known" would be a coin toss at control point 2.
  const TriangleMesh box = make_box({0.08, 0.05, 0.03});
  const Similarity pose = rest_on_table(box, Eigen::Matrix3d::Identity(), 0.7, {0, 0}, 0);
  const auto scan = scene.scan({{&box, pose}}, 0.8, 0.9, 25);
  const std::vector<PartModel> models = {make_part_model("BOX", box, 6000, Symmetry{})};
  IdentifyConfig cfg;
  cfg.min_pose_margin = 0.10;
  const Identification id =
      identify_cluster(test::points_with_label(scan, 1), scan.sensor_origin, models, cfg);
  CHECK_FALSE(id.known);
  CHECK(id.pose_ambiguous);
  STRCMP_EQUAL("BOX", id.part.c_str());
  CHECK(id.pose_margin < cfg.min_pose_margin);
  CHECK_TEXT(id.reason.find("ambiguous") != std::string::npos, id.reason.c_str());
  // The verdict is the probe's: without it the same fit is accepted as known.
  cfg.min_pose_margin = -1;
  CHECK(identify_cluster(test::points_with_label(scan, 1), scan.sensor_origin, models, cfg).known);
}
