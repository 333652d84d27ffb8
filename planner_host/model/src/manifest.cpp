#include "hybridcell/model/manifest.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace hybridcell::model {

using nlohmann::json;

int Assembly::find(const std::string& part_name) const {
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (parts[i].name == part_name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

// Unwinds the parse to load_assembly, which turns it into the error value.
struct Invalid : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double positive(const json& j, const char* key, double fallback, const std::string& where) {
  if (!j.contains(key)) return fallback;
  if (!j[key].is_number()) throw Invalid(where + ": '" + key + "' must be a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v) || v <= 0.0) throw Invalid(where + ": '" + key + "' must be > 0");
  return v;
}

// A whole number in [lo, hi], read without get<int>() (undefined behaviour for 1.2e118).
long long whole(const json& j, const char* key, long long fallback, long long lo, long long hi,
                const std::string& where) {
  if (!j.contains(key)) return fallback;
  const json& v = j[key];
  const std::string range = where + ": '" + key + "' must be a whole number from " +
                            std::to_string(lo) + " to " + std::to_string(hi);
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(hi)) throw Invalid(range);
    return static_cast<long long>(u);
  }
  if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (i < lo || i > hi) throw Invalid(range);
    return i;
  }
  if (!v.is_number()) throw Invalid(where + ": '" + key + "' must be a number");
  const double d = v.get<double>();
  if (!(d >= static_cast<double>(lo) && d <= static_cast<double>(hi)) || d != std::floor(d)) {
    throw Invalid(range);
  }
  return static_cast<long long>(d);
}

Eigen::Vector3d vec3(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) throw Invalid(where + " must be [x, y, z]");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[static_cast<std::size_t>(i)].is_number()) throw Invalid(where + " must hold numbers");
    v[i] = j[static_cast<std::size_t>(i)].get<double>();
  }
  if (!v.allFinite()) throw Invalid(where + " is not finite");
  return v;
}

Part parse_part(const json& jp, double scale, const std::filesystem::path& dir,
                const std::string& file) {
  Part p;
  if (!jp.is_object() || !jp.contains("name") || !jp["name"].is_string()) {
    throw Invalid(file + ": every part needs a string 'name'");
  }
  p.name = jp["name"].get<std::string>();
  const std::string where = file + ": part '" + p.name + "'";
  if (p.name.empty()) throw Invalid(file + ": a part has an empty name");
  if (!jp.contains("mesh") || !jp["mesh"].is_string()) throw Invalid(where + " needs 'mesh'");
  p.mesh_file = jp["mesh"].get<std::string>();
  p.mesh_path = (dir / p.mesh_file).string();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  if (jp.contains("position")) t = scale * vec3(jp["position"], where + " position");
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (jp.contains("quaternion_wxyz")) {
    const json& jq = jp["quaternion_wxyz"];
    if (!jq.is_array() || jq.size() != 4)
      throw Invalid(where + ": quaternion_wxyz needs 4 numbers");
    q = Eigen::Quaterniond(jq[0].get<double>(), jq[1].get<double>(), jq[2].get<double>(),
                           jq[3].get<double>());
    if (!std::isfinite(q.norm()) || q.norm() < 1e-9) throw Invalid(where + ": zero quaternion");
    q.normalize();
  }
  p.pose = Eigen::Isometry3d::Identity();
  p.pose.translate(t);
  p.pose.rotate(q);
  if (jp.contains("in_product")) p.in_product = jp["in_product"].get<bool>();
  if (jp.contains("features")) {
    for (const auto& [k, v] : jp["features"].items()) {
      p.features[k] = v.is_string() ? v.get<std::string>() : v.dump();
    }
  }
  if (jp.contains("human_steps")) {
    for (const json& s : jp["human_steps"]) {
      if (!s.contains("verb") || !s.contains("text")) {
        throw Invalid(where + ": each human step needs 'verb' and 'text'");
      }
      p.human_steps.push_back({s["verb"].get<std::string>(), s["text"].get<std::string>()});
    }
  }
  if (jp.contains("held")) {
    const std::string held = jp["held"].is_string() ? jp["held"].get<std::string>() : "";
    if (held != "fixture" && held != "human")
      throw Invalid(where + ": 'held' must be \"fixture\" or \"human\"");
    p.held = held;
  }
  if (jp.contains("symmetry")) {
    if (!jp["symmetry"].is_string())
      throw Invalid(where + ": malformed \"symmetry\" (not a string)");
    p.symmetry = jp["symmetry"].get<std::string>();
  }
  std::string mesh_error;
  if (!load_mesh(p.mesh_path, scale, &p.mesh, &mesh_error))
    throw Invalid(where + ": " + mesh_error);
  return p;
}

