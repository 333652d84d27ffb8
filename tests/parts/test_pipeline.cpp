// The PCL edge and the command-line tool, end to end over files.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hybridcell/parts/baselines.hpp"
#include "hybridcell/parts/feature_baseline.hpp"
#include "hybridcell/parts/feature_seeds.hpp"
#include "hybridcell/parts/kdtree.hpp"
#include "hybridcell/parts/mesh.hpp"
#include "hybridcell/parts/part_set.hpp"
#include "hybridcell/parts/scan_io.hpp"
#include "hybridcell/parts/segmentation.hpp"
#include "test_meshes.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::parts;
using hybridcell::scanner::rest_on_table;

namespace {

std::string run_command(const std::string& cmd, int& status) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  status = pclose(p);
  status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

}  // namespace

TEST_GROUP(Segmentation) {
  test::TableScene scene;
  TriangleMesh a = test::bladed_disc(0.06, 12, 0.03), b = test::bracket();
};

TEST(Segmentation, FindsTheTableAndOneClusterPerPart) {
  const auto scan = scene.scan({{&a, rest_on_table(a, Eigen::Matrix3d::Identity(), 0.1, {-0.1, 0}, 0)},
                                {&b, rest_on_table(b, Eigen::Matrix3d::Identity(), 0.2, {0.12, 0.05}, 0)}},
                               0.9, 0.4, 1);
  const Segmentation seg = segment_scene(scan.points, scan.sensor_origin, SegmentationConfig{});
  CHECK(seg.ok());
  CHECK_EQUAL(2U, seg.clusters.size());
  CHECK(seg.plane.head<3>().dot(Eigen::Vector3d::UnitZ()) > 0.999);
  DOUBLES_EQUAL(0.0, seg.plane[3], 0.003);
}

TEST(Segmentation, DropsClustersTooSmallToBeAPart) {
  const TriangleMesh crumb = make_box({0.008, 0.008, 0.008});
  const auto scan = scene.scan({{&crumb, rest_on_table(crumb, Eigen::Matrix3d::Identity(), 0, {0, 0}, 0)}}, 0.9, 0.4, 2);
  const Segmentation seg = segment_scene(scan.points, scan.sensor_origin, SegmentationConfig{});
  CHECK(seg.ok());
  CHECK_EQUAL(0U, seg.clusters.size());
}

TEST(Segmentation, ReportsAMissingTableInsteadOfGuessing) {
  Points scatter;
  for (int i = 0; i < 3000; ++i) scatter.emplace_back(0.001 * (i % 97), 0.13 * std::sin(i), 0.2 * std::cos(0.7 * i));
  const Segmentation seg = segment_scene(scatter, Eigen::Vector3d(0, 0, 1), SegmentationConfig{});
  CHECK_FALSE(seg.ok());
  STRCMP_CONTAINS("no table plane", seg.error.c_str());
  CHECK_FALSE(segment_scene(Points{}, Eigen::Vector3d::Zero(), SegmentationConfig{}).ok());
}

TEST_GROUP(Baselines){};

TEST(Baselines, IcpAndGicpIdentifyAnEasyPart) {
  test::TableScene scene;
  const std::vector<TriangleMesh> meshes = {test::bladed_disc(0.06, 12, 0.03), test::bracket()};
  std::vector<PartModel> models = {make_part_model("DISC", meshes[0], 4000, test::cyclic(12)),
                                   make_part_model("BRACKET", meshes[1], 4000, Symmetry{})};
  const auto scan = scene.scan({{&meshes[1], rest_on_table(meshes[1], Eigen::Matrix3d::Identity(), 0.3, {0, 0}, 0)}}, 0.8, 1.0, 3);
  const Points cluster = test::points_with_label(scan, 1);
  for (const auto method : {BaselineMethod::kIcp, BaselineMethod::kGicp}) {
    BaselineConfig cfg;
    cfg.method = method;
    const BaselineIdentifier id(models, cfg);
    STRCMP_EQUAL("BRACKET", id.identify(cluster, scan.sensor_origin, KinectNoiseModel{}).part.c_str());
  }
}

