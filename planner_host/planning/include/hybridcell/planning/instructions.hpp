// Instructions for the operator and the display (paper sec. 4.2): text steps in the paper's
// style ("Pick up MAIN FAN", "Place MAIN FAN on ASSEMBLY TABLE"), the robot's assembly step,
// the manifest's human finishing steps (the robot waits for them), look-alike warnings, and
// per part the display data: target pose, insertion path (the reversed removal path),
// insertion direction, exploded-view offset. Identical parts (interchangeable.hpp) are named as
// interchangeable ("Pick up any of the 4 clips", "Place the clip on ASSEMBLY TABLE") and get no
// look-alike hints against each other. Regenerate after every replanning.
#pragma once

#include "hybridcell/planning/planner.hpp"
#include "hybridcell/planning/similarity.hpp"

#include <string>
#include <vector>

namespace hybridcell::planning {

enum class Actor { kHuman, kRobot };

struct Instruction {
  Actor actor{Actor::kHuman};
  std::string verb;                   // "Pick up", "Place", "Assemble", or the manifest's verb
  std::string text;                   // full sentence in the paper's style
  int part{-1};                       // manifest index
  bool robot_waits{false};            // human finishing step: the robot holds until it is confirmed
  std::vector<std::string> warnings;  // look-alike hints for pick steps
};

struct DisplayStep {
  int part{-1};
  Eigen::Isometry3d target_pose{Eigen::Isometry3d::Identity()};  // world, m
  Eigen::Vector3d insertion_direction{Eigen::Vector3d::Zero()};  // unit, last approach motion
  std::vector<Eigen::Isometry3d> insertion_path;                 // world poses, outside -> target
  Eigen::Vector3d exploded_offset{Eigen::Vector3d::Zero()};      // m, from the target pose
  int layer{-1};                                                 // disassembly layer
};

struct InstructionSet {
  std::vector<Instruction> steps;
  std::vector<DisplayStep> display;  // one per part of the sequence, in order
};

struct InstructionConfig {
  double look_alike_threshold{0.35};  // shape_distance below this is a look-alike pair
  double exploded_spacing_m{0.0};     // 0: a quarter of the assembly's size
  unsigned seed{1};
};

// sequence: manifest indices, base first. Throws std::invalid_argument on an index that is
// not a planned part.
[[nodiscard]] InstructionSet make_instructions(const Manifest& manifest, const PlanResult& plan,
                                               const std::vector<int>& sequence,
                                               const InstructionConfig& config = {});

// Numbered human steps and unnumbered robot lines, one per line.
[[nodiscard]] std::string format_text(const InstructionSet& set);

// Side view (x-z) of the exploded assembly, one panel per disassembly layer: panel i shows the
// layers 0..i moved out along their offsets. Parts as their projected boxes, labelled.
[[nodiscard]] std::string exploded_svg(const Manifest& manifest, const PlanResult& plan,
                                       const InstructionSet& set);

}  // namespace hybridcell::planning
