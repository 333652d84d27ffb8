// model::load_assembly: the one manifest parser. Every way a manifest or a mesh it names can be
// wrong gives an error value naming the file (and the part, where there is one); nothing throws
// and nothing half-loaded escapes. The shipped jet engine loads whole.
#include <filesystem>
#include <string>

#include "hybridcell/model/manifest.hpp"
#include "model_files.hpp"

#include <CppUTest/TestHarness.h>

using hybridcell::model::Assembly;
using hybridcell::model::load_assembly;
using hybridcell::test::ScratchDir;

namespace {

const std::string kJetEngine = HC_SOURCE_DIR "/data/jet_engine/manifest.json";

// A manifest of the given parts array (JSON text) with the format line.
std::string manifest(const std::string& parts, const std::string& extra = "") {
  return R"({"format":"hybridcell-assembly/1",)" + extra + R"("parts":)" + parts + "}";
}

}  // namespace

TEST_GROUP(Assembly) {
  ScratchDir dir{"manifest"};
  void setup() override { (void)dir.write("cube.obj", hybridcell::test::kCubeObj); }
  // The error of loading `json` as <dir>/m.json, or "" when it loads.
  std::string error_of(const std::string& json) {
    Assembly a;
    std::string error;
    if (load_assembly(dir.write("m.json", json), &a, &error)) return "";
    return error;
  }
  std::string path() const { return (dir.path / "m.json").string(); }
};

TEST(Assembly, AMissingManifestIsAnErrorNamingTheFile) {
  Assembly a;
  std::string error;
  CHECK_FALSE(load_assembly("/nonexistent/manifest.json", &a, &error));
  STRCMP_EQUAL("cannot open manifest /nonexistent/manifest.json", error.c_str());
}

TEST(Assembly, BadJsonIsAnErrorNamingTheFile) {
  STRCMP_CONTAINS((path() + ": not valid JSON").c_str(), error_of("{\"parts\": [").c_str());
}

TEST(Assembly, AnotherFormatIsAnError) {
  STRCMP_CONTAINS("'format' must be \"hybridcell-assembly/1\"",
                  error_of(R"({"parts":[]})").c_str());
}

TEST(Assembly, AMissingMeshIsAnErrorNamingThePartAndTheMesh) {
  const std::string e = error_of(manifest(R"([{"name":"X","mesh":"nope.stl"}])"));
  STRCMP_CONTAINS((path() + ": part 'X': ").c_str(), e.c_str());
  STRCMP_CONTAINS("nope.stl: no such mesh file", e.c_str());
}

TEST(Assembly, AMeshAssimpCannotReadIsAnErrorNamingThePart) {
  (void)dir.write("broken.stl", std::string("\x01\x02\x03\x04\x05", 5));
  const std::string e = error_of(manifest(R"([{"name":"X","mesh":"broken.stl"}])"));
  STRCMP_CONTAINS("part 'X': ", e.c_str());
  STRCMP_CONTAINS("broken.stl: cannot read mesh", e.c_str());
}

TEST(Assembly, AnEmptyMeshIsAnErrorNamingThePart) {
  (void)dir.write("empty.stl", "solid x\nendsolid x\n");
  const std::string e = error_of(manifest(R"([{"name":"X","mesh":"empty.stl"}])"));
  STRCMP_CONTAINS("part 'X': ", e.c_str());
  STRCMP_CONTAINS("empty.stl", e.c_str());
}

TEST(Assembly, AUnitOtherThanMetresOrMillimetresIsAnError) {
  STRCMP_CONTAINS(
      "'units' must be \"m\" or \"mm\", not \"inch\"",
      error_of(manifest(R"([{"name":"X","mesh":"cube.obj"}])", R"("units":"inch",)")).c_str());
}

TEST(Assembly, ARepeatedPartNameIsAnErrorNamingThePart) {
  STRCMP_CONTAINS(
      "duplicate part name 'A'",
      error_of(manifest(R"([{"name":"A","mesh":"cube.obj"},{"name":"A","mesh":"cube.obj"}])"))
          .c_str());
}

TEST(Assembly, ABaseThatIsNoPartIsAnError) {
  STRCMP_CONTAINS(
      "base 'B' is not a part",
      error_of(manifest(R"([{"name":"A","mesh":"cube.obj"}])", R"("base":"B",)")).c_str());
}

TEST(Assembly, AKeyOfTheWrongTypeIsAnErrorNotAnException) {
  const std::string units =
      error_of(manifest(R"([{"name":"X","mesh":"cube.obj"}])", R"("units":5,)"));
  STRCMP_CONTAINS((path() + ": wrong type in manifest").c_str(), units.c_str());
  const std::string in_product =
      error_of(manifest(R"([{"name":"X","mesh":"cube.obj","in_product":"yes"}])"));
  STRCMP_CONTAINS("boolean", in_product.c_str());
  STRCMP_CONTAINS("malformed \"symmetry\"",
                  error_of(manifest(R"([{"name":"X","mesh":"cube.obj","symmetry":12}])")).c_str());
}