// The general set's baseline registers from FPFH matches alone (no principled start): the
// general set's lever, turned 150 degrees about the vertical, against itself and the flange.
TEST(Baselines, TheFeatureBaselineRanksAnUntunedPartFirstFromFeatures) {
  test::TableScene scene;
  const std::string dir = std::string(HC_SOURCE_DIR) + "/data/parts_general/meshes/";
  const PartSet set = load_mesh_list({dir + "flange.stl", dir + "lever.stl"}, 0.001);
  CHECK_TEXT(set.ok(), set.error.c_str());
  const std::vector<PartModel> models = {
      make_part_model("FLANGE", set.parts[0].mesh, 6000, Symmetry{}),
      make_part_model("LEVER", set.parts[1].mesh, 6000, Symmetry{})};
  const Similarity truth =
      rest_on_table(set.parts[1].mesh, Eigen::Matrix3d::Identity(), 2.6, {0, 0}, 0);
  const auto scan = scene.scan({{&set.parts[1].mesh, truth}}, 0.8, 1.0, 4);
  const FeatureBaseline id(models, {&set.parts[0].mesh, &set.parts[1].mesh},
                           FeatureBaselineConfig{});
  const Identification r =
      id.identify(test::points_with_label(scan, 1), scan.sensor_origin, KinectNoiseModel{});
  // The right part ranks first by far; whether the pose is also right is what the benchmark
  // measures (RANSAC over FPFH matches often lands 35-180 degrees off on this flat lever).
  CHECK_EQUAL(2U, r.ranking.size());
  STRCMP_EQUAL("LEVER", r.ranking.front().name.c_str());
  CHECK(r.ranking[1].mse_m2 > 5 * r.ranking.front().mse_m2);
  CHECK_FALSE(
      id.identify(Points(5, Eigen::Vector3d::Zero()), scan.sensor_origin, KinectNoiseModel{})
          .known);
}

TEST(Baselines, TheFpfhGlobalStageSeedsEveryCandidateWithoutSpoilingTheAnswer) {
  test::TableScene scene;
  const std::vector<TriangleMesh> meshes = {test::bladed_disc(0.06, 12, 0.03), test::bracket()};
  const std::vector<PartModel> models = {make_part_model("DISC", meshes[0], 6000, test::cyclic(12)),
                                         make_part_model("BRACKET", meshes[1], 6000, Symmetry{})};
  const Similarity truth = rest_on_table(meshes[1], Eigen::Matrix3d::Identity(), 2.2, {0, 0}, 0);
  const auto scan = scene.scan({{&meshes[1], truth}}, 0.8, 0.7, 26);
  const Points cluster = test::points_with_label(scan, 1);
  const FeatureSeeder seeder(models, {&meshes[0], &meshes[1]}, FeatureSeedConfig{});
  const std::vector<FeatureHypothesis> h = seeder.hypotheses(cluster, scan.sensor_origin);
  CHECK_EQUAL(2U, h.size());
  CHECK(h[1].found);
  // RANSAC's hypothesis is only a start (on this bracket it lands tens of degrees off); printed.
  const Similarity seeded = h[1].scan_to_model.inverse();
  std::printf("FPFH hypothesis: %.1f deg, %.1f mm from the truth, %.2f inliers\n",
              rotation_error_rad(seeded.rotation, truth.rotation, Symmetry{}) * 180 / M_PI,
              translation_error_m(seeded, truth, Symmetry{}) * 1e3, h[1].inlier_fraction);
  CHECK(h[1].inlier_fraction >= FeatureSeedConfig{}.inlier_fraction);
  // WEOPA refines the seed: the answer is the bracket at its pose.
  const Identification id = identify_cluster(cluster, scan.sensor_origin, models, IdentifyConfig{},
                                             seeder.seeds(cluster, scan.sensor_origin));
  CHECK(id.known);
  STRCMP_EQUAL("BRACKET", id.part.c_str());
  CHECK(rotation_error_rad(id.ranking.front().pose.rotation, truth.rotation, Symmetry{}) <
        2 * M_PI / 180);
  // Too few points for descriptors: no hypothesis, never an exception.
  for (const FeatureHypothesis& x :
       seeder.hypotheses(Points(5, Eigen::Vector3d::Zero()), scan.sensor_origin))
    CHECK_FALSE(x.found);
}

TEST_GROUP(Files){};

