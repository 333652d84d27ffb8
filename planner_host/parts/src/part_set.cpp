#include "hybridcell/parts/part_set.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "hybridcell/parts/kdtree.hpp"
#include "hybridcell/parts/mesh.hpp"

namespace hybridcell::parts {
namespace {

// Area-weighted centroid of the surface: on the axis of any cyclic symmetry (order >= 2) and on
// the flip plane, exactly, unlike the bounding-box centre of an odd blade count (~2 mm off).
Eigen::Vector3d surface_centroid(const TriangleMesh& mesh) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double area = 0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &c = mesh.vertices[f[2]];
    const double w = 0.5 * (b - a).cross(c - a).norm();
    sum += w * (a + b + c) / 3.0;
    area += w;
  }
  return area > 0 ? Eigen::Vector3d(sum / area) : Eigen::Vector3d::Zero();
}

// A manifest states kind, order, axis and whether a flip exists; the axis position and the flip
// direction come from the mesh: the flip axis is the best of 180 directions (1 degree apart)
// normal to the axis through the centroid.
void place_given_symmetry(PartSpec& spec) {
  Symmetry& s = spec.symmetry;
  s.center = surface_centroid(spec.mesh);
  if (!s.flip) return;
  const Points surface = sample_surface(spec.mesh, 20000, 11);
  const Points probe = sample_surface(spec.mesh, 300, 12);
  const KdTree tree(surface);
  const Eigen::Vector3d n0 = s.axis.unitOrthogonal();
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 180; ++i) {
    const Eigen::Vector3d n = Eigen::AngleAxisd(M_PI * i / 180.0, s.axis) * n0;
    const Eigen::Matrix3d r(Eigen::AngleAxisd(M_PI, n));
    double sum = 0;
    for (const auto& p : probe) sum += tree.nearest(r * (p - s.center) + s.center).squared_distance;
    if (sum < best) { best = sum; s.flip_axis = n; }
  }
}

void finish(PartSpec& spec, bool symmetry_given) {
  if (symmetry_given) {
    place_given_symmetry(spec);
    return;
  }
  spec.symmetry = detect_symmetry(sample_surface(spec.mesh, 20000, 11), sample_surface(spec.mesh, 500, 12));
}

PartSet read_manifest(const std::string& path) {
  PartSet set;
  std::ifstream in(path);
  if (!in) {
    set.error = path + ": cannot open manifest";
    return set;
  }
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    set.error = path + ": not valid JSON";
    return set;
  }
  const std::string units = j.value("units", std::string("m"));
  double unit_scale = 1.0;
  if (units == "mm") unit_scale = 0.001;
  else if (units != "m") {
    set.error = path + ": units must be \"m\" or \"mm\", got \"" + units + "\"";
    return set;
  }
  if (!j.contains("parts") || !j["parts"].is_array() || j["parts"].empty()) {
    set.error = path + ": no \"parts\" array";
    return set;
  }
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  for (const auto& p : j["parts"]) {
    PartSpec spec;
    if (!p.is_object() || !p.contains("name") || !p["name"].is_string() || !p.contains("mesh") || !p["mesh"].is_string()) {
      set.error = path + ": every part needs string \"name\" and \"mesh\"";
      return set;
    }
    spec.name = p["name"].get<std::string>();
    spec.mesh_path = (dir / p["mesh"].get<std::string>()).string();
    spec.in_product = p.value("in_product", true);
    bool given = false;
    if (p.contains("symmetry")) {
      if (!p["symmetry"].is_string() || !parse_symmetry(p["symmetry"].get<std::string>(), spec.symmetry)) {
        set.error = path + ": part " + spec.name + ": malformed \"symmetry\"";
        return set;
      }
      given = true;
    }
    MeshLoadResult m = load_mesh(spec.mesh_path, unit_scale);
    if (!m.ok()) {
      set.error = path + ": part " + spec.name + ": " + m.error;
      return set;
    }
    spec.mesh = std::move(m.mesh);
    finish(spec, given);
    set.parts.push_back(std::move(spec));
  }
  return set;
}

}  // namespace

PartSet load_manifest(const std::string& path) {
  // json::value() and get() throw on a key of the wrong type ("units": 5, "in_product": "yes");
  // the contract is an error naming the file, never an exception.
  try {
    return read_manifest(path);
  } catch (const nlohmann::json::exception& e) {
    PartSet set;
    set.error = path + ": " + e.what();
    return set;
  }
}

PartSet load_mesh_list(const std::vector<std::string>& paths, double unit_scale) {
  PartSet set;
  for (const auto& path : paths) {
    PartSpec spec;
    spec.name = std::filesystem::path(path).stem().string();
    spec.mesh_path = path;
    MeshLoadResult m = load_mesh(path, unit_scale);
    if (!m.ok()) {
      set.error = m.error;
      return set;
    }
    spec.mesh = std::move(m.mesh);
    finish(spec, false);
    set.parts.push_back(std::move(spec));
  }
  if (set.parts.empty()) set.error = "no meshes given";
  return set;
}

ModelBuild build_models(const PartSet& set, const std::vector<std::string>& names, std::size_t samples,
                        double max_spacing_m) {
  ModelBuild b;
  auto add = [&](const PartSpec& s) {
    std::size_t n = samples;
    if (max_spacing_m > 0) {
      const double by_area = surface_area(s.mesh) / (max_spacing_m * max_spacing_m);
      n = std::max(n, static_cast<std::size_t>(std::min(by_area, 1e6)));
    }
    b.models.push_back(make_part_model(s.name, s.mesh, n, s.symmetry));
  };
  if (names.empty()) {
    for (const auto& s : set.parts) add(s);
    return b;
  }
  for (const auto& n : names) {
    const auto it = std::find_if(set.parts.begin(), set.parts.end(), [&](const PartSpec& s) { return s.name == n; });
    if (it == set.parts.end()) {
      b.error = "unknown part name \"" + n + "\"";
      b.models.clear();
      return b;
    }
    add(*it);
  }
  return b;
}

}  // namespace hybridcell::parts
