// model::load_mesh: the one mesh loader. Each way a file can be wrong gives an error value whose
// text names the file; a good file gives finite vertices in metres with shared corners.
#include <cmath>
#include <limits>
#include <string>

#include "hybridcell/model/mesh.hpp"
#include "model_files.hpp"

#include <CppUTest/TestHarness.h>

using hybridcell::model::load_mesh;
using hybridcell::model::Mesh;
using hybridcell::test::binary_stl;
using hybridcell::test::ScratchDir;

namespace {

// The error of loading `path`, or "" when it loads.
std::string error_of(const std::string& path, double unit_scale = 1.0) {
  Mesh m;
  std::string error;
  if (load_mesh(path, unit_scale, &m, &error)) return "";
  return error;
}

}  // namespace

TEST_GROUP(Mesh){};

TEST(Mesh, AMissingFileIsAnErrorNamingIt) {
  STRCMP_EQUAL("/nonexistent/part.stl: no such mesh file",
               error_of("/nonexistent/part.stl").c_str());
}

TEST(Mesh, AFolderIsNoMeshFile) {
  const ScratchDir d("folder");
  STRCMP_CONTAINS("no such mesh file", error_of(d.path.string()).c_str());
}

TEST(Mesh, AFileAssimpCannotReadIsAnErrorNamingIt) {
  const ScratchDir d("unreadable");
  const std::string path = d.write("broken.stl", std::string("\x01\x02\x03\x04\x05", 5));
  const std::string e = error_of(path);
  STRCMP_CONTAINS(path.c_str(), e.c_str());
  STRCMP_CONTAINS("cannot read mesh", e.c_str());
}

TEST(Mesh, AnEmptyMeshIsAnErrorNamingIt) {
  const ScratchDir d("empty");
  const std::string path = d.write("empty.stl", "solid x\nendsolid x\n");
  const std::string e = error_of(path);
  STRCMP_CONTAINS(path.c_str(), e.c_str());
  CHECK_TEXT(e.find("no triangles with area") != std::string::npos ||
                 e.find("cannot read mesh") != std::string::npos,
             e.c_str());
}

TEST(Mesh, TrianglesWithoutAreaAreAnError) {
  const ScratchDir d("flat");
  const std::string path = d.write("line.stl", binary_stl({0, 0, 0, 1, 0, 0, 2, 0, 0}));
  STRCMP_EQUAL((path + ": mesh has no triangles with area").c_str(), error_of(path).c_str());
}

TEST(Mesh, ANonFiniteVertexIsAnErrorNamingIt) {
  const ScratchDir d("nan");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::string path = d.write("nan.stl", binary_stl({0, 0, 0, 1, 0, 0, 0, nan, 0}));
  const std::string e = error_of(path);
  STRCMP_CONTAINS(path.c_str(), e.c_str());
  STRCMP_CONTAINS("is not finite", e.c_str());
}

TEST(Mesh, AUnitScaleThatIsNotAPositiveNumberIsAnError) {
  const ScratchDir d("scale");
  const std::string path = d.write("tet.stl", hybridcell::test::kTetStl);
  for (const double bad : {0.0, -0.001, std::nan(""), std::numeric_limits<double>::infinity()}) {
    STRCMP_CONTAINS("unit scale must be a positive number", error_of(path, bad).c_str());
  }
}

TEST(Mesh, AFailedLoadLeavesTheMeshUntouched) {
  Mesh m;
  m.vertices = {{1, 2, 3}};
  std::string error;
  CHECK_FALSE(load_mesh("/nonexistent.stl", 1.0, &m, &error));
  LONGS_EQUAL(1, m.vertices.size());
}

TEST(Mesh, StlCornersAreSharedByTheFacetsAroundThem) {
  const ScratchDir d("tet");
  Mesh m;
  std::string error;
  CHECK_TEXT(load_mesh(d.write("tet.stl", hybridcell::test::kTetStl), 1.0, &m, &error),
             error.c_str());
  LONGS_EQUAL(4, m.vertices.size());
  LONGS_EQUAL(4, m.triangles.size());
  DOUBLES_EQUAL(1.0 / 6.0, std::abs(hybridcell::model::volume_of(m)), 1e-12);
}

TEST(Mesh, MillimetreFilesAreReadInMetres) {
  const ScratchDir d("obj");
  Mesh m;
  std::string error;
  CHECK_TEXT(load_mesh(d.write("cube.obj", hybridcell::test::kCubeObj), 0.001, &m, &error),
             error.c_str());
  LONGS_EQUAL(8, m.vertices.size());
  LONGS_EQUAL(12, m.triangles.size());
  DOUBLES_EQUAL(1e-9, hybridcell::model::volume_of(m), 1e-15);  // 1 mm^3
  DOUBLES_EQUAL(6e-6, hybridcell::model::area_of(m), 1e-15);
  for (const auto& t : m.triangles) {
    for (const auto i : t) CHECK(i < m.vertices.size());
  }
}
