// PCD / PLY scans through PCL io (the only TU including it).
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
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

// One coordinate of point `i` as a double, whatever numeric type the file declares for it (PCL
// reads PLY/PCD fields of every type into the blob; its typed conversion to PointXYZ only copies
// float fields and silently leaves others at 0, so a PLY with `double` x y z read as one point).
double coordinate(const pcl::PCLPointCloud2& blob, const pcl::PCLPointField& f, std::size_t i) {
  const std::size_t row = blob.width == 0 ? 0 : i / blob.width,
                    col = blob.width == 0 ? 0 : i % blob.width;
  const std::uint8_t* at =
      blob.data.data() + row * blob.row_step + col * blob.point_step + f.offset;
  const auto read = [at](auto v) {
    std::memcpy(&v, at, sizeof v);
    return static_cast<double>(v);
  };
  switch (f.datatype) {
    case pcl::PCLPointField::INT8:
      return read(std::int8_t{});
    case pcl::PCLPointField::UINT8:
      return read(std::uint8_t{});
    case pcl::PCLPointField::INT16:
      return read(std::int16_t{});
    case pcl::PCLPointField::UINT16:
      return read(std::uint16_t{});
    case pcl::PCLPointField::INT32:
      return read(std::int32_t{});
    case pcl::PCLPointField::UINT32:
      return read(std::uint32_t{});
    case pcl::PCLPointField::FLOAT32:
      return read(float{});
    case pcl::PCLPointField::FLOAT64:
      return read(double{});
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

std::size_t field_size(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32:
      return 4;
    case pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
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
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  int rc = -1;
  // PCL prints its own diagnostics on malformed files and returns < 0; it does not throw for
  // these readers, but a guard keeps a surprise from crossing into the caller.
  try {
    if (ext == ".pcd" || ext == ".PCD") {
      if (std::string e = pcd_count_error(path); !e.empty()) {
        out.error = std::move(e);
        return out;
      }
      rc = pcl::io::loadPCDFile(path, blob, origin, orientation);
    } else if (ext == ".ply" || ext == ".PLY") {
      rc = pcl::io::loadPLYFile(path, blob, origin, orientation);
    } else {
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
  const pcl::PCLPointField* xyz[3] = {nullptr, nullptr, nullptr};
  std::string fields;
  for (const pcl::PCLPointField& f : blob.fields) {
    fields += (fields.empty() ? "" : " ") + f.name;
    for (int k = 0; k < 3; ++k) {
      if (f.name == std::string(1, static_cast<char>('x' + k))) xyz[k] = &f;
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (xyz[k] == nullptr) {
      out.error = path + ": scan has no '" + std::string(1, static_cast<char>('x' + k)) +
                  "' field (fields: " + (fields.empty() ? "none" : fields) + ")";
      return out;
    }
    const std::size_t size = field_size(xyz[k]->datatype);
    if (size == 0 || xyz[k]->offset + size > blob.point_step) {
      out.error =
          path + ": field '" + xyz[k]->name + "' has an unknown type or lies outside the point";
      return out;
    }
  }
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  const std::size_t rows_bytes = blob.height == 0
                                     ? 0
                                     : static_cast<std::size_t>(blob.height - 1) * blob.row_step +
                                           static_cast<std::size_t>(blob.width) * blob.point_step;
  if (blob.point_step == 0 || blob.row_step < blob.width * blob.point_step ||
      blob.data.size() < rows_bytes) {
    out.error = path + ": scan data is shorter than its header declares";
    return out;
  }
  out.sensor_origin = origin.head<3>().cast<double>();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p(coordinate(blob, *xyz[0], i), coordinate(blob, *xyz[1], i),
                            coordinate(blob, *xyz[2], i));
    if (!p.allFinite()) {
      ++out.dropped_non_finite;
      continue;
    }
    out.points.push_back(p);
  }
  if (out.points.empty()) out.error = path + ": scan has no finite points";
  return out;
}

}  // namespace hybridcell::parts
