#include <cmath>
#include <limits>
#include <random>

#include "hybridcell/parts/kdtree.hpp"
#include "hybridcell/parts/weopa.hpp"
#include "test_meshes.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::parts;

namespace {

// n points uniform in the cube [-half, half]^3.
Points random_cloud(std::mt19937_64& rng, int n, double half) {
  std::uniform_real_distribution<double> u(-half, half);
  Points pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  return pts;
}

double brute_nearest_d2(const Points& pts, const Eigen::Vector3d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& x : pts) best = std::min(best, (x - q).squaredNorm());
  return best;
}

}  // namespace

TEST_GROUP(KdTree){};

TEST(KdTree, FindsTheSameNearestNeighbourAsBruteForce) {
  std::mt19937_64 rng(3);
  const Points pts = random_cloud(rng, 2000, 1.0);
  const KdTree tree(pts);
  for (const Eigen::Vector3d& p : random_cloud(rng, 200, 1.0))
    DOUBLES_EQUAL(brute_nearest_d2(pts, p), tree.nearest(p).squared_distance, 1e-15);
}

TEST(KdTree, NeverAnswersWithAPaddingSlotOfAPartlyFilledLeaf) {
  // Three points fill one leaf's first slots; the rest are padding and must never be the answer,
  // not even for absurd queries (far away, infinite).
  const Points pts = {{0.1, 0, 0}, {0, 0.2, 0}, {0, 0, 0.3}};
  const KdTree tree(pts);
  for (const Eigen::Vector3d& q : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(-5, 2, 9)}) {
    const Neighbour n = tree.nearest(q);
    CHECK(n.index < pts.size());
    DOUBLES_EQUAL(brute_nearest_d2(pts, q), n.squared_distance, 0.0);
  }
  const double inf = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& q : {Eigen::Vector3d(1e15, 1e15, 1e15), Eigen::Vector3d(inf, 0, 0)}) {
    CHECK(tree.nearest(q).index < pts.size());
    CHECK(tree.nearest(q, 1).index < pts.size());
  }
}

TEST(KdTree, FindsTheExactNearestDistanceForQueriesFarOffTheCloud) {
  // The leaf scan runs in float; the answer's distance must still be the double one, and the
  // point the true nearest up to float rounding.
  std::mt19937_64 rng(7);
  const Points pts = random_cloud(rng, 6000, 0.2);
  const KdTree tree(pts);
  for (const Eigen::Vector3d& p : random_cloud(rng, 200, 4.0)) {
    const Neighbour n = tree.nearest(p);
    DOUBLES_EQUAL(brute_nearest_d2(pts, p), n.squared_distance, 1e-12 * n.squared_distance);
    DOUBLES_EQUAL((pts[n.index] - p).squaredNorm(), n.squared_distance, 0.0);
  }
}

TEST(KdTree, AnEmptyTreeAnswersInfinity) {
  const KdTree tree{Points{}};
  CHECK(std::isinf(tree.nearest(Eigen::Vector3d::Zero()).squared_distance));
}

TEST_GROUP(Weopa) {
  ModelCloud model = make_model_cloud(sample_surface(test::bracket(), 4000, 1));
  // Fresh surface samples (not the model's) mapped by a known similarity, with optional noise.
  Points scan_of(const Similarity& part_to_scan, double noise_m) const {
    std::mt19937_64 rng(5);
    std::normal_distribution<double> g(0, noise_m);
    Points out;
    for (const auto& p : sample_surface(test::bracket(), 1500, 2))
      out.push_back(part_to_scan.apply(p) + Eigen::Vector3d(g(rng), g(rng), g(rng)));
    return out;
  }
};

TEST(Weopa, RecoversAKnownTransformWithScale) {
  Similarity truth;
  truth.scale = 1.07;
  truth.rotation = Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  truth.translation = {0.4, -0.2, 0.9};
  const Points scan = scan_of(truth, 0.0005);
  const WeopaResult r = iterative_weopa(scan, {}, model, IterativeWeopaConfig{});
  CHECK(r.valid);
  const Similarity est = r.transform.inverse();  // part -> scan
  // The model is 4000 discrete samples (~2 mm apart), which bounds how exactly a fit can land.
  DOUBLES_EQUAL(truth.scale, est.scale, 0.012);
  CHECK(Eigen::AngleAxisd(est.rotation.transpose() * truth.rotation).angle() < 2.0 * M_PI / 180);
  CHECK((est.translation - truth.translation).norm() < 0.005);
  CHECK(r.mse_m2 < 2e-6);
}

