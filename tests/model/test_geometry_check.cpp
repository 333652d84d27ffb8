// model::check_meshes: each mesh fault the planner would otherwise plan silently (issue 23) is a
// finding naming the manifest, the part and its mesh file, on small OBJ files written here.
// A closed outward cube and the shipped jet engine have none.
#include <string>
#include <vector>

#include "hybridcell/model/geometry_check.hpp"
#include "hybridcell/model/manifest.hpp"
#include "model_files.hpp"

#include <CppUTest/TestHarness.h>

using hybridcell::model::Assembly;
using hybridcell::model::check_meshes;
using hybridcell::model::GeometryIssue;
using hybridcell::model::IssueSeverity;
using hybridcell::model::load_assembly;
using hybridcell::test::ScratchDir;

namespace {

// The cube's six faces as OBJ quads, counter-clockwise seen from outside.
const std::vector<std::string> kCubeFaces = {"1 4 3 2", "5 6 7 8", "1 2 6 5",
                                             "3 4 8 7", "1 5 8 4", "2 3 7 6"};

std::string reversed(const std::string& face) {
  std::vector<std::string> idx;
  std::string cur;
  for (char c : face + " ") {
    if (c == ' ') {
      idx.insert(idx.begin(), cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  std::string out;
  for (const std::string& i : idx) out += (out.empty() ? "" : " ") + i;
  return out;
}

// A cube of edge `size` (file units) with the given faces.
std::string cube_obj(double size, const std::vector<std::string>& faces) {
  std::string s;
  for (int i = 0; i < 8; ++i) {
    const int x = (i == 1 || i == 2 || i == 5 || i == 6) ? 1 : 0;
    const int y = (i == 2 || i == 3 || i == 6 || i == 7) ? 1 : 0;
    const int z = i >= 4 ? 1 : 0;
    s += "v " + std::to_string(size * x) + " " + std::to_string(size * y) + " " +
         std::to_string(size * z) + "\n";
  }
  for (const std::string& f : faces) s += "f " + f + "\n";
  return s;
}

}  // namespace

TEST_GROUP(GeometryCheck) {
  ScratchDir dir{"geometry"};
  // Findings for a one-part manifest "m.json" whose part "clip_4" uses `obj` as clip.obj.
  std::vector<GeometryIssue> findings(const std::string& obj, const std::string& units = "m") {
    (void)dir.write("clip.obj", obj);
    const std::string path =
        dir.write("m.json", R"({"format":"hybridcell-assembly/1","units":")" + units +
                                R"(","parts":[{"name":"clip_4","mesh":"clip.obj"}]})");
    Assembly a;
    std::string error;
    CHECK_TEXT(load_assembly(path, &a, &error), error.c_str());
    return check_meshes(a);
  }
  // The one finding of `kind`; fails the test when there is none.
  GeometryIssue only(const std::vector<GeometryIssue>& all, const std::string& kind) {
    for (const GeometryIssue& i : all) {
      if (i.kind == kind) {
        STRCMP_EQUAL("clip_4", i.part.c_str());
        STRCMP_EQUAL("clip.obj", i.file.c_str());
        STRCMP_CONTAINS(((dir.path / "m.json").string() + ": part 'clip_4' (clip.obj): ").c_str(),
                        i.message.c_str());
        return i;
      }
    }
    FAIL(("no " + kind + " finding").c_str());
    return {};
  }
};

TEST(GeometryCheck, AClosedOutwardCubeHasNoFindings) {
  LONGS_EQUAL(0, findings(cube_obj(0.05, kCubeFaces)).size());
}

TEST(GeometryCheck, AnOpenMeshIsAWarningCountingItsBorderEdges) {
  std::vector<std::string> faces = kCubeFaces;
  faces.pop_back();
  const GeometryIssue i = only(findings(cube_obj(0.05, faces)), "open-mesh");
  CHECK(i.severity == IssueSeverity::kWarning);
  STRCMP_CONTAINS("mesh is open: 4 edges border only one triangle", i.message.c_str());
}

TEST(GeometryCheck, AFaceWoundTheWrongWayIsAnInconsistentOrientation) {
  std::vector<std::string> faces = kCubeFaces;
  faces[2] = reversed(faces[2]);
  const GeometryIssue i = only(findings(cube_obj(0.05, faces)), "inconsistent-orientation");
  CHECK(i.severity == IssueSeverity::kWarning);
}

TEST(GeometryCheck, AnInsideOutCubeIsAWarning) {
  std::vector<std::string> faces;
  for (const std::string& f : kCubeFaces) faces.push_back(reversed(f));
  CHECK(only(findings(cube_obj(0.05, faces)), "inside-out").severity == IssueSeverity::kWarning);
}

TEST(GeometryCheck, ADoubleSidedSheetEnclosesNoVolumeAndIsAnError) {
  const std::string sheet =
      "v 0 0 0\nv 0.05 0 0\nv 0.05 0.05 0\nv 0 0.05 0\nf 1 2 3 4\nf 4 3 2 1\n";
  const std::vector<GeometryIssue> all = findings(sheet);
  const GeometryIssue i = only(all, "zero-volume");
  CHECK(i.severity == IssueSeverity::kError);
  STRCMP_CONTAINS("double-sided", i.message.c_str());
  CHECK(hybridcell::model::refuses(all, false));
}

TEST(GeometryCheck, APartOfOnlyZeroAreaTrianglesIsAnError) {
  // Collinear up to rounding: load_mesh's exact zero-area test lets them through.
  const std::string slivers =
      "v 0 0 0\nv 0.05 0 0\nv 0.1 1e-12 0\nv 0.1 0 1e-12\nf 1 2 3\nf 1 2 4\nf 1 3 4\n";
  const GeometryIssue i = only(findings(slivers), "degenerate-triangles");
  CHECK(i.severity == IssueSeverity::kError);
  STRCMP_CONTAINS("all 3 triangles have zero area", i.message.c_str());
}

TEST(GeometryCheck, ASliverAmongGoodTrianglesIsAWarning) {
  std::string obj = cube_obj(0.05, kCubeFaces) + "v 0.025 0 1e-13\nf 1 2 9\n";
  const GeometryIssue i = only(findings(obj), "degenerate-triangles");
  CHECK(i.severity == IssueSeverity::kWarning);
  STRCMP_CONTAINS("1 of 13 triangles have zero area", i.message.c_str());
}

TEST(GeometryCheck, MillimetreMeshesDeclaredAsMetresAreImplausiblyLarge) {
  const GeometryIssue i = only(findings(cube_obj(250, kCubeFaces), "m"), "implausible-size");
  CHECK(i.severity == IssueSeverity::kWarning);
  STRCMP_CONTAINS("part is 250 m across, implausible with \"units\": \"m\"", i.message.c_str());
  STRCMP_CONTAINS("millimetres", i.message.c_str());
  CHECK_FALSE(hybridcell::model::refuses({i}, false));
  CHECK(hybridcell::model::refuses({i}, true));
}

TEST(GeometryCheck, MetreMeshesDeclaredAsMillimetresAreImplausiblySmall) {
  const GeometryIssue i = only(findings(cube_obj(0.25, kCubeFaces), "mm"), "implausible-size");
  STRCMP_CONTAINS("part is 0.25 mm across", i.message.c_str());
}

TEST(GeometryCheck, TheShippedJetEngineHasNoFindings) {
  Assembly a;
  std::string error;
  CHECK_TEXT(load_assembly(HC_SOURCE_DIR "/data/jet_engine/manifest.json", &a, &error),
             error.c_str());
  const std::vector<GeometryIssue> all = check_meshes(a);
  CHECK_TEXT(all.empty(), all.empty() ? "" : all.front().message.c_str());
}
