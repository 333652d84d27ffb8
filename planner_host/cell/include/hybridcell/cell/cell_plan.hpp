// What the cell needs of the assembly plan, as plain data: per part its name, look-alike hints,
// the human's finishing steps, where it goes in the assembly and where the human puts it for the
// robot; the precedence constraints and the current sequence. Built once from planning's
// results (make_cell_plan) and written at the head of the event log, so a replay needs neither
// the meshes nor the planner. Poses are in the cell frame (m, quaternion w x y z).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "hybridcell/display/display_state.hpp"

namespace hybridcell::cell {

struct PartInfo {
  std::string name;
  bool in_product = true;
  std::vector<std::string> pick_warnings;  // look-alike hints for the pick step
  std::vector<std::string> look_alikes;    // names of the parts easily confused with this one
  std::vector<std::string> finishing;      // the human's finishing steps; the robot waits for them
  display::Pose target;                    // in the finished assembly on the fixture
  std::vector<std::array<double, 3>> insertion_path_m;  // outside -> target
  std::array<double, 3> exploded_offset_m{0, 0, 0};
  display::Pose intake;                    // required pose at control point 2 (robot's grasp)
};

struct CellPlan {
  std::vector<PartInfo> parts;               // manifest order; index = part number
  int base = -1;                             // the part the human puts on the fixture first
  std::vector<std::pair<int, int>> before;   // (a, b): a must be in before b
  std::vector<int> sequence;                 // planned order, base first
  [[nodiscard]] int index_of(const std::string& name) const;  // -1 if absent
};

// JSON object (used in the event log's header). from_json throws std::invalid_argument naming the
// bad key for a malformed plan (index out of range, missing field).
[[nodiscard]] std::string plan_to_json(const CellPlan& plan);
[[nodiscard]] CellPlan plan_from_json(const std::string& text);

}  // namespace hybridcell::cell

namespace hybridcell::planning {
struct Manifest;
struct PlanResult;
struct InstructionSet;
}  // namespace hybridcell::planning

namespace hybridcell::cell {

struct CellConfig;

// From planning's results (plan complete, instructions made for plan.sequence): the assembly
// frame is put on the fixture (fixture position and yaw, lifted so the base's lowest point rests
// on it); each part's intake pose is control point 2's place_m with the part's assembled
// orientation, lifted so it rests on the table. Throws std::invalid_argument for an incomplete plan.
[[nodiscard]] CellPlan make_cell_plan(const planning::Manifest& manifest, const planning::PlanResult& plan,
                                      const planning::InstructionSet& instructions, const std::vector<int>& sequence,
                                      const CellConfig& config);

}  // namespace hybridcell::cell
