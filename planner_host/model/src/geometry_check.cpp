#include "hybridcell/model/geometry_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <unordered_map>

namespace hybridcell::model {

namespace {

// Uses of one undirected edge, by direction (lower vertex index first = forward).
struct EdgeUse {
  int forward{0};
  int backward{0};
};

struct EdgeCounts {
  int boundary{0};      // used by one triangle
  int non_manifold{0};  // used by more than two, not half each way
  int misoriented{0};   // used twice in the same direction
};

EdgeCounts count_edges(const Mesh& mesh) {
  std::unordered_map<std::uint64_t, EdgeUse> edges;
  edges.reserve(3 * mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[static_cast<std::size_t>(k)];
      const std::uint32_t b = t[static_cast<std::size_t>((k + 1) % 3)];
      const std::uint64_t key = (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b);
      EdgeUse& use = edges[key];
      (a < b ? use.forward : use.backward) += 1;
    }
  }
  EdgeCounts c;
  for (const auto& [key, use] : edges) {
    const int n = use.forward + use.backward;
    // Closed solids that touch along an edge (welded rings of stacked tubes) use it an even
    // number of times, half each way; only an unbalanced edge is a defect.
    if (n == 1) {
      ++c.boundary;
    } else if (use.forward != use.backward) {
      ++(n == 2 ? c.misoriented : c.non_manifold);
    }
  }
  return c;
}

// A triangle is degenerate when its area is negligible against its longest edge: a sliver
// that rounding left with a tiny non-zero area has no usable normal.
int count_degenerate(const Mesh& mesh) {
  constexpr double kRelativeArea = 1e-7;
  int n = 0;
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d& p = mesh.vertices[t[0]];
    const Eigen::Vector3d& q = mesh.vertices[t[1]];
    const Eigen::Vector3d& r = mesh.vertices[t[2]];
    const double longest =
        std::max({(q - p).squaredNorm(), (r - q).squaredNorm(), (p - r).squaredNorm()});
    if ((q - p).cross(r - p).norm() <= kRelativeArea * longest) ++n;
  }
  return n;
}

std::string metres(double v) {
  std::ostringstream s;
  s.precision(3);
  if (v >= 1.0) {
    s << v << " m";
  } else {
    s << v * 1000.0 << " mm";
  }
  return s.str();
}

}  // namespace

const char* to_string(IssueSeverity severity) {
  return severity == IssueSeverity::kError ? "error" : "warning";
}

std::string issue_prefix(const Assembly& assembly, const Part& part) {
  return (assembly.source.empty() ? assembly.name : assembly.source) + ": part '" + part.name +
         "' (" + part.mesh_file + "): ";
}

bool refuses(const std::vector<GeometryIssue>& issues, bool strict) {
  return std::any_of(issues.begin(), issues.end(), [&](const GeometryIssue& i) {
    return strict || i.severity == IssueSeverity::kError;
  });
}

std::vector<GeometryIssue> check_part_mesh(const Assembly& assembly, const Part& part) {
  std::vector<GeometryIssue> out;
  const std::string prefix = issue_prefix(assembly, part);
  const auto add = [&](IssueSeverity severity, const char* kind, const std::string& problem) {
    out.push_back({severity, kind, part.name, part.mesh_file, prefix + problem});
  };
  const Mesh& mesh = part.mesh;
  const EdgeCounts edges = count_edges(mesh);
  if (edges.boundary > 0) {
    add(IssueSeverity::kWarning, "open-mesh",
        "mesh is open: " + std::to_string(edges.boundary) +
            " edges border only one triangle; close the holes (volume and contact tolerance "
            "assume a closed solid)");
  }
  if (edges.non_manifold > 0) {
    add(IssueSeverity::kWarning, "non-manifold",
        std::to_string(edges.non_manifold) +
            " edges are shared by more than two triangles, not half of them each way (a fin or a "
            "torn surface)");
  }
  if (edges.misoriented > 0) {
    add(IssueSeverity::kWarning, "inconsistent-orientation",
        "triangles are wound inconsistently: " + std::to_string(edges.misoriented) +
            " edges run the same way in both their triangles; make every triangle "
            "counter-clockwise seen from outside");
  }
  const int degenerate = count_degenerate(mesh);
  const auto triangles = static_cast<int>(mesh.triangles.size());
  if (degenerate == triangles) {
    add(IssueSeverity::kError, "degenerate-triangles",
        "all " + std::to_string(triangles) + " triangles have zero area: the mesh has no surface");
    return out;  // volume and size say nothing more about a mesh without surface
  }
  if (degenerate > 0) {
    add(IssueSeverity::kWarning, "degenerate-triangles",
        std::to_string(degenerate) + " of " + std::to_string(triangles) +
            " triangles have zero area");
  }
  const Bounds b = bounds_of(mesh, Eigen::Isometry3d::Identity());
  const double extent = b.size().maxCoeff();
  const double volume = volume_of(mesh);
  // A closed solid encloses a volume comparable to its box; a sheet or a surface listed twice
  // with opposite windings (double-sided) encloses none, up to rounding.
  constexpr double kZeroVolume = 1e-6;
  if (std::abs(volume) <= kZeroVolume * b.size().prod() || std::abs(volume) < 1e-18) {
    add(IssueSeverity::kError, "zero-volume",
        "mesh encloses no volume (a sheet or a double-sided surface); the planner needs a closed "
        "solid");
  } else if (volume < 0.0) {
    add(IssueSeverity::kWarning, "inside-out",
        "mesh is inside out (enclosed volume is negative: its triangles face inwards)");
  }
  if (extent > kLargestPlausiblePartM || extent < kSmallestPlausiblePartM) {
    const bool big = extent > kLargestPlausiblePartM;
    add(IssueSeverity::kWarning, "implausible-size",
        "part is " + metres(extent) + " across, implausible with \"units\": \"" + assembly.units +
            "\"; " +
            (big ? "is the mesh in millimetres (\"units\": \"mm\")?"
                 : "is the mesh in metres (\"units\": \"m\")?"));
  }
  return out;
}

std::vector<GeometryIssue> check_meshes(const Assembly& assembly) {
  std::vector<GeometryIssue> out;
  for (const Part& p : assembly.parts) {
    std::vector<GeometryIssue> part = check_part_mesh(assembly, p);
    out.insert(out.end(), part.begin(), part.end());
  }
  return out;
}

}  // namespace hybridcell::model