// data/parts_general (bench_registration --general-trials): every mesh loads, is 5-25 cm, and
// each look-alike differs from its part as set.json says (0.9x size, mirror image, cut shorter).
TEST(Files, TheGeneralPartSetHoldsItsPartsAndLookAlikes) {
  const std::string dir = std::string(HC_SOURCE_DIR) + "/data/parts_general/";
  std::ifstream in(dir + "set.json");
  CHECK(in.good());
  const nlohmann::json set = nlohmann::json::parse(in);
  std::map<std::string, Box> boxes;
  int report = 0, tune = 0;
  for (const auto& p : set["parts"]) {
    TriangleMesh mesh;
    std::string error;
    CHECK_TEXT(hybridcell::model::load_mesh(dir + p["mesh"].get<std::string>(),
                                            set["units_to_m"].get<double>(), &mesh, &error),
               error.c_str());
    const Box box = bounding_box(mesh.vertices);
    const double largest = box.size().maxCoeff();
    CHECK_TEXT(largest >= 0.05 && largest <= 0.25, p["name"].get<std::string>().c_str());
    boxes[p["name"].get<std::string>()] = box;
    (p["half"] == "report" ? report : tune) += 1;
  }
  CHECK(report >= 6 && tune >= 6);
  for (const auto& p : set["parts"]) {
    if (!p.contains("lookalike_of")) continue;
    const Eigen::Vector3d a = boxes[p["name"].get<std::string>()].size(),
                          b = boxes[p["lookalike_of"].get<std::string>()].size();
    const std::string change = p["change"].get<std::string>();
    if (change == "scale 0.9") CHECK(a.isApprox(0.9 * b, 1e-3));
    if (change == "mirror") CHECK(a.isApprox(b, 1e-3));
    Eigen::Index longest = 0;
    b.maxCoeff(&longest);
    if (change.rfind("cut", 0) == 0) DOUBLES_EQUAL(0.88 * b[longest], a[longest], 0.003);
  }
}

// The manifest's and the meshes' own error values are tested with the loader (tests/model).
TEST(Files, BadScansGiveErrorsThatNameTheFile) {
  STRCMP_CONTAINS("no such scan", load_scan("/nonexistent.pcd").error.c_str());
  std::ofstream("/tmp/hc_parts_bad.pcd") << "VERSION 0.7\nFIELDS x y z\nPOINTS banana\n";
  STRCMP_CONTAINS("hc_parts_bad.pcd: scan has no points", load_scan("/tmp/hc_parts_bad.pcd").error.c_str());
}

TEST(Files, ABadManifestOrMeshIsTheLoadersErrorNotAnException) {
  STRCMP_CONTAINS("no such mesh file", load_mesh_list({"/nonexistent.stl"}, 1.0).error.c_str());
  std::ofstream("/tmp/hc_parts_bad.json") << "{\"parts\": [";
  STRCMP_CONTAINS("not valid JSON", load_manifest("/tmp/hc_parts_bad.json").error.c_str());
  std::ofstream("/tmp/hc_parts_in_product.json")
      << R"({"format": "hybridcell-assembly/1", "units": "m", "parts": [{"name": "X", "mesh": "x.stl", "in_product": "yes"}]})";
  const PartSet set = load_manifest("/tmp/hc_parts_in_product.json");
  STRCMP_CONTAINS("hc_parts_in_product.json: ", set.error.c_str());
  STRCMP_CONTAINS("boolean", set.error.c_str());
  CHECK(set.parts.empty());
}

TEST(Files, AMalformedSymmetryIsAnErrorNamingThePart) {
  const std::string mesh = HC_SOURCE_DIR "/data/jet_engine/meshes/exhaust_turbine.stl";
  std::ofstream("/tmp/hc_parts_bad_sym.json")
      << R"({"format": "hybridcell-assembly/1", "parts": [{"name": "T", "mesh": ")" << mesh
      << R"(", "symmetry": "cyclic:banana"}]})";
  const PartSet set = load_manifest("/tmp/hc_parts_bad_sym.json");
  STRCMP_CONTAINS("hc_parts_bad_sym.json: part 'T': malformed \"symmetry\"", set.error.c_str());
  CHECK(set.parts.empty());
}

TEST(Files, ADepthFrameWithoutPointsIsRefusedBeforePclReadsIt) {
  // A frame whose view the worker blocks: a well-formed header declaring no points. PCL's reader
  // would index the empty cloud (UBSan); the scan is refused with the file's name instead.
  std::ofstream("/tmp/hc_parts_empty.pcd") << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                              "WIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 1.8 1 0 0 0\nPOINTS 0\nDATA binary\n";
  STRCMP_CONTAINS("hc_parts_empty.pcd: scan has no points", load_scan("/tmp/hc_parts_empty.pcd").error.c_str());
  std::ofstream("/tmp/hc_parts_nocount.pcd") << "VERSION 0.7\nFIELDS x y z\nDATA ascii\n1 2 3\n";
  STRCMP_CONTAINS("no POINTS count", load_scan("/tmp/hc_parts_nocount.pcd").error.c_str());
}