Assembly parse(const json& j, const std::string& path) {
  if (!j.is_object() || j.value("format", "") != "hybridcell-assembly/1") {
    throw Invalid(path + ": 'format' must be \"hybridcell-assembly/1\"");
  }
  Assembly m;
  m.source = path;
  m.name = j.value("name", std::string("assembly"));
  const std::string units = j.value("units", std::string("m"));
  double scale = 1.0;
  if (units == "mm") {
    scale = 0.001;
  } else if (units != "m") {
    throw Invalid(path + ": 'units' must be \"m\" or \"mm\", not \"" + units + "\"");
  }
  m.units = units;
  m.base = j.value("base", std::string());
  m.table = j.value("table", m.table);
  if (j.contains("gravity")) {
    const Eigen::Vector3d g = vec3(j["gravity"], path + ": 'gravity'");
    if (!(g.norm() > 1e-9)) throw Invalid(path + ": 'gravity' must be a non-zero direction");
    m.gravity = g.normalized();
  }
  if (j.contains("tolerances")) {
    const json& t = j["tolerances"];
    m.contact_tolerance_m = scale * positive(t, "contact", m.contact_tolerance_m / scale, path);
    m.step_m = scale * positive(t, "step", m.step_m / scale, path);
  }
  if (j.contains("planning")) {
    const json& pl = j["planning"];
    m.planning.seed = static_cast<unsigned>(
        whole(pl, "seed", m.planning.seed, 0, std::numeric_limits<unsigned>::max(), path));
    m.planning.time_budget_s = positive(pl, "time_budget_s", m.planning.time_budget_s, path);
    m.planning.test_budget_s = positive(pl, "test_budget_s", m.planning.test_budget_s, path);
    m.planning.initial_k = static_cast<int>(whole(pl, "initial_k", m.planning.initial_k,
                                                  std::numeric_limits<int>::min(),
                                                  std::numeric_limits<int>::max(), path));
    if (m.planning.initial_k < 1) throw Invalid(path + ": initial_k must be >= 1");
  }
  if (!j.contains("parts") || !j["parts"].is_array() || j["parts"].empty()) {
    throw Invalid(path + ": 'parts' must be a non-empty array");
  }
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  for (const json& jp : j["parts"]) {
    Part p = parse_part(jp, scale, dir, path);
    if (m.find(p.name) >= 0) throw Invalid(path + ": duplicate part name '" + p.name + "'");
    m.parts.push_back(std::move(p));
  }
  if (!m.base.empty()) {
    const int b = m.find(m.base);
    if (b < 0) throw Invalid(path + ": base '" + m.base + "' is not a part");
    if (!m.parts[static_cast<std::size_t>(b)].in_product) {
      throw Invalid(path + ": base '" + m.base + "' is not in the product");
    }
  }
  return m;
}

}  // namespace

bool load_assembly(const std::string& manifest_path, Assembly* out, std::string* error) {
  std::ifstream in(manifest_path);
  if (!in) {
    *error = "cannot open manifest " + manifest_path;
    return false;
  }
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    *error = manifest_path + ": not valid JSON: " + e.what();
    return false;
  }
  try {
    *out = parse(j, manifest_path);
    return true;
  } catch (const Invalid& e) {
    *error = e.what();
  } catch (const json::exception& e) {
    *error = manifest_path + ": wrong type in manifest: " + e.what();
  }
  return false;
}

bool save_assembly(const Assembly& m, const std::string& path, std::string* error) {
  nlohmann::ordered_json j;
  j["format"] = "hybridcell-assembly/1";
  j["name"] = m.name;
  j["units"] = "m";
  if (!m.base.empty()) j["base"] = m.base;
  j["table"] = m.table;
  if (!m.gravity.isApprox(Eigen::Vector3d(0.0, 0.0, -1.0)))
    j["gravity"] = {m.gravity.x(), m.gravity.y(), m.gravity.z()};
  j["tolerances"] = {{"contact", m.contact_tolerance_m}, {"step", m.step_m}};
  j["planning"] = {{"seed", m.planning.seed},
                   {"time_budget_s", m.planning.time_budget_s},
                   {"test_budget_s", m.planning.test_budget_s},
                   {"initial_k", m.planning.initial_k}};
  j["parts"] = nlohmann::ordered_json::array();
  for (const Part& p : m.parts) {
    nlohmann::ordered_json jp;
    jp["name"] = p.name;
    jp["mesh"] = p.mesh_file;
    const Eigen::Vector3d t = p.pose.translation();
    const Eigen::Quaterniond q(p.pose.rotation());
    jp["position"] = {t.x(), t.y(), t.z()};
    jp["quaternion_wxyz"] = {q.w(), q.x(), q.y(), q.z()};
    jp["in_product"] = p.in_product;
    if (!p.features.empty()) jp["features"] = p.features;
    if (!p.human_steps.empty()) {
      jp["human_steps"] = nlohmann::ordered_json::array();
      for (const HumanStep& s : p.human_steps)
        jp["human_steps"].push_back({{"verb", s.verb}, {"text", s.text}});
    }
    if (!p.symmetry.empty()) jp["symmetry"] = p.symmetry;
    if (!p.held.empty()) jp["held"] = p.held;
    j["parts"].push_back(jp);
  }
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) {
    *error = "cannot write manifest " + path;
    return false;
  }
  return true;
}

}  // namespace hybridcell::model
