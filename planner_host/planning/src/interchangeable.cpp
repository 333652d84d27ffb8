#include "hybridcell/planning/interchangeable.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cctype>
#include <cmath>

namespace hybridcell::planning {

namespace {

// Pose-free size and shape: volume, area, and the sorted principal second moments of the
// surface (triangle centroids weighted by area, about the surface centroid).
struct ShapeKey {
  double volume{0};
  double area{0};
  Eigen::Vector3d moments{Eigen::Vector3d::Zero()};
};

ShapeKey key_of(const Mesh& mesh) {
  ShapeKey k;
  k.volume = std::abs(volume_of(mesh));
  k.area = area_of(mesh);
  const Eigen::Vector3d c = surface_centroid(mesh);
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d& p = mesh.vertices[t[0]];
    const Eigen::Vector3d& q = mesh.vertices[t[1]];
    const Eigen::Vector3d& r = mesh.vertices[t[2]];
    const double a = 0.5 * (q - p).cross(r - p).norm();
    const Eigen::Vector3d d = (p + q + r) / 3.0 - c;
    m += a * d * d.transpose();
  }
  k.moments = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m).eigenvalues();  // ascending
  return k;
}

bool close(double x, double y, double scale) {
  return std::abs(x - y) <= kSameShapeTolerance * std::max(scale, 1e-300);
}

bool same_shape(const Mesh& a, const Mesh& b) {
  const ShapeKey ka = key_of(a);
  const ShapeKey kb = key_of(b);
  if (!close(ka.volume, kb.volume, std::max(ka.volume, kb.volume)) ||
      !close(ka.area, kb.area, std::max(ka.area, kb.area)))
    return false;
  const double largest = std::max(ka.moments.maxCoeff(), kb.moments.maxCoeff());
  for (int i = 0; i < 3; ++i) {
    if (!close(ka.moments[i], kb.moments[i], largest)) return false;
  }
  return true;
}

bool is_separator(char c) {
  return std::isdigit(static_cast<unsigned char>(c)) != 0 || c == ' ' || c == '_' || c == '-';
}

std::string last_word(const std::string& s) {
  const auto pos = s.rfind(' ');
  return pos == std::string::npos ? s : s.substr(pos + 1);
}

}  // namespace

bool identical_parts(const Manifest& m, int a, int b) {
  const PartSpec& pa = m.parts[static_cast<std::size_t>(a)];
  const PartSpec& pb = m.parts[static_cast<std::size_t>(b)];
  if (a == b) return true;
  if (pa.features != pb.features) return false;  // the manifest says a human can tell them apart
  if (!pa.mesh_path.empty() && pa.mesh_path == pb.mesh_path) return true;
  return same_shape(pa.mesh, pb.mesh);
}

std::vector<std::vector<int>> interchangeable_groups(const Manifest& m) {
  const auto n = static_cast<int>(m.parts.size());
  std::vector<int> group_of(m.parts.size(), -1);
  std::vector<std::vector<int>> groups;
  for (int i = 0; i < n; ++i) {
    if (!m.parts[static_cast<std::size_t>(i)].in_product ||
        group_of[static_cast<std::size_t>(i)] >= 0)
      continue;
    std::vector<int> g = {i};
    for (int j = i + 1; j < n; ++j) {
      if (m.parts[static_cast<std::size_t>(j)].in_product &&
          group_of[static_cast<std::size_t>(j)] < 0 && identical_parts(m, i, j))
        g.push_back(j);
    }
    if (g.size() < 2) continue;
    for (int p : g) group_of[static_cast<std::size_t>(p)] = static_cast<int>(groups.size());
    groups.push_back(g);
  }
  return groups;
}

std::string group_noun(const Manifest& m, const std::vector<int>& group, bool plural) {
  std::string prefix = m.parts[static_cast<std::size_t>(group.front())].name;
  std::string word = last_word(prefix);
  for (int p : group) {
    const std::string& name = m.parts[static_cast<std::size_t>(p)].name;
    std::size_t k = 0;
    while (k < prefix.size() && k < name.size() && prefix[k] == name[k]) ++k;
    prefix.resize(k);
    if (last_word(name) != word) word.clear();
  }
  while (!prefix.empty() && is_separator(prefix.back())) prefix.pop_back();
  std::string noun = prefix.size() >= 3 ? prefix : !word.empty() ? word : "part";
  if (!plural) return noun;
  const bool upper = std::none_of(
      noun.begin(), noun.end(), [](char c) { return std::islower(static_cast<unsigned char>(c)); });
  const char last = static_cast<char>(std::tolower(static_cast<unsigned char>(noun.back())));
  const bool es = last == 's' || last == 'x' || last == 'z' ||
                  (noun.size() >= 2 &&
                   (noun.substr(noun.size() - 2) == "ch" || noun.substr(noun.size() - 2) == "sh" ||
                    noun.substr(noun.size() - 2) == "CH" || noun.substr(noun.size() - 2) == "SH"));
  return noun + (es ? (upper ? "ES" : "es") : (upper ? "S" : "s"));
}

}  // namespace hybridcell::planning
