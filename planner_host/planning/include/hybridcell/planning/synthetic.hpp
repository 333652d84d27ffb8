// Generated test assemblies of any size for the benchmark and the tests: a base plate with
// towers (a peg, rings stacked on it, a cap) and bridge bars across pairs of caps, so parts
// interlock within a tower (rings need the peg, the cap's skirt and top lock the rings and the peg)
// and across towers (a bridge locks two caps, and lies on both: the lower tower's cap is thicker).
// Exactly `parts` parts (>= 4), meshes in memory, poses in m.
#pragma once

#include "hybridcell/planning/manifest.hpp"

namespace hybridcell::planning {

[[nodiscard]] Manifest make_tower_assembly(int parts);

// The issue-23 gearbox (10 parts, metres, gravity -z): an open HOUSING (floor and four walls,
// the base), SHAFT A and SHAFT B (identical pins standing on the floor), GEAR A and GEAR B
// (different sizes, lying on the floor around the shafts), a COVER lying on the wall tops and
// CLIP 1..4 (identical) lying on the cover's corners. Geometry alone lets the cover slide out
// sideways under the clips, so without gravity a clip could go in before the cover exists.
[[nodiscard]] Manifest make_gearbox_assembly();

// An assembly that needs rotations to come apart (issue 23's benchmark): a RACK (a base plate
// carrying `locks` frames in a grid, each four legs and a plate with a slot along x; one part,
// the base) and a KEY per frame whose crossbar rests on the base plate under the slotted plate,
// turned across the slot, its shaft rising through it. A key comes out only turned a quarter
// about z (then the crossbar fits the slot) and lifted: no straight move frees it. locks + 1
// parts (locks >= 1), meshes in memory, metres, gravity -z.
[[nodiscard]] Manifest make_twist_lock_assembly(int locks);

}  // namespace hybridcell::planning
