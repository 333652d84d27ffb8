// The candidate parts of an assembly: the assembly model's parts (model::Assembly, loaded once
// from the manifest) with the symmetries registration needs, or a plain list of mesh files
// (name = file stem).
#pragma once

#include <string>
#include <vector>

#include "hybridcell/model/assembly.hpp"
#include "hybridcell/parts/identify.hpp"

namespace hybridcell::parts {

struct PartSpec {
  std::string name;
  std::string mesh_path;
  TriangleMesh mesh;       // part frame, m
  Symmetry symmetry;       // manifest "symmetry" string if given (centre and flip axis fitted to the
                           // mesh: area centroid, best of 180 flip directions), else detected
  bool in_product = true;  // false: shipped with the set but not part of this assembly
};

struct PartSet {
  std::vector<PartSpec> parts;
  std::string error;       // names the file, the part and the problem
  [[nodiscard]] bool ok() const { return error.empty(); }
};

// The assembly's parts in manifest order, each with its manifest "symmetry" (e.g.
// "cyclic:12:0,0,1:flip") placed on the mesh, or the detected one where none is stated. Never
// throws; a malformed symmetry gives error "<manifest>: part '<name>': malformed \"symmetry\""
// and no parts. Cost: symmetry detection or placement per part (seconds for the jet engine).
[[nodiscard]] PartSet make_part_set(const model::Assembly& assembly);
// model::load_assembly then make_part_set; the loader's error text on failure. Never throws.
[[nodiscard]] PartSet load_manifest(const std::string& path);
// Each file through model::load_mesh; the first mesh error on failure. Never throws.
[[nodiscard]] PartSet load_mesh_list(const std::vector<std::string>& paths, double unit_scale);

// Model clouds for the named parts (all when names is empty); unknown names are an error.
// max_spacing_m > 0: a part whose surface `samples` points would cover more sparsely than one
// per max_spacing_m^2 gets area / max_spacing_m^2 samples instead (a big part's model must be as
// dense as the scan, or its own sampling reads as misfit). Cost: the samples per part, plus the
// k-d tree.
struct ModelBuild {
  std::vector<PartModel> models;
  std::string error;
};
[[nodiscard]] ModelBuild build_models(const PartSet& set, const std::vector<std::string>& names,
                                      std::size_t samples, double max_spacing_m = 0.0);

// A hint when the scan and the models cannot be the same objects in the same units: "" when
// some part in `set` is within `factor` of the cluster's size (largest bounding-box edge), else
// "cluster 0.14 m across, the parts 140-220 m: check the units of the models (mm declared as
// m?)". A cluster is a partial view (up to a whole part), so only a mismatch of several times
// either way is reported. Cost O(cluster points + mesh vertices); never throws.
[[nodiscard]] std::string units_hint(const Points& cluster, const PartSet& set,
                                     double factor = 5.0);

}  // namespace hybridcell::parts
