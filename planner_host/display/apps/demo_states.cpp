#include "demo_states.hpp"

#include <fstream>
#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "hybridcell/display/safety_view.hpp"

namespace hybridcell::display {
namespace {

// The cell layout of the demo (cell frame, m): robot base at the origin, assembly table top at
// kTable, the human's side of the table at negative y.
constexpr std::array<double, 3> kTable{0.70, 0.0, 0.78};
constexpr int kSteps = 22;  // pick + place for each of the 11 product parts

// safety_mcu's status as the cell would receive it, through the same words the cell uses.
SafetyView safety(protocol::SafetyMode mode, float min_m, float required_m, std::uint32_t reasons,
                  std::uint8_t speed_pct) {
  protocol::SafetyStatus st;
  st.mode = mode;
  st.min_separation_m = min_m;
  st.required_separation_m = required_m;
  st.reasons = reasons;
  st.speed_override_pct = speed_pct;
  return to_safety_view(st);
}

using Poses = std::map<std::string, Pose, std::less<>>;

Poses load_poses(const std::filesystem::path& manifest) {
  std::ifstream in(manifest);
  if (!in) throw std::runtime_error("display_demo: cannot open manifest " + manifest.string());
  const auto doc = nlohmann::json::parse(in, nullptr, false);
  if (doc.is_discarded() || !doc.contains("parts")) {
    throw std::runtime_error("display_demo: manifest " + manifest.string() +
                             " is not an assembly manifest");
  }
  Poses poses;
  for (const auto& p : doc["parts"]) {
    Pose pose;
    const auto pos = p.value("position", std::vector<double>{0, 0, 0});
    const auto q = p.value("quaternion_wxyz", std::vector<double>{1, 0, 0, 0});
    if (pos.size() != 3 || q.size() != 4) continue;
    for (std::size_t i = 0; i < 3; ++i) pose.position_m[i] = kTable[i] + pos[i];
    for (std::size_t i = 0; i < 4; ++i) pose.quaternion_wxyz[i] = q[i];
    poses[p.value("name", std::string())] = pose;
  }
  return poses;
}

struct Builder {
  Poses poses;
  const DisplayServer& server;

  const Pose& pose(const std::string& name) const {
    const auto it = poses.find(name);
    if (it == poses.end())
      throw std::runtime_error("display_demo: manifest has no part \"" + name + "\"");
    return it->second;
  }

  PartView part(const std::string& name, std::vector<std::string> look_alikes = {}) const {
    PartView v;
    v.name = name;
    v.mesh_url = server.mesh_url(name).value_or("");
    v.target = pose(name);
    const auto& t = v.target.position_m;
    v.exploded_offset_m = {0, 0, 0.30};  // parts go on from above along -z
    v.insertion_path_m = {{t[0], t[1], t[2] + 0.08}, t};
    v.look_alikes = std::move(look_alikes);
    return v;
  }