TEST(Files, ScansWithDoubleOrIntegerCoordinatesReadAsTheirValuesAndMissingFieldsAreNamed) {
  // PCL's typed conversion to PointXYZ copies float fields only: a PLY in doubles came back as
  // three points at the origin (issue 24). Every numeric type PLY and PCD declare reads as its
  // value; a scan without x, y or z is an error naming the field and the fields there are.
  const auto ply = [](const char* path, const char* type, const char* rows) {
    std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty " << type
                        << " x\nproperty " << type << " y\nproperty " << type << " z\nend_header\n"
                        << rows;
  };
  ply("/tmp/hc_parts_double.ply", "double", "0.1 0.2 0.3\n0.4 0.5 0.6\n0.7 0.8 1.25\n");
  const ScanFile d = load_scan("/tmp/hc_parts_double.ply");
  CHECK_TEXT(d.ok(), d.error.c_str());
  LONGS_EQUAL(3, d.points.size());
  DOUBLES_EQUAL(0.4, d.points[1].x(), 1e-12);
  DOUBLES_EQUAL(1.25, d.points[2].z(), 1e-12);
  ply("/tmp/hc_parts_int.ply", "int", "1 2 3\n-4 5 6\n7 8 9\n");
  const ScanFile i = load_scan("/tmp/hc_parts_int.ply");
  CHECK_TEXT(i.ok(), i.error.c_str());
  DOUBLES_EQUAL(-4.0, i.points[1].x(), 0);
  std::ofstream("/tmp/hc_parts_double.pcd")
      << "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\n"
         "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 1.8 1 0 0 0\n"
         "POINTS 2\nDATA ascii\n0.5 0.25 2\nnan 0 0\n";
  const ScanFile p = load_scan("/tmp/hc_parts_double.pcd");
  CHECK_TEXT(p.ok(), p.error.c_str());
  LONGS_EQUAL(1, p.points.size());
  LONGS_EQUAL(1, p.dropped_non_finite);
  DOUBLES_EQUAL(0.25, p.points[0].y(), 1e-12);
  DOUBLES_EQUAL(1.8, p.sensor_origin.z(), 1e-6);
  std::ofstream("/tmp/hc_parts_noz.pcd")
      << "VERSION 0.7\nFIELDS x y intensity\nSIZE 4 4 4\nTYPE F F F\n"
         "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  STRCMP_CONTAINS("hc_parts_noz.pcd: scan has no 'z' field (fields: x y intensity)",
                  load_scan("/tmp/hc_parts_noz.pcd").error.c_str());
}

TEST(Files, AMeshWithANanCoordinateIsRefusedNamingTheFileAndLine) {
  // An OFF file (assimp's reader carries on past "nan" with a finite value): the loader refuses
  // the token, naming file and line, instead of handing registration a corrupt model.
  std::ofstream("/tmp/hc_parts_nan.off") << "OFF\n4 4 0\n0 0 0\n1 0 0\n0 nan 0\n0 0 1\n"
                                            "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const std::string error = load_mesh_list({"/tmp/hc_parts_nan.off"}, 1.0).error;
  STRCMP_CONTAINS("hc_parts_nan.off", error.c_str());
  STRCMP_CONTAINS("line 5: 'nan' is not a finite coordinate", error.c_str());
}

TEST(Files, AModelSetWhoseSizesCannotBeTheScansGetsAUnitsHint) {
  // The scan holds the exhaust turbine at its true size; the same mesh read 1000x too large
  // (millimetres declared as metres) or 1000x too small cannot be it, whatever the fit says.
  const std::string mesh = HC_SOURCE_DIR "/data/jet_engine/meshes/exhaust_turbine.stl";
  const PartSet right = load_mesh_list({mesh}, 1.0);
  CHECK_TEXT(right.ok(), right.error.c_str());
  const Points cluster = sample_surface(right.parts[0].mesh, 400, 7);
  STRCMP_EQUAL("", units_hint(cluster, right).c_str());
  const std::string big = units_hint(cluster, load_mesh_list({mesh}, 1000.0));
  STRCMP_CONTAINS("check the units of the models (mm declared as m?)", big.c_str());
  const std::string small = units_hint(cluster, load_mesh_list({mesh}, 0.001));
  STRCMP_CONTAINS("(m declared as mm?)", small.c_str());
}

