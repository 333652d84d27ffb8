// The assembly manifest: the file users write to give the cell their product, and its one parser.
// Format (JSON, documented in docs/planning.md):
//   { "format": "hybridcell-assembly/1", "name": "...", "units": "m"|"mm",
//     "base": "<part name>" (optional; default: the part with the largest volume),
//     "table": "ASSEMBLY TABLE", "gravity": [0, 0, -1] (direction, world frame),
//     "tolerances": { "contact": 0.0005, "step": 0.002 }          (in "units"),
//     "planning":   { "seed": 1, "time_budget_s": 120, "test_budget_s": 0.3, "initial_k": 3 },
//     "parts": [ { "name": "...", "mesh": "meshes/x.stl" (relative to the manifest),
//                  "position": [x,y,z] (units), "quaternion_wxyz": [w,x,y,z],
//                  "in_product": true, "features": { "blades": 12 },
//                  "held": "fixture" | "human" (optional: what holds it if nothing below does),
//                  "symmetry": "cyclic:12:0,0,1:flip" (read by planner_host/parts),
//                  "human_steps": [ { "verb": "Secure", "text": "Secure COVER by hand" } ] } ] }
// The manifest file and the meshes it names are untrusted input (fuzz/manifest_fuzz.cpp).
#pragma once

#include "hybridcell/model/assembly.hpp"

#include <string>

namespace hybridcell::model {

// Reads and validates a manifest and all its meshes (model::load_mesh). Never throws. Returns
// false, leaves *out untouched (nothing half-loaded escapes) and sets *error to a text naming the
// file, the part where there is one, and the problem:
//   "cannot open manifest <path>", "<path>: not valid JSON: ...",
//   "<path>: 'format' must be \"hybridcell-assembly/1\"", "<path>: 'units' must be \"m\" or
//   \"mm\"...",
//   "<path>: 'parts' must be a non-empty array", "<path>: duplicate part name '<name>'",
//   "<path>: base '<name>' is not a part" / "is not in the product",
//   "<path>: part '<name>': <mesh error>" (load_mesh's text), a bad pose, tolerance or budget,
//   "<path>: 'gravity' must be a non-zero direction", "<path>: part '<name>': 'held' must be
//   \"fixture\" or \"human\"",
//   "<path>: wrong type in manifest: ..." for a key of the wrong JSON type.
// On true, every part has a non-empty unique name, a finite pose and a non-empty mesh;
// tolerances and budgets are > 0 and initial_k >= 1. Cost: the manifest plus its meshes.
[[nodiscard]] bool load_assembly(const std::string& manifest_path, Assembly* out,
                                 std::string* error);

// Writes the manifest JSON (not the meshes) in metres, each part's "symmetry" and "held" when
// set, "gravity" when it is not the default -z.
// Returns false with *error = "cannot write manifest <path>" on an I/O failure.
[[nodiscard]] bool save_assembly(const Assembly& assembly, const std::string& path,
                                 std::string* error);

}  // namespace hybridcell::model
