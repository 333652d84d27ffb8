// What the simulated worker reads from the operator display: the display's WebSocket JSON
// (schema "hybridcell-display/1", docs/display.md) reduced to the fields a person acts on: the
// instruction (text, part, `kind`, `place` pose, `confirm_id`), the pose correction lines, the
// alerts, the assembled parts and the robot's links in the top view (to see it move). Without a
// `kind` the verb of the instruction text decides.
//
// parse_display_view() never throws; a malformed message gives false and a reason, and the
// worker keeps acting on the last good view. Allocates. Units: m, cell frame.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hybridcell/parts/cloud.hpp"

namespace hybridcell::world {

struct ViewAlert {
  std::string severity;  // "info" | "warning" | "alarm"
  std::string id;
  std::string text;
};

enum class StepKind : std::uint8_t { kNone, kPick, kPlace, kReturn, kCorrect, kFinish, kWait, kOther };

struct DisplayView {
  std::uint64_t sequence = 0;
  int step = 0;
  StepKind kind = StepKind::kNone;
  std::string text;        // the instruction as shown
  std::string part_name;   // the instruction's part
  std::string destination; // "cp2", "fixture" or "" (unknown: the worker decides)
  std::optional<parts::Similarity> place_pose;  // where the part goes (part -> cell), if shown
  std::string confirm_id;  // the worker confirms a step with this id when done ("" = no need)
  std::string pose_correction;                 // as shown (the lines joined)
  std::vector<std::string> pose_corrections;   // the same as separate lines, if given
  std::vector<ViewAlert> alerts;
  std::vector<std::string> assembled;
  std::string safety_mode;                     // "RUN", "SLOW", "STOP", "FAULT"
  std::vector<double> robot_links_flat;        // every top-view robot vertex, x y x y ...
};

[[nodiscard]] bool parse_display_view(const std::string& json_text, DisplayView* out, std::string* error);

// Kind of an instruction from its `kind` field ("pick", "place_intake", "place_fixture",
// "return", "correct", "finish", "wait", "done") or, when that is empty, from its text
// ("Pick up X" -> kPick, "Place X ..." -> kPlace, "Wait ..."/"Robot ..." -> kWait, "Return" ->
// kReturn, "Correct" -> kCorrect, any other verb -> kFinish).
[[nodiscard]] StepKind kind_from_field(const std::string& kind, std::string* destination);
[[nodiscard]] StepKind kind_from_text(const std::string& text);

// A correction line as a rigid change of the part at CP2 (cell frame): rotations about the
// vertical through the part, moves toward/away from the robot, to the left/right (as seen by a
// person facing the robot). "turn the part upside down" / "tilt ..." set `flip` / `tilt_deg`.
struct Correction {
  double yaw_rad = 0;               // counter-clockwise seen from above positive
  Eigen::Vector3d shift_m = Eigen::Vector3d::Zero();
  bool flip = false;
  double tilt_deg = 0;
  std::vector<std::string> understood;  // the phrases acted on
};

// Parses every phrase of `text`; `toward_robot` is the horizontal unit vector from CP2 to the
// robot. False when no phrase was understood.
[[nodiscard]] bool parse_corrections(const std::string& text, const Eigen::Vector3d& toward_robot, Correction* out);

}  // namespace hybridcell::world