TEST(Files, TheJetEngineManifestLoadsWithTheBladeSymmetries) {
  const PartSet set = load_manifest(HC_SOURCE_DIR "/data/jet_engine/manifest.json");
  CHECK_TEXT(set.ok(), set.error.c_str());
  for (const auto& p : set.parts)
    if (p.name == "FIRST COMPRESSOR") {
      CHECK(p.symmetry.kind == SymmetryKind::kCyclic);
      CHECK_EQUAL(12, p.symmetry.order);
      CHECK(p.symmetry.flip);
    }
}

namespace {

// RMS distance (m) from the probe, moved by r about c, to the nearest surface sample.
double rms_moved(const Points& surface, const Points& probe, const Eigen::Matrix3d& r, const Eigen::Vector3d& c) {
  const KdTree tree(surface);
  double sum = 0;
  for (const auto& p : probe) sum += tree.nearest(r * (p - c) + c).squared_distance;
  return std::sqrt(sum / static_cast<double>(probe.size()));
}

}  // namespace

TEST(Files, EveryStatedJetEngineSymmetryMapsThePartOntoItself) {
  const PartSet set = load_manifest(HC_SOURCE_DIR "/data/jet_engine/manifest.json");
  CHECK_TEXT(set.ok(), set.error.c_str());
  CHECK_EQUAL(12U, set.parts.size());
  for (const auto& p : set.parts) {
    const Symmetry& s = p.symmetry;
    CHECK_TEXT(s.kind != SymmetryKind::kNone, p.name.c_str());
    const Points surface = sample_surface(p.mesh, 20000, 21), probe = sample_surface(p.mesh, 400, 22);
    const double floor = rms_moved(surface, probe, Eigen::Matrix3d::Identity(), s.center);
    // Continuous: the tessellated tube holds a 7.5 degree step (48 segments); cyclic: one order step.
    const double step = s.kind == SymmetryKind::kCyclic ? 2 * M_PI / s.order : 2 * M_PI / 48;
    const double turned = rms_moved(surface, probe, Eigen::Matrix3d(Eigen::AngleAxisd(step, s.axis)), s.center);
    CHECK_TEXT(turned < 1.5 * floor, (p.name + " is not symmetric under its stated turn").c_str());
    if (s.flip) {
      const double flipped = rms_moved(surface, probe, Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, s.flip_axis)), s.center);
      CHECK_TEXT(flipped < 1.5 * floor, (p.name + " is not symmetric under its flip").c_str());
    } else {
      const Eigen::Matrix3d half_turn(Eigen::AngleAxisd(M_PI, s.axis.unitOrthogonal()));
      CHECK_TEXT(rms_moved(surface, probe, half_turn, s.center) > 3 * floor, (p.name + " has an unstated flip").c_str());
    }
  }
}

TEST(Files, TheManifestSymmetryOverridesTheDetectedOne) {
  // Detection finds the 16-blade turbine 17-fold (known gap); the generator's manifest says 16.
  const std::string mesh = HC_SOURCE_DIR "/data/jet_engine/meshes/exhaust_turbine.stl";
  const PartSet detected = load_mesh_list({mesh}, 1.0);
  CHECK_TEXT(detected.ok(), detected.error.c_str());
  std::ofstream("/tmp/hc_parts_given_sym.json")
      << R"({"format": "hybridcell-assembly/1", "units": "m", "parts": [{"name": "T", "mesh": ")"
      << mesh << R"(", "symmetry": "cyclic:16:0,0,1:flip"}]})";
  const PartSet given = load_manifest("/tmp/hc_parts_given_sym.json");
  CHECK_TEXT(given.ok(), given.error.c_str());
  const Symmetry& s = given.parts[0].symmetry;
  CHECK(s.kind == SymmetryKind::kCyclic);
  CHECK_EQUAL(16, s.order);
  CHECK(s.flip);
  CHECK(detected.parts[0].symmetry.order != 16);  // else this test shows nothing
  DOUBLES_EQUAL(0.01, s.center.z(), 1e-4);           // the hub's mid-plane, on the axis
  DOUBLES_EQUAL(0.0, s.center.head<2>().norm(), 1e-4);
  // The control points judge with it: one blade pitch (22.5 deg) off is no rotation error.
  const Eigen::Matrix3d truth = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d one_pitch(Eigen::AngleAxisd(2 * M_PI / 16, Eigen::Vector3d::UnitZ()));
  DOUBLES_EQUAL(0.0, rotation_error_rad(one_pitch, truth, s), 1e-9);
  CHECK(rotation_error_rad(one_pitch, truth, detected.parts[0].symmetry) > 1.0 * M_PI / 180);
  const ModelBuild b = build_models(given, {}, 2000);
  CHECK_EQUAL(16, b.models.at(0).symmetry.order);
  DOUBLES_EQUAL(0.01, b.models.at(0).symmetry.center.z(), 1e-4);
}