TEST(Weopa, RigidModeKeepsTheScaleAtOne) {
  Similarity truth;
  truth.rotation = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  truth.translation = {0.1, 0.0, 0.0};
  IterativeWeopaConfig cfg;
  cfg.fit.estimate_scale = false;
  const WeopaResult r = iterative_weopa(scan_of(truth, 0.0), {}, model, cfg);
  DOUBLES_EQUAL(1.0, r.transform.scale, 1e-12);
  CHECK((r.transform.inverse().translation - truth.translation).norm() < 0.004);
}

TEST(Weopa, TakesNewtonStepsNearTheMinimum) {
  Similarity truth;
  truth.translation = {0.002, 0.001, 0.0};
  const WeopaResult r = fit_weopa(scan_of(truth, 0.0), {}, model.tree, Similarity{}, WeopaConfig{});
  CHECK(r.newton_steps > 0);
  CHECK(r.iterations <= WeopaConfig{}.max_iterations);
}

TEST(Weopa, StopsAfterTheConfiguredNumberOfStartsWithoutANewMinimum) {
  IterativeWeopaConfig cfg;
  cfg.max_restarts_without_new_minimum = 7;
  cfg.max_restarts = 1000;
  const WeopaResult r = iterative_weopa(scan_of(Similarity{}, 0.0), {}, model, cfg);
  // Every start that finds no new minimum counts, the principled ones included (paper's k).
  CHECK(r.starts >= 7 + r.minima);
  CHECK(r.starts <= 5 + 7 * (r.minima + 1));
  cfg.max_restarts = 3;
  CHECK_EQUAL(3, iterative_weopa(scan_of(Similarity{}, 0.0), {}, model, cfg).starts);
}

TEST(Weopa, AnEmptyScanGivesAnInvalidResult) {
  CHECK_FALSE(iterative_weopa(Points{}, {}, model, IterativeWeopaConfig{}).valid);
  CHECK_FALSE(fit_weopa(Points{Eigen::Vector3d::Zero()}, {1.0, 2.0}, model.tree, Similarity{}, WeopaConfig{}).valid);
}

TEST_GROUP(Symmetry){};

TEST(Symmetry, ARotationByOneBladePitchIsNoErrorForACyclicPart) {
  const Symmetry s = test::cyclic(12);
  const Eigen::Matrix3d truth = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d est(Eigen::AngleAxisd(M_PI / 6 + 0.01, Eigen::Vector3d::UnitZ()));
  DOUBLES_EQUAL(0.01, rotation_error_rad(est, truth, s), 1e-9);
  DOUBLES_EQUAL(M_PI / 6 + 0.01, rotation_error_rad(est, truth, Symmetry{}), 1e-9);
}

TEST(Symmetry, DetectsTheBladeCountOfADisc) {
  const TriangleMesh disc = test::bladed_disc(0.06, 9, 0.03);
  const Symmetry s = detect_symmetry(sample_surface(disc, 20000, 1), sample_surface(disc, 500, 2));
  CHECK(s.kind == SymmetryKind::kCyclic);
  CHECK_EQUAL(9, s.order);
  CHECK(std::abs(s.axis.z()) > 0.99);
  const TriangleMesh b = test::bracket();
  CHECK(detect_symmetry(sample_surface(b, 20000, 1), sample_surface(b, 500, 2)).kind == SymmetryKind::kNone);
}

TEST(Symmetry, ParsesTheManifestNotation) {
  Symmetry s;
  CHECK(parse_symmetry("cyclic:12:0,0,1:flip", s));
  CHECK_EQUAL(12, s.order);
  CHECK(s.flip);
  CHECK(parse_symmetry("continuous:1,0,0", s));
  CHECK(s.kind == SymmetryKind::kContinuous);
  CHECK_FALSE(parse_symmetry("cyclic:0", s));
  CHECK_FALSE(parse_symmetry("cyclic:x", s));
  CHECK_FALSE(parse_symmetry("spiral", s));
  CHECK_FALSE(parse_symmetry("continuous:0,0,0", s));
}

TEST(KdTree, AHintedSearchGivesTheSameAnswerAsAPlainOne) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  Points pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  const KdTree tree(pts);
  for (int q = 0; q < 300; ++q) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const Neighbour plain = tree.nearest(p);
    // Near hints (last iteration's match), far hints and an out-of-range hint.
    for (const std::uint32_t hint : {plain.index, static_cast<std::uint32_t>(q * 7), 999999U}) {
      const Neighbour hinted = tree.nearest(p, hint);
      DOUBLES_EQUAL(plain.squared_distance, hinted.squared_distance, 0.0);
    }
  }
}
