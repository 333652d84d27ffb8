#include <cmath>

#include <nlohmann/json.hpp>

#include "hybridcell/display/display_state.hpp"
#include "hybridcell/display/safety_view.hpp"

namespace hybridcell::display {
namespace {

using nlohmann::json;

// A NaN or infinity from a sensor must not make the whole message unparsable for the browser.
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

template <std::size_t N>
json vec(const std::array<double, N>& a) {
  json out = json::array();
  for (double v : a) out.push_back(num(v));
  return out;
}

json pose(const Pose& p) {
  return {{"position_m", vec(p.position_m)}, {"quaternion_wxyz", vec(p.quaternion_wxyz)}};
}

json polyline(const Polyline2& line) {
  json out = json::array();
  for (const auto& pt : line) out.push_back(vec(pt));
  return out;
}

json part(const PartView& p) {
  json path = json::array();
  for (const auto& pt : p.insertion_path_m) path.push_back(vec(pt));
  return {{"name", p.name},
          {"mesh_url", p.mesh_url},
          {"target", pose(p.target)},
          {"insertion_path_m", std::move(path)},
          {"exploded_offset_m", vec(p.exploded_offset_m)},
          {"look_alikes", p.look_alikes},
          {"observed_pose", p.observed ? pose(*p.observed) : json(nullptr)}};
}

json top_view(const TopView& t) {
  json spheres = json::array();
  for (const auto& c : t.human_spheres) {
    spheres.push_back({{"x_m", num(c.x_m)}, {"y_m", num(c.y_m)}, {"r_m", num(c.r_m)}});
  }
  json links = json::array();
  for (const auto& l : t.robot_links) links.push_back(polyline(l));
  json zones = json::array();
  for (const auto& z : t.zones) zones.push_back(polyline(z));
  return {{"human_spheres", std::move(spheres)},
          {"robot_links", std::move(links)},
          {"cell_outline_m", polyline(t.cell_outline_m)},
          {"zones", std::move(zones)}};
}

}  // namespace

std::string_view to_string(SafetyMode mode) {
  switch (mode) {
    case SafetyMode::kRun:
      return "RUN";
    case SafetyMode::kSlow:
      return "SLOW";
    case SafetyMode::kStop:
      return "STOP";
    case SafetyMode::kFault:
      return "FAULT";
  }
  return "FAULT";  // an out-of-range value is shown as the safe reading
}

std::string_view to_string(Severity severity) {
  switch (severity) {
    case Severity::kInfo:
      return "info";
    case Severity::kWarning:
      return "warning";
    case Severity::kAlarm:
      return "alarm";
  }
  return "alarm";
}

std::string to_json(const DisplayState& s) {
  json alerts = json::array();
  for (const auto& a : s.alerts) {
    alerts.push_back({{"severity", to_string(a.severity)}, {"id", a.id}, {"text", a.text}});
  }
  json assembled = json::array();
  for (const auto& p : s.assembled) {
    assembled.push_back({{"name", p.name}, {"mesh_url", p.mesh_url}, {"pose", pose(p.pose)}});
  }
  const auto& i = s.instruction;
  json out = {
      {"schema", "hybridcell-display/1"},
      {"type", "state"},
      {"sequence", s.sequence},
      {"instruction",
       {{"step", i.step},
        {"step_count", i.step_count},
        {"text", i.text},
        {"part_name", i.part_name},
        {"look_alike_hint", i.look_alike_hint},
        {"speech", i.speech.empty() ? i.text : i.speech},
        {"kind", s.action.kind},
        {"place", s.action.place ? pose(*s.action.place) : json(nullptr)},
        {"confirm_id", s.action.confirm_id}}},
      {"part", s.part ? part(*s.part) : json(nullptr)},
      {"assembled", std::move(assembled)},
      {"alerts", std::move(alerts)},
      {"pose_correction", s.pose_correction},
      {"pose_corrections", s.pose_corrections},
      {"safety",
       {{"mode", to_string(s.safety.mode)},
        {"min_separation_m", num(s.safety.min_separation_m)},
        {"required_separation_m", num(s.safety.required_separation_m)},
        {"reason", s.safety.reason},
        {"separation_text", separation_text(s.safety)},
        {"speed_pct", s.safety.speed_pct >= 0 ? json(s.safety.speed_pct) : json(nullptr)},
        {"speed_text", speed_text(s.safety)},
        {"reasons", s.safety.reasons},
        {"action", s.safety.action}}},
      {"top_view", top_view(s.top_view)},
  };
  // Invalid UTF-8 in a part name from a file is replaced, not thrown on.
  return out.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace hybridcell::display