TEST_GROUP(IdentifyPartCli){};

TEST(IdentifyPartCli, PrintsThePartOfEachClusterAsJson) {
  test::TableScene scene;
  const TriangleMesh disc = test::bladed_disc(0.06, 12, 0.03), br = test::bracket();
  // Write the candidate meshes as STL through an ASCII writer so the tool reads real files.
  auto write_stl = [](const TriangleMesh& m, const std::string& path) {
    std::ofstream f(path);
    f << "solid t\n";
    for (const auto& t : m.triangles) {
      f << "facet normal 0 0 0\nouter loop\n";
      for (int k = 0; k < 3; ++k) {
        const auto& v = m.vertices[t[static_cast<std::size_t>(k)]];
        f << "vertex " << v.x() << " " << v.y() << " " << v.z() << "\n";
      }
      f << "endloop\nendfacet\n";
    }
    f << "endsolid t\n";
  };
  write_stl(disc, "/tmp/hc_parts_disc.stl");
  write_stl(br, "/tmp/hc_parts_bracket.stl");
  const auto scan = scene.scan({{&br, rest_on_table(br, Eigen::Matrix3d::Identity(), 0.9, {0.05, 0}, 0)}}, 0.8, 0.2, 4);
  STRCMP_EQUAL("", hybridcell::scanner::write_pcd("/tmp/hc_parts_scene.pcd", scan.points, scan.sensor_origin).c_str());
  int status = -1;
  const std::string out = run_command(std::string(HC_BIN_DIR "/identify_part") +
                                  " --mesh /tmp/hc_parts_disc.stl --mesh /tmp/hc_parts_bracket.stl --scan /tmp/hc_parts_scene.pcd",
                              status);
  CHECK_EQUAL_TEXT(0, status, out.c_str());
  const nlohmann::json j = nlohmann::json::parse(out, nullptr, false);
  CHECK_TEXT(!j.is_discarded(), out.c_str());
  CHECK_EQUAL(1U, j["clusters"].size());
  STRCMP_EQUAL("hc_parts_bracket", j["clusters"][0]["part"].get<std::string>().c_str());
  CHECK(j["clusters"][0].contains("runner_up"));
  CHECK(j["clusters"][0]["pose"].contains("quaternion_wxyz"));

  run_command(std::string(HC_BIN_DIR "/identify_part") + " --mesh /tmp/hc_parts_disc.stl --scan /nonexistent.pcd", status);
  CHECK_EQUAL(2, status);
  run_command(std::string(HC_BIN_DIR "/identify_part") + " --scan /tmp/hc_parts_scene.pcd", status);
  CHECK_EQUAL(2, status);
  // --range sizes the segmentation for the camera distance; outside the Kinect's 0.4-4 m it is refused.
  const std::string ranged = run_command(std::string(HC_BIN_DIR "/identify_part") +
                                             " --mesh /tmp/hc_parts_disc.stl --mesh /tmp/hc_parts_bracket.stl --range 0.8"
                                             " --scan /tmp/hc_parts_scene.pcd",
                                         status);
  CHECK_EQUAL_TEXT(0, status, ranged.c_str());
  const nlohmann::json jr = nlohmann::json::parse(ranged, nullptr, false);
  CHECK_TEXT(!jr.is_discarded() && jr["clusters"].size() == 1U, ranged.c_str());
  STRCMP_EQUAL("hc_parts_bracket", jr["clusters"][0]["part"].get<std::string>().c_str());
  run_command(std::string(HC_BIN_DIR "/identify_part") + " --mesh /tmp/hc_parts_disc.stl --range 9 --scan /tmp/hc_parts_scene.pcd",
              status);
  CHECK_EQUAL(2, status);
}
