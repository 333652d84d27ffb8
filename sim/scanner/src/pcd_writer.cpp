#include <cstdio>
#include <cstring>
#include <memory>

#include "hybridcell/scanner/virtual_kinect.hpp"

namespace hybridcell::scanner {

std::string pcd_bytes(const parts::Points& points, const Eigen::Vector3d& origin) {
  char header[512];
  const int n = std::snprintf(header, sizeof header,
                              "# .PCD v0.7 - hybridcell virtual Kinect\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n"
                              "TYPE F F F\nCOUNT 1 1 1\nWIDTH %zu\nHEIGHT 1\nVIEWPOINT %.6f %.6f %.6f 1 0 0 0\n"
                              "POINTS %zu\nDATA binary\n",
                              points.size(), origin.x(), origin.y(), origin.z(), points.size());
  std::string out(header, static_cast<std::size_t>(n > 0 ? n : 0));
  const std::size_t head = out.size();
  out.resize(head + points.size() * 3 * sizeof(float));
  char* data = out.data() + head;
  for (const auto& p : points) {
    const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
    std::memcpy(data, xyz, sizeof xyz);
    data += sizeof xyz;
  }
  return out;
}

std::string write_pcd(const std::string& path, const parts::Points& points, const Eigen::Vector3d& origin) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "wb"), &std::fclose);
  if (!f) return path + ": cannot open for writing";
  const std::string bytes = pcd_bytes(points, origin);
  if (std::fwrite(bytes.data(), 1, bytes.size(), f.get()) != bytes.size()) return path + ": write failed";
  return "";
}

}  // namespace hybridcell::scanner
