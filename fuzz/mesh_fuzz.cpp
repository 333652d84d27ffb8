// libFuzzer target: arbitrary bytes as an STL file (binary or ASCII) through both mesh loaders,
// the planner's (planning::load_mesh, which the manifest uses) and part registration's
// (parts::load_mesh). Both take a path, so each input is written to one scratch file. A mesh
// either loads as finite vertices with in-range triangle indices, or fails with a message.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "hybridcell/parts/mesh.hpp"
#include "hybridcell/planning/manifest.hpp"

namespace {

const std::string& scratch_path() {
  static const std::string path = [] {
    static char dir[] = "/tmp/hc_mesh_fuzz_XXXXXX";
    if (mkdtemp(dir) == nullptr) std::abort();
    std::atexit([] { std::filesystem::remove_all(dir); });
    return std::string(dir) + "/input.stl";
  }();
  return path;
}

void write_file(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
}

void planning_loader(const std::string& path) {
  using namespace hybridcell::planning;
  Mesh m;
  try {
    m = load_mesh(path, 0.001);
  } catch (const ManifestError& e) {
    if (std::string(e.what()).empty()) __builtin_trap();
    return;
  }
  if (m.triangles.empty()) __builtin_trap();
  for (const auto& v : m.vertices) {
    if (!v.allFinite()) __builtin_trap();
  }
  for (const Triangle& t : m.triangles) {
    for (std::uint32_t i : t) {
      if (i >= m.vertices.size()) __builtin_trap();
    }
  }
  (void)area_of(m);
}

void parts_loader(const std::string& path) {
  using namespace hybridcell::parts;
  const MeshLoadResult r = load_mesh(path, 0.001);
  if (!r.ok()) return;
  if (r.mesh.faces.empty()) __builtin_trap();
  for (const auto& v : r.mesh.vertices) {
    if (!v.allFinite()) __builtin_trap();
  }
  for (const auto& f : r.mesh.faces) {
    for (std::uint32_t i : f) {
      if (i >= r.mesh.vertices.size()) __builtin_trap();
    }
  }
  for (const auto& p : sample_surface(r.mesh, 16, 1)) {
    if (!p.allFinite()) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = scratch_path();
  write_file(path, data, size);
  planning_loader(path);
  parts_loader(path);
  return 0;
}