TEST(Assembly, AWholeNumberSettingOutOfRangeIsAnError) {
  const std::string parts = R"([{"name":"X","mesh":"cube.obj"}])";
  STRCMP_CONTAINS("'initial_k' must be a whole number",
                  error_of(manifest(parts, R"("planning":{"initial_k":1.2e118},)")).c_str());
  STRCMP_CONTAINS("'seed' must be a whole number",
                  error_of(manifest(parts, R"("planning":{"seed":-1},)")).c_str());
  STRCMP_CONTAINS("initial_k must be >= 1",
                  error_of(manifest(parts, R"("planning":{"initial_k":0},)")).c_str());
}

TEST(Assembly, ABadPoseIsAnErrorNamingThePart) {
  STRCMP_CONTAINS(
      "part 'X' position must be [x, y, z]",
      error_of(manifest(R"([{"name":"X","mesh":"cube.obj","position":[1,2]}])")).c_str());
  STRCMP_CONTAINS(
      "part 'X': zero quaternion",
      error_of(manifest(R"([{"name":"X","mesh":"cube.obj","quaternion_wxyz":[0,0,0,0]}])"))
          .c_str());
}

TEST(Assembly, AFailedLoadLeavesTheAssemblyUntouched) {
  Assembly a;
  a.name = "kept";
  std::string error;
  CHECK_FALSE(load_assembly(dir.write("m.json", manifest(R"([{"name":"X","mesh":"nope.stl"}])")),
                            &a, &error));
  STRCMP_EQUAL("kept", a.name.c_str());
  CHECK(a.parts.empty());
}

TEST(Assembly, MillimetreManifestsAreReadInMetres) {
  Assembly a;
  std::string error;
  const std::string json = manifest(R"([{"name":"CUBE","mesh":"cube.obj","position":[10,0,0]}])",
                                    R"("units":"mm","tolerances":{"contact":0.5},)");
  CHECK_TEXT(load_assembly(dir.write("m.json", json), &a, &error), error.c_str());
  STRCMP_EQUAL(path().c_str(), a.source.c_str());
  DOUBLES_EQUAL(0.01, a.parts[0].pose.translation().x(), 1e-12);
  DOUBLES_EQUAL(0.0005, a.contact_tolerance_m, 1e-12);
  DOUBLES_EQUAL(1e-9, hybridcell::model::volume_of(a.parts[0].mesh), 1e-15);
  STRCMP_EQUAL("cube.obj", a.parts[0].mesh_file.c_str());
  STRCMP_EQUAL((dir.path / "cube.obj").string().c_str(), a.parts[0].mesh_path.c_str());
}

TEST(Assembly, TheJetEngineLoadsWithItsMeshesAndStatedSymmetries) {
  Assembly a;
  std::string error;
  CHECK_TEXT(load_assembly(kJetEngine, &a, &error), error.c_str());
  LONGS_EQUAL(12, a.parts.size());
  STRCMP_EQUAL("FRONT SHROUD SAFETY", a.base.c_str());
  for (const auto& p : a.parts) {
    CHECK_TEXT(!p.mesh.empty(), p.name.c_str());
    CHECK_TEXT(std::filesystem::is_regular_file(p.mesh_path), p.mesh_path.c_str());
    CHECK_TEXT(!p.symmetry.empty(), p.name.c_str());
  }
  const int first = a.find("FIRST COMPRESSOR");
  CHECK(first >= 0);
  STRCMP_EQUAL("cyclic:12:0,0,1:flip", a.parts[static_cast<std::size_t>(first)].symmetry.c_str());
  CHECK_FALSE(a.parts.back().in_product);
  LONGS_EQUAL(-1, a.find("NO SUCH PART"));
}

TEST(Assembly, SavingAndLoadingAgainGivesTheSameAssembly) {
  Assembly a;
  std::string error;
  CHECK_TEXT(load_assembly(kJetEngine, &a, &error), error.c_str());
  const ScratchDir copy("saved");
  std::filesystem::copy(HC_SOURCE_DIR "/data/jet_engine/meshes", copy.path / "meshes");
  const std::string saved = (copy.path / "manifest.json").string();
  CHECK_TEXT(save_assembly(a, saved, &error), error.c_str());
  Assembly b;
  CHECK_TEXT(load_assembly(saved, &b, &error), error.c_str());
  LONGS_EQUAL(a.parts.size(), b.parts.size());
  for (std::size_t i = 0; i < a.parts.size(); ++i) {
    STRCMP_EQUAL(a.parts[i].name.c_str(), b.parts[i].name.c_str());
    STRCMP_EQUAL(a.parts[i].symmetry.c_str(), b.parts[i].symmetry.c_str());
    CHECK(a.parts[i].pose.isApprox(b.parts[i].pose, 1e-12));
    LONGS_EQUAL(a.parts[i].mesh.triangles.size(), b.parts[i].mesh.triangles.size());
  }
  CHECK_FALSE(save_assembly(a, "/nonexistent/dir/manifest.json", &error));
  STRCMP_EQUAL("cannot write manifest /nonexistent/dir/manifest.json", error.c_str());
}
