// PCD / PLY scans through PCL io (the only TU including it).
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "hybridcell/parts/scan_io.hpp"

namespace hybridcell::parts {

namespace {

// PCL's PCD reader takes a header without points (POINTS 0, or a count it cannot parse) for an
// empty cloud, prints "No points to read" and then indexes the empty cloud (undefined behaviour,
// found by UBSan in pcl/conversions.h). A depth frame whose view is blocked is such a file, so the
// header's count is checked here first. Empty string: the header declares points.
std::string pcd_count_error(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (int i = 0; i < 32 && std::getline(in, line); ++i) {
    if (line.rfind("DATA", 0) == 0) break;
    if (line.rfind("POINTS", 0) != 0) continue;
    const char* text = line.c_str() + 6;
    char* end = nullptr;
    const long long n = std::strtoll(text, &end, 10);
    while (end != nullptr && (*end == ' ' || *end == '\r')) ++end;
    if (end == text || end == nullptr || *end != '\0' || n <= 0) {
      return path + ": scan has no points (header: \"" + line.substr(0, 40) + "\")";
    }
    return "";
  }
  return path + ": PCD header has no POINTS count";
}

}  // namespace

ScanFile load_scan(const std::string& path) {
  ScanFile out;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    out.error = path + ": no such scan file";
    return out;
  }
  const std::string ext = std::filesystem::path(path).extension().string();
  pcl::PointCloud<pcl::PointXYZ> cloud;
  int rc = -1;
  // PCL prints its own diagnostics on malformed files and returns < 0; it does not throw for
  // these readers, but a guard keeps a surprise from crossing into the caller.
  try {
    if (ext == ".pcd" || ext == ".PCD") {
      if (std::string e = pcd_count_error(path); !e.empty()) {
        out.error = std::move(e);
        return out;
      }
      rc = pcl::io::loadPCDFile(path, cloud);
    }
    else if (ext == ".ply" || ext == ".PLY") rc = pcl::io::loadPLYFile(path, cloud);
    else {
      out.error = path + ": unknown scan format (expected .pcd or .ply)";
      return out;
    }
  } catch (const std::exception& e) {
    out.error = path + ": " + e.what();
    return out;
  }
  if (rc < 0) {
    out.error = path + ": cannot parse scan file";
    return out;
  }
  out.sensor_origin = cloud.sensor_origin_.head<3>().cast<double>();
  for (const auto& p : cloud) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      ++out.dropped_non_finite;
      continue;
    }
    out.points.emplace_back(p.x, p.y, p.z);
  }
  if (out.points.empty()) out.error = path + ": scan has no finite points";
  return out;
}

}  // namespace hybridcell::parts
