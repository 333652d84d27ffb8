// For fuzz targets whose parser reads a file: one scratch folder per fuzzing process, removed at
// exit (links in it are removed, not what they point to), and the input written into it.
// Aborts when the folder or file cannot be written: the run would test nothing.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace hc_fuzz {

inline const std::string& scratch_dir() {
  static const std::string dir = [] {
    static char d[] = "/tmp/hc_fuzz.XXXXXX";
    if (mkdtemp(d) == nullptr) std::abort();
    std::atexit([] { std::filesystem::remove_all(d); });
    return std::string(d);
  }();
  return dir;
}

// Writes the input to <scratch>/<name> (its folder must exist) and returns that path.
inline std::string write_input(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = scratch_dir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();
  return path;
}

}  // namespace hc_fuzz
