// libFuzzer target: arbitrary bytes as an STL file (binary or ASCII) through the one mesh loader,
// model::load_mesh (which the manifest, the planner and part registration use), then through part
// registration's surface sampling. The loader takes a path, so each input is written to one
// scratch file. A mesh either loads as finite vertices with in-range triangle indices and some
// area, or fails with a message and the mesh untouched.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "hybridcell/model/mesh.hpp"
#include "hybridcell/parts/mesh.hpp"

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

void check_loader(const std::string& path) {
  using namespace hybridcell::model;
  Mesh m;
  m.vertices.emplace_back(1, 2, 3);  // must survive a failed load
  std::string error;
  if (!load_mesh(path, 0.001, &m, &error)) {
    if (error.empty() || m.vertices.size() != 1 || !m.triangles.empty()) __builtin_trap();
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
  if (!(area_of(m) > 0)) __builtin_trap();
  for (const auto& p : hybridcell::parts::sample_surface(m, 16, 1)) {
    if (!p.allFinite()) __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = scratch_path();
  write_file(path, data, size);
  check_loader(path);
  return 0;
}
