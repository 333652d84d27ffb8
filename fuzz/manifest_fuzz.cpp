// libFuzzer target: arbitrary text as an assembly manifest (docs/planning.md) through
// model::load_assembly. Each input is written as manifest.json into a scratch folder that also
// holds meshes/tet.stl (a valid tetrahedron), so parts naming that mesh reach the checks behind
// the mesh loader. The loader's contract: true with a fully valid Assembly, or false with an error
// text and the Assembly untouched; never an exception.
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "hybridcell/model/manifest.hpp"

using namespace hybridcell::model;

namespace {

void write_file(const std::string& path, const void* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

const std::string& scratch_dir() {
  static const std::string dir = [] {
    static char d[] = "/tmp/hc_manifest_fuzz_XXXXXX";
    if (mkdtemp(d) == nullptr) std::abort();
    std::atexit([] { std::filesystem::remove_all(d); });
    const std::string meshes = std::string(d) + "/meshes";
    if (mkdir(meshes.c_str(), 0700) != 0) std::abort();
    const std::string tet =
        "solid tet\n"
        "facet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 1 0 0\nendloop\nendfacet\n"
        "facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 0 1\nendloop\nendfacet\n"
        "facet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 1\nvertex 0 1 0\nendloop\nendfacet\n"
        "facet normal 1 1 1\nouter loop\nvertex 1 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\n"
        "endsolid tet\n";
    write_file(meshes + "/tet.stl", tet.data(), tet.size());
    return std::string(d);
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = scratch_dir() + "/manifest.json";
  write_file(path, data, size);
  Assembly m;
  m.name = "untouched";
  std::string error;
  if (!load_assembly(path, &m, &error)) {
    if (error.empty() || m.name != "untouched" || !m.parts.empty()) __builtin_trap();
    return 0;
  }
  if (m.parts.empty()) __builtin_trap();
  if (!(m.contact_tolerance_m > 0) || !(m.step_m > 0) || m.planning.initial_k < 1) __builtin_trap();
  if (m.source != path) __builtin_trap();
  for (const Part& p : m.parts) {
    if (p.name.empty() || p.mesh.empty()) __builtin_trap();
    for (const auto& v : p.mesh.vertices) {
      if (!v.allFinite()) __builtin_trap();
    }
    if (!p.pose.matrix().allFinite()) __builtin_trap();
  }
  if (!m.base.empty() && m.find(m.base) < 0) __builtin_trap();
  return 0;
}
