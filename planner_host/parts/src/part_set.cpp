#include "hybridcell/parts/part_set.hpp"

#include <cstdio>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "hybridcell/model/manifest.hpp"
#include "hybridcell/parts/kdtree.hpp"
#include "hybridcell/parts/mesh.hpp"

namespace hybridcell::parts {
namespace {

// A manifest states kind, order, axis and whether a flip exists; the axis position and the flip
// direction come from the mesh: the flip axis is the best of 180 directions (1 degree apart)
// normal to the axis through the centroid.
void place_given_symmetry(PartSpec& spec) {
  Symmetry& s = spec.symmetry;
  s.center = model::surface_centroid(spec.mesh);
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

}  // namespace

PartSet make_part_set(const model::Assembly& assembly) {
  PartSet set;
  for (const model::Part& p : assembly.parts) {
    PartSpec spec;
    spec.name = p.name;
    spec.mesh_path = p.mesh_path;
    spec.in_product = p.in_product;
    spec.mesh = p.mesh;
    const bool given = !p.symmetry.empty();
    if (given && !parse_symmetry(p.symmetry, spec.symmetry)) {
      set.error = assembly.source + ": part '" + p.name + "': malformed \"symmetry\"";
      set.parts.clear();
      return set;
    }
    finish(spec, given);
    set.parts.push_back(std::move(spec));
  }
  return set;
}

PartSet load_manifest(const std::string& path) {
  model::Assembly assembly;
  PartSet set;
  if (!model::load_assembly(path, &assembly, &set.error)) return set;
  return make_part_set(assembly);
}

PartSet load_mesh_list(const std::vector<std::string>& paths, double unit_scale) {
  PartSet set;
  for (const auto& path : paths) {
    PartSpec spec;
    spec.name = std::filesystem::path(path).stem().string();
    spec.mesh_path = path;
    if (!model::load_mesh(path, unit_scale, &spec.mesh, &set.error)) {
      set.parts.clear();
      return set;
    }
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

namespace {

double largest_extent(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return 0;
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).maxCoeff();
}

std::string metres(double m) {
  char text[32];
  (void)std::snprintf(text, sizeof text, m >= 0.1 ? "%.2f m" : "%.3f m", m);
  return text;
}

}  // namespace

std::string units_hint(const Points& cluster, const PartSet& set, double factor) {
  const double c = largest_extent(cluster);
  if (!(c > 0) || set.parts.empty()) return "";
  double lo = 0, hi = 0;
  for (const PartSpec& p : set.parts) {
    const double e = largest_extent(p.mesh.vertices);
    if (e > 0 && e <= factor * c && c <= factor * e) return "";
    lo = lo == 0 ? e : std::min(lo, e);
    hi = std::max(hi, e);
  }
  return "cluster " + metres(c) + " across, the parts " + metres(lo) + "-" + metres(hi) +
         ": check the units of the models (" +
         (hi < c ? "m declared as mm?" : "mm declared as m?") + ")";
}

}  // namespace hybridcell::parts
