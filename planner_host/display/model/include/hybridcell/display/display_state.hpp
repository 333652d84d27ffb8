// What the operator display shows, as plain structs. The cell fills a DisplayState and hands it to
// DisplayServer::publish; the page renders exactly this and keeps no other state.
//
// Units: metres and the cell frame (x, y on the floor, z up) everywhere; quaternions are
// (w, x, y, z) and unit length. The JSON form is the page's schema, documented in docs/display.md;
// to_json() is the only place that writes it.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hybridcell::display {

// Mirrors protocol::SafetyMode; kept separate so the display does not depend on the wire format.
enum class SafetyMode : std::uint8_t { kRun, kSlow, kStop, kFault };

// kInfo: shown in the alert list. kWarning: amber banner and a short tone. kAlarm: red banner,
// repeated tone and the text spoken, until the state no longer contains the alert.
enum class Severity : std::uint8_t { kInfo, kWarning, kAlarm };

struct Pose {
  std::array<double, 3> position_m{0, 0, 0};
  std::array<double, 4> quaternion_wxyz{1, 0, 0, 0};
};

struct InstructionView {
  int step = 0;        // 1-based; 0 = no instruction yet
  int step_count = 0;  // steps in the whole plan
  std::string text;    // large text, e.g. "Place MAIN FAN on ASSEMBLY TABLE"
  std::string part_name;
  std::string look_alike_hint;  // e.g. "Not SECOND COMPRESSOR: look for 14 blades"; may be empty
  std::string speech;           // spoken once when it changes; empty = speak `text`
};

// What the human is asked to do in the current step (written into the JSON's "instruction"
// object), for the page's badge and for the simulated worker. Kept apart from InstructionView so
// brace-initialised instructions stay valid.
struct StepAction {
  // "pick", "place_intake" (control point 2, at `place`), "place_fixture" (at `place`),
  // "return" (the part in hand to the bin), "correct" (the part at control point 2),
  // "finish" (a finishing step by hand), "wait", "done"; empty = not set.
  std::string kind;
  std::optional<Pose> place;  // where the part goes (part frame -> cell frame)
  std::string confirm_id;     // set when the step is confirmed on the display (tap "Done")
};

// The part of the current step in the 3D view: drawn at target + exploded offset, then animated
// along the insertion path into the target pose (or from `observed` into `target`).
struct PartView {
  std::string name;
  std::string mesh_url;  // from DisplayServer::mesh_url(); empty = no mesh, a box is drawn
  Pose target;
  std::vector<std::array<double, 3>> insertion_path_m;  // approach waypoints, ending at target
  std::array<double, 3> exploded_offset_m{0, 0, 0};
  std::vector<std::string> look_alikes;  // names of parts easily confused with this one
  // Set for a pose correction: where the part lies now. The view then turns the part from this
  // pose into `target` instead of animating the insertion path.
  std::optional<Pose> observed;
};

// A part already in the partial assembly, drawn as grey context around the current part.
struct PlacedPart {
  std::string name;
  std::string mesh_url;
  Pose pose;
};

struct Alert {
  Severity severity = Severity::kInfo;
  std::string id;  // stable while the condition lasts; the page beeps/speaks once per new id
  std::string text;
};

// safety_mcu's state as the screen shows it; built by to_safety_view() (safety_view.hpp), the one
// source of the stop reason for both the safety panel and the banner (show_safety()).
struct SafetyView {
  SafetyMode mode = SafetyMode::kStop;
  // Smallest sphere-to-swept-robot distance safety_mcu measured (m); negative when a sphere
  // reaches into the robot's swept volume. The page never shows it negative (separation_text()).
  double min_separation_m = 0;
  double required_separation_m = 0;  // what it was compared with (m)
  std::string reason;                // e.g. "human inside the required separation"; empty in RUN
  int speed_pct = -1;                // commanded speed override 0..100 %; -1 = unknown
  std::uint32_t reasons = 0;         // protocol::SafetyReason bits behind `reason`
  // What the worker must do now, e.g. "Step back from the robot"; empty = nothing (a hold time,
  // start-up, slow motion): then no banner is raised for the safety state.
  std::string action;
};

struct Circle2 {
  double x_m = 0, y_m = 0, r_m = 0;
};

using Polyline2 = std::vector<std::array<double, 2>>;

struct TopView {
  std::vector<Circle2> human_spheres;  // projections of the tracked spheres on the floor
  std::vector<Polyline2> robot_links;  // each link as a floor polyline, base first
  Polyline2 cell_outline_m;            // closed polygon of the cell's floor
  std::vector<Polyline2> zones;        // control point regions, drawn dashed
};

struct DisplayState {
  std::uint64_t sequence = 0;  // set by the publisher; the page ignores older states
  InstructionView instruction;
  StepAction action;
  std::optional<PartView> part;
  std::vector<PlacedPart> assembled;
  std::vector<Alert> alerts;
  std::string pose_correction;  // e.g. "Rotate FRONT SHAFT 90 deg clockwise"; empty = none
  std::vector<std::string> pose_corrections;  // the same as separate lines, in the order to apply
  SafetyView safety;
  TopView top_view;
};

[[nodiscard]] std::string_view to_string(SafetyMode mode);    // "RUN", "SLOW", "STOP", "FAULT"
[[nodiscard]] std::string_view to_string(Severity severity);  // "info", "warning", "alarm"

// The page's JSON (schema "hybridcell-display/1"). Non-finite numbers are written as null so a
// bad sensor value can never produce JSON the browser refuses. Allocates; cost O(size of state).
[[nodiscard]] std::string to_json(const DisplayState& state);

}  // namespace hybridcell::display
