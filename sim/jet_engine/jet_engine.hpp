// The paper's simplified jet engine (Kaipa et al. 2018, Fig. 2), built from primitives with
// real interlocking geometry: bladed discs on two shafts inside a shell, a bearing, a cover.
// Geometry (m, assembly axis +z, front at the bottom on the table) is chosen so that
//   - the paper's 11-step sequence is feasible (each part drops in along -z),
//   - FIRST COMPRESSOR and FRONT SHAFT may go in either order (the front shaft's collar passes
//     through the compressor bore), the paper's accepted swap,
//   - once the REAR SHAFT, SHELL or REAR BEARING is in, no COMPRESSOR can go in any more,
//   - the compressors look alike: same hub and blade profile, 12 / 14 / 13 blades; the THIRD
//     COMPRESSOR is a bin look-alike that is not in the product.
#pragma once

#include <map>
#include <string>

#include "hybridcell/planning/manifest.hpp"

namespace hybridcell::sim {

// The manifest with meshes filled in (mesh_file = "meshes/<snake_case>.stl").
[[nodiscard]] planning::Manifest make_jet_engine();

// The true rotational symmetry of each part, as built above, in the part-tracking format
// "cyclic:N:ax,ay,az[:flip]" / "continuous:ax,ay,az[:flip]" (see parts/symmetry.hpp); part name ->
// text. Detecting it from the mesh confuses look-alikes (16 vs 17 blades), so the generator,
// which knows the geometry, states it. Bladed parts: N = blade count, flip when the blades sit at
// the hub's mid-height (a half turn about a radial axis through a blade maps the part onto
// itself). Blade-less parts are round (the 48-segment tube is a tessellation of a circle).
[[nodiscard]] std::map<std::string, std::string> jet_engine_symmetries();

// Writes `m` to `path` as planning's save_manifest does, plus each part's "symmetry" key from
// jet_engine_symmetries() (planning ignores the key; part tracking reads it). Throws
// std::runtime_error naming the file when it cannot be read back or written.
void save_jet_engine_manifest(const planning::Manifest& m, const std::string& path);

}  // namespace hybridcell::sim
