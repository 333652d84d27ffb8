#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "hybridcell/cell/cell_plan.hpp"

namespace hybridcell::cell {
namespace {

using nlohmann::json;

json pose_json(const display::Pose& p) { return {{"p", p.position_m}, {"q", p.quaternion_wxyz}}; }

display::Pose pose_from(const json& j, const std::string& where) {
  display::Pose p;
  if (!j.is_object() || !j.contains("p") || !j.contains("q")) throw std::invalid_argument("cell plan: " + where + ": pose needs p and q");
  p.position_m = j.at("p").get<std::array<double, 3>>();
  p.quaternion_wxyz = j.at("q").get<std::array<double, 4>>();
  return p;
}

// A part index, read as a whole number before any conversion: nlohmann's get<int>() of a
// floating-point value outside int's range is undefined behaviour (event_log_fuzz,
// fuzz/regressions/event_log/huge_float_index.jsonl). Range against the part list is checked later.
int index_from(const json& j, const char* what) {
  if (!j.is_number_integer())
    throw std::invalid_argument(std::string("cell plan: ") + what + ": not a whole number");
  const std::int64_t v = j.get<std::int64_t>();
  if (v < 0 || v > 1000000)
    throw std::invalid_argument(std::string("cell plan: ") + what + ": index out of range");
  return static_cast<int>(v);
}

}  // namespace

int CellPlan::index_of(const std::string& name) const {
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (parts[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::string plan_to_json(const CellPlan& plan) {
  json parts = json::array();
  for (const PartInfo& p : plan.parts) {
    parts.push_back({{"name", p.name},
                     {"in_product", p.in_product},
                     {"pick_warnings", p.pick_warnings},
                     {"look_alikes", p.look_alikes},
                     {"finishing", p.finishing},
                     {"target", pose_json(p.target)},
                     {"insertion_path_m", p.insertion_path_m},
                     {"exploded_offset_m", p.exploded_offset_m},
                     {"intake", pose_json(p.intake)}});
  }
  json before = json::array();
  for (const auto& [a, b] : plan.before) before.push_back({a, b});
  return json{{"parts", parts}, {"base", plan.base}, {"before", before}, {"sequence", plan.sequence}}.dump();
}

CellPlan plan_from_json(const std::string& text) {
  CellPlan plan;
  try {
    const json j = json::parse(text);
    for (const json& p : j.at("parts")) {
      PartInfo i;
      i.name = p.at("name").get<std::string>();
      i.in_product = p.at("in_product").get<bool>();
      i.pick_warnings = p.at("pick_warnings").get<std::vector<std::string>>();
      i.look_alikes = p.at("look_alikes").get<std::vector<std::string>>();
      i.finishing = p.at("finishing").get<std::vector<std::string>>();
      i.target = pose_from(p.at("target"), i.name + ".target");
      i.insertion_path_m = p.at("insertion_path_m").get<std::vector<std::array<double, 3>>>();
      i.exploded_offset_m = p.at("exploded_offset_m").get<std::array<double, 3>>();
      i.intake = pose_from(p.at("intake"), i.name + ".intake");
      plan.parts.push_back(std::move(i));
    }
    plan.base = index_from(j.at("base"), "base");
    for (const json& b : j.at("before"))
      plan.before.emplace_back(index_from(b.at(0), "before"), index_from(b.at(1), "before"));
    for (const json& s : j.at("sequence")) plan.sequence.push_back(index_from(s, "sequence"));
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("cell plan: ") + e.what());
  }
  const int n = static_cast<int>(plan.parts.size());
  const auto bad = [n](int i) { return i < 0 || i >= n; };
  if (bad(plan.base)) throw std::invalid_argument("cell plan: base index out of range");
  for (int s : plan.sequence) {
    if (bad(s)) throw std::invalid_argument("cell plan: sequence index out of range");
  }
  for (const auto& [a, b] : plan.before) {
    if (bad(a) || bad(b)) throw std::invalid_argument("cell plan: constraint index out of range");
  }
  return plan;
}

}  // namespace hybridcell::cell
