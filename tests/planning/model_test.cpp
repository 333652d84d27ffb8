#include "hybridcell/planning/manifest.hpp"
#include "jet_engine.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <CppUTest/TestHarness.h>

using namespace hybridcell::planning;
namespace fs = std::filesystem;

namespace {

const std::string kManifest = std::string(HC_JET_ENGINE_DIR) + "/manifest.json";

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("hc_planning_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

std::string error_of(const std::string& path) {
  try {
    (void)load_manifest(path);
  } catch (const ManifestError& e) {
    return e.what();
  }
  return "";
}

const char* kCubeObj =
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 3 4 8 7\nf 1 5 8 4\nf 2 3 7 6\n";

}  // namespace

TEST_GROUP(Manifest){};

TEST(Manifest, JetEngineHasThePaperPartsSpelledAsTheIssueSpellsThem) {
  const Manifest m = load_manifest(kManifest);
  const char* names[] = {
      "FRONT SHROUD SAFETY", "MAIN FAN",          "SHROUD",     "FRONT SHAFT",
      "FIRST COMPRESSOR",    "SECOND COMPRESSOR", "REAR SHAFT", "SHELL",
      "REAR BEARING",        "EXHAUST TURBINE",   "COVER",      "THIRD COMPRESSOR"};
  LONGS_EQUAL(12, m.parts.size());
  for (std::size_t i = 0; i < 12; ++i) STRCMP_EQUAL(names[i], m.parts[i].name.c_str());
  CHECK_FALSE(m.parts[11].in_product);
  STRCMP_EQUAL("FRONT SHROUD SAFETY", m.base.c_str());
  for (const PartSpec& p : m.parts) CHECK(volume_of(p.mesh) > 0.0);
}

TEST(Manifest, CommittedJetEngineFilesMatchTheGenerator) {
  const fs::path d = temp_dir("gen");
  const Manifest m = hybridcell::sim::make_jet_engine();
  fs::create_directories(d / "meshes");
  for (const PartSpec& p : m.parts) {
    std::string err;
    CHECK(write_stl(p.mesh, (d / p.mesh_file).string(), err));
    CHECK_TEXT(slurp(d / p.mesh_file) == slurp(fs::path(HC_JET_ENGINE_DIR) / p.mesh_file),
               ("regenerate data/jet_engine: " + p.mesh_file + " differs").c_str());
  }
  hybridcell::sim::save_jet_engine_manifest(m, (d / "manifest.json").string());
  CHECK_TEXT(slurp(d / "manifest.json") == slurp(kManifest),
             "regenerate data/jet_engine/manifest.json");
  fs::remove_all(d);
}

TEST(Manifest, ReadsObjMeshesAndMillimetreUnits) {
  const fs::path d = temp_dir("obj");
  write(d / "cube.obj", kCubeObj);
  write(
      d / "m.json",
      R"({"format":"hybridcell-assembly/1","units":"mm","parts":[{"name":"CUBE","mesh":"cube.obj","position":[10,0,0]}]})");
  const Manifest m = load_manifest((d / "m.json").string());
  DOUBLES_EQUAL(1e-9, volume_of(m.parts[0].mesh), 1e-15);  // 1 mm^3
  DOUBLES_EQUAL(0.01, m.parts[0].pose.translation().x(), 1e-12);
  LONGS_EQUAL(8, m.parts[0].mesh.vertices.size());
  fs::remove_all(d);
}

TEST(Manifest, BadInputNamesTheProblem) {
  const fs::path d = temp_dir("bad");
  write(d / "cube.obj", kCubeObj);
  const auto check = [&](const std::string& json, const std::string& expected) {
    write(d / "m.json", json);
    const std::string e = error_of((d / "m.json").string());
    CHECK_TEXT(e.find(expected) != std::string::npos, ("got: " + e).c_str());
  };
  CHECK(error_of((d / "missing.json").string()).find("cannot open") != std::string::npos);
  check("{ not json", "not valid JSON");
  check(R"({"format":"other"})", "format");
  check(R"({"format":"hybridcell-assembly/1","parts":[]})", "non-empty");
  check(
      R"({"format":"hybridcell-assembly/1","units":"inch","parts":[{"name":"A","mesh":"cube.obj"}]})",
      "units");
  check(R"({"format":"hybridcell-assembly/1","parts":[{"name":"A","mesh":"nope.stl"}]})",
        "nope.stl");
  check(
      R"({"format":"hybridcell-assembly/1","parts":[{"name":"A","mesh":"cube.obj"},{"name":"A","mesh":"cube.obj"}]})",
      "duplicate part name 'A'");
  check(R"({"format":"hybridcell-assembly/1","base":"B","parts":[{"name":"A","mesh":"cube.obj"}]})",
        "base 'B'");
  check(
      R"({"format":"hybridcell-assembly/1","parts":[{"name":"A","mesh":"cube.obj","position":[1,2]}]})",
      "position");
  check(
      R"({"format":"hybridcell-assembly/1","tolerances":{"contact":-1},"parts":[{"name":"A","mesh":"cube.obj"}]})",
      "'contact' must be > 0");
  check(
      R"({"format":"hybridcell-assembly/1","parts":[{"name":"A","mesh":"cube.obj","in_product":"yes"}]})",
      "wrong type");
  write(d / "empty.stl", "solid x\nendsolid x\n");
  check(R"({"format":"hybridcell-assembly/1","parts":[{"name":"A","mesh":"empty.stl"}]})",
        "empty.stl");
  fs::remove_all(d);
}