  std::vector<PlacedPart> assembled(const std::vector<std::string>& names) const {
    std::vector<PlacedPart> out;
    out.reserve(names.size());
    for (const auto& n : names) out.push_back({n, server.mesh_url(n).value_or(""), pose(n)});
    return out;
  }
};

TopView top_view(const std::vector<Circle2>& human, const Polyline2& arm) {
  TopView t;
  t.cell_outline_m = {{-0.6, -1.7}, {1.7, -1.7}, {1.7, 0.8}, {-0.6, 0.8}};
  t.zones = {{{1.05, -1.55}, {1.55, -1.55}, {1.55, -1.05}, {1.05, -1.05}},  // control point 1: bins
             {{0.45, -0.60}, {0.85, -0.60}, {0.85, -0.30}, {0.45, -0.30}},  // control point 2
             {{0.50, -0.20}, {0.90, -0.20}, {0.90, 0.20}, {0.50, 0.20}}};   // assembly table
  t.robot_links.reserve(arm.size());
  for (std::size_t i = 1; i < arm.size(); ++i) t.robot_links.push_back({arm[i - 1], arm[i]});
  t.human_spheres = human;
  return t;
}

// A standing operator at the table's front edge: head, torso, hips, two arms.
std::vector<Circle2> human_at(double x, double y, std::array<double, 2> right_hand) {
  return {{x, y, 0.14},
          {x, y + 0.02, 0.22},
          {x - 0.2, y + 0.05, 0.10},
          {x + 0.2, y + 0.05, 0.10},
          {(x + 0.2 + right_hand[0]) / 2, (y + right_hand[1]) / 2, 0.08},
          {right_hand[0], right_hand[1], 0.08}};
}

}  // namespace

std::vector<NamedState> demo_states(const std::filesystem::path& manifest,
                                    const DisplayServer& server) {
  const Builder b{load_poses(manifest), server};
  const Polyline2 arm_at_table{{0, 0}, {0.05, -0.02}, {0.40, -0.12}, {0.62, -0.08}, {0.70, -0.02}};
  const Polyline2 arm_at_cp2{{0, 0}, {0.05, -0.05}, {0.30, -0.30}, {0.55, -0.42}, {0.62, -0.45}};
  const std::vector<std::string> base{"FRONT SHROUD SAFETY", "MAIN FAN", "SHROUD", "FRONT SHAFT"};
  std::vector<NamedState> out;

  DisplayState s;
  s.instruction = {9,
                   kSteps,
                   "Place FIRST COMPRESSOR on FRONT SHAFT",
                   "FIRST COMPRESSOR",
                   "Looks like SECOND COMPRESSOR: FIRST COMPRESSOR is the one with the wider hub",
                   ""};
  s.part = b.part("FIRST COMPRESSOR", {"SECOND COMPRESSOR", "THIRD COMPRESSOR"});
  s.assembled = b.assembled(base);
  s.alerts = {{Severity::kInfo, "plan", "Plan: 11 parts, robot assembles after control point 2"}};
  s.safety = safety(protocol::SafetyMode::kRun, 1.34f, 0.62f, 0, 100);
  s.top_view = top_view(human_at(0.75, -1.05, {0.85, -0.80}), arm_at_table);
  out.push_back({"instruction", s});

  s = {};
  s.instruction = {19, kSteps, "Pick up EXHAUST TURBINE", "EXHAUST TURBINE", "", ""};
  s.part = b.part("EXHAUST TURBINE");
  s.assembled =
      b.assembled({"FRONT SHROUD SAFETY", "MAIN FAN", "SHROUD", "FRONT SHAFT", "FIRST COMPRESSOR",
                   "SECOND COMPRESSOR", "REAR SHAFT", "SHELL", "REAR BEARING"});
  s.alerts = {{Severity::kAlarm, "cp1-wrong-part-19",
               "WRONG PART: THIRD COMPRESSOR cannot go next. Return it to its bin and pick EXHAUST "
               "TURBINE."}};
  s.safety = safety(protocol::SafetyMode::kRun, 1.10f, 0.62f, 0, 100);
  s.top_view = top_view(human_at(1.30, -1.25, {1.30, -1.05}), arm_at_table);
  out.push_back({"alarm", s});

  s = {};
  s.instruction = {8, kSteps, "Correct FRONT SHAFT at control point 2", "FRONT SHAFT", "", ""};
  // At control point 2 the shaft must stand upright; it was put down lying on its side.
  s.part = b.part("FRONT SHAFT");
  s.part->target.position_m = {0.65, -0.45, kTable[2]};
  s.part->insertion_path_m.clear();
  s.part->exploded_offset_m = {0, 0, 0};
  s.part->observed = Pose{{0.65, -0.45, kTable[2] + 0.03}, {0.7071068, 0.7071068, 0, 0}};
  s.alerts = {
      {Severity::kWarning, "cp2-pose-8", "Robot waits: FRONT SHAFT is not in the expected pose"}};
  s.pose_correction =
      "Stand FRONT SHAFT upright (it lies tilted 90 deg), flange down, then step back";
  s.safety = safety(protocol::SafetyMode::kSlow, 0.71f, 0.62f, protocol::kReasonSeparation, 40);
  s.top_view = top_view(human_at(0.70, -0.95, {0.66, -0.55}), arm_at_table);
  out.push_back({"pose_correction", s});

  s = {};
  s.instruction = {12, kSteps, "Pick up REAR SHAFT", "REAR SHAFT", "", ""};
  s.part = b.part("REAR SHAFT");
  s.assembled =
      b.assembled({"FRONT SHROUD SAFETY", "MAIN FAN", "SHROUD", "FRONT SHAFT", "FIRST COMPRESSOR"});
  s.safety = safety(protocol::SafetyMode::kStop, 0.21f, 0.62f, protocol::kReasonSeparation, 0);
  s.top_view = top_view(human_at(0.62, -0.90, {0.58, -0.50}), arm_at_cp2);
  out.push_back({"safety_stop", s});

  // A finishing step done by hand: the worker confirms it with the large "Done" button while
  // the robot waits at its own table (the separation held, full speed).
  s = {};
  s.instruction = {18, kSteps, "Secure REAR BEARING on the REAR SHAFT by hand", "REAR BEARING",
                   "", ""};
  s.action.kind = "finish";
  s.action.confirm_id = "finish-8-0";
  s.part = b.part("REAR BEARING");
  s.assembled = b.assembled(base);
  s.safety = safety(protocol::SafetyMode::kRun, 1.05f, 0.62f, 0, 100);
  s.top_view = top_view(human_at(0.75, -1.05, {0.85, -0.80}), arm_at_table);
  out.push_back({"human_step", s});

  // The last state of a run: planner_host stops serving shortly after it.
  s = {};
  s.instruction = {kSteps, kSteps, "Assembly complete", "", "", ""};
  s.action.kind = "done";
  s.assembled = b.assembled(base);
  s.safety = safety(protocol::SafetyMode::kRun, 1.60f, 0.62f, 0, 100);
  s.top_view = top_view(human_at(0.75, -1.25, {0.85, -1.00}), arm_at_table);
  out.push_back({"complete", s});
  return out;
}

}  // namespace hybridcell::display
