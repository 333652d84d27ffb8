#include "hybridcell/cell/cell_config.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hybridcell/safety/robot_io.hpp"

namespace hybridcell::cell {
namespace {

using nlohmann::json;

// Reads values under a key path and throws with "<origin>: <path>: <problem>".
class Reader {
 public:
  Reader(std::string origin, std::filesystem::path base) : origin_(std::move(origin)), base_(std::move(base)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw CellConfigError(origin_ + ": " + path + ": " + what);
  }
  const json& child(const json& obj, const std::string& path, const std::string& key) const {
    if (!obj.is_object()) fail(path, "must be an object");
    const auto it = obj.find(key);
    if (it == obj.end()) fail(join(path, key), "missing");
    return *it;
  }
  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  double number(const json& obj, const std::string& path, const std::string& key, double lo, double hi) const {
    const json& v = child(obj, path, key);
    if (!v.is_number()) fail(join(path, key), "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d) || d < lo || d > hi) {
      std::ostringstream s;
      s << "must be within [" << lo << ", " << hi << "], got " << d;
      fail(join(path, key), s.str());
    }
    return d;
  }
  double number_or(const json& obj, const std::string& path, const std::string& key, double dflt, double lo,
                   double hi) const {
    return obj.contains(key) ? number(obj, path, key, lo, hi) : dflt;
  }
  // A count: a whole number within [lo, hi] (2.5 scans is a typo, not 2).
  int whole_or(const json& obj, const std::string& path, const std::string& key, int dflt, int lo, int hi) const {
    if (!obj.contains(key)) return dflt;
    const double d = number(obj, path, key, lo, hi);
    if (d != std::floor(d)) fail(join(path, key), "must be a whole number");
    return static_cast<int>(d);
  }
  std::string string(const json& obj, const std::string& path, const std::string& key) const {
    const json& v = child(obj, path, key);
    if (!v.is_string() || v.get<std::string>().empty()) fail(join(path, key), "must be a non-empty string");
    return v.get<std::string>();
  }
  std::string string_or(const json& obj, const std::string& path, const std::string& key,
                        const std::string& dflt) const {
    return obj.contains(key) ? string(obj, path, key) : dflt;
  }
  Eigen::Vector3d vec3(const json& obj, const std::string& path, const std::string& key, double lo = -100,
                       double hi = 100) const {
    const json& v = child(obj, path, key);
    const std::string p = join(path, key);
    if (!v.is_array() || v.size() != 3) fail(p, "must be an array of 3 numbers");
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      const json& e = v[static_cast<std::size_t>(i)];
      if (!e.is_number() || !std::isfinite(e.get<double>()) || e.get<double>() < lo || e.get<double>() > hi) {
        fail(p + "[" + std::to_string(i) + "]", "must be a finite number within [" + std::to_string(lo) + ", " +
                                                     std::to_string(hi) + "]");
      }
      out[i] = e.get<double>();
    }
    return out;
  }
  // A file path: resolved against the config's directory; must exist unless `may_be_absent`.
  std::string file(const json& obj, const std::string& path, const std::string& key, bool may_be_absent) const {
    const std::string s = string(obj, path, key);
    std::filesystem::path p(s);
    if (p.is_relative()) p = base_ / p;
    p = p.lexically_normal();
    if (!may_be_absent && !std::filesystem::is_regular_file(p)) fail(join(path, key), "no such file: " + p.string());
    return p.string();
  }
  Endpoint endpoint(const json& obj, const std::string& path, const std::string& key) const {
    const std::string s = string(obj, path, key);
    Endpoint e;
    if (!parse_endpoint(s, &e)) fail(join(path, key), "must be HOST:PORT with a port in 1..65535, got \"" + s + "\"");
    return e;
  }

 private:
  std::string origin_;
  std::filesystem::path base_;
};

ControlPointConfig control_point(const Reader& r, const json& cp, const std::string& path) {
  ControlPointConfig c;
  c.name = r.string(cp, path, "name");
  c.role = r.string(cp, path, "role");
  c.region_min_m = r.vec3(cp, path, "region_min_m");
  c.region_max_m = r.vec3(cp, path, "region_max_m");
  if ((c.region_min_m.array() >= c.region_max_m.array()).any()) {
    r.fail(path + ".region_min_m", "must be below region_max_m in x, y and z");
  }
  c.anchor_m = r.vec3(cp, path, c.role == "bin" ? "bin_top_m" : "place_m");
  const bool many = cp.contains("sensors");
  if (many == cp.contains("sensor")) r.fail(path + ".sensor", "give exactly one of \"sensor\" and \"sensors\"");
  const json& list = many ? cp["sensors"] : json::array({r.child(cp, path, "sensor")});
  if (!list.is_array() || list.empty() || list.size() > 4) r.fail(path + ".sensors", "must be an array of 1..4 sensors");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& s = list[i];
    const std::string sp = path + (many ? ".sensors[" + std::to_string(i) + "]" : std::string(".sensor"));
    if (!s.is_object()) r.fail(sp, "must be an object");
    DepthSensorConfig d;
    d.position_m = r.vec3(s, sp, "position_m");
    d.look_at_m = r.vec3(s, sp, "look_at_m");
    if ((d.position_m - d.look_at_m).norm() < 0.1) r.fail(sp, "position_m and look_at_m coincide");
    d.source = r.string_or(s, sp, "source", "scan_server");
    if (d.source != "scan_server" && d.source != "openni2") {
      r.fail(sp + ".source", "must be \"scan_server\" or \"openni2\", got \"" + d.source + "\"");
    }
    if (d.source == "openni2") d.device = r.string_or(s, sp, "device", "");
    c.sensors.push_back(d);
  }
  if (cp.contains("decision")) {
    const json& d = cp["decision"];
    const std::string dp = path + ".decision";
    if (!d.is_object()) r.fail(dp, "must be an object");
    ControlPointDecisionConfig& m = c.decision;
    m.agree_scans = r.whole_or(d, dp, "agree_scans", m.agree_scans, 1, 5);
    m.human_clearance_m = r.number_or(d, dp, "human_clearance_m", m.human_clearance_m, 0, 2);
    m.point_match_m = r.number_or(d, dp, "point_match_m", m.point_match_m, 0.001, 0.1);
    m.cover_fraction = r.number_or(d, dp, "cover_fraction", m.cover_fraction, 0.05, 1);
    m.position_tolerance_m = r.number_or(d, dp, "position_tolerance_m", m.position_tolerance_m, 0.005, 0.2);
    m.orientation_tolerance_deg = r.number_or(d, dp, "orientation_tolerance_deg", m.orientation_tolerance_deg, 0.5, 90);
    m.agree_position_m = r.number_or(d, dp, "agree_position_m", m.agree_position_m, 0.001, 0.2);
    m.agree_orientation_deg = r.number_or(d, dp, "agree_orientation_deg", m.agree_orientation_deg, 0.5, 90);
    if (m.position_tolerance_m < m.agree_position_m) {
      r.fail(dp + ".position_tolerance_m", "must be at least agree_position_m (a move the scans cannot resolve would be asked for)");
    }
  }
  return c;
}

}  // namespace

bool parse_endpoint(const std::string& s, Endpoint* out) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= s.size()) return false;
  long port = 0;
  for (std::size_t i = colon + 1; i < s.size(); ++i) {
    if (s[i] < '0' || s[i] > '9' || port > 65535) return false;
    port = port * 10 + (s[i] - '0');
  }
  if (port < 1 || port > 65535) return false;
  out->host = s.substr(0, colon);
  out->port = static_cast<std::uint16_t>(port);
  return true;
}

CellConfig parse_cell_config(const std::string& text, const std::string& origin) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number beyond a double
    throw CellConfigError(origin + ": not valid JSON: " + e.what());
  }
  const Reader r(origin, std::filesystem::absolute(origin).parent_path());
  if (!j.is_object()) r.fail("(top level)", "must be an object");
  if (r.string(j, "", "format") != "hybridcell-cell/1") r.fail("format", "must be \"hybridcell-cell/1\"");
  CellConfig c;
  c.file = origin;
  c.name = r.string(j, "", "name");
  c.manifest_path = r.file(j, "", "manifest", false);
  const json& robot = r.child(j, "", "robot");
  c.robot_file = r.file(robot, "robot", "file", false);
  c.robot_base_m = r.vec3(robot, "robot", "base_position_m");
  c.robot_base_rpy_deg = r.vec3(robot, "robot", "base_rpy_deg", -360, 360);
  c.robot_kind = r.string_or(robot, "robot", "controller", "kuka_sim");
  const std::string payload = r.string_or(robot, "robot", "declare_payload", "off");
  if (payload != "on" && payload != "off") {
    throw CellConfigError(origin + ": robot.declare_payload must be \"on\" or \"off\", got \"" + payload + "\"");
  }
  c.declare_payload = payload == "on";
  const std::string avoid = r.string_or(robot, "robot", "avoid_people", "on");
  if (avoid != "on" && avoid != "off") {
    throw CellConfigError(origin + ": robot.avoid_people must be \"on\" or \"off\", got \"" +
                          avoid + "\"");
  }
  c.avoid_people = avoid == "on";
  if (c.robot_kind != "kuka_sim" && c.robot_kind != "kuka_krc4") {
    r.fail("robot.controller", "must be \"kuka_sim\" or \"kuka_krc4\", got \"" + c.robot_kind + "\"");
  }
  const json& home = r.child(robot, "robot", "home_q_rad");
  // The robot driver's layout reader (motion::load_cell_layout) holds at most kMaxRobotJoints.
  if (!home.is_array() || home.empty() || home.size() > safety::kMaxRobotJoints) {
    r.fail("robot.home_q_rad", "must be an array of 1.." + std::to_string(safety::kMaxRobotJoints) + " angles");
  }
  for (std::size_t i = 0; i < home.size(); ++i) {
    if (!home[i].is_number() || !std::isfinite(home[i].get<double>()) || std::abs(home[i].get<double>()) > 7) {
      r.fail("robot.home_q_rad[" + std::to_string(i) + "]", "must be an angle in rad within [-7, 7]");
    }
    c.home_q_rad.push_back(home[i].get<double>());
  }
  const json& table = r.child(j, "", "table");
  c.table_center_m = r.vec3(table, "table", "center_m");
  c.table_size_m = r.vec3(table, "table", "size_m", 0.05, 10);
  const json& fixture = r.child(j, "", "fixture");
  c.fixture_m = r.vec3(fixture, "fixture", "position_m");
  c.fixture_yaw_deg = r.number(fixture, "fixture", "yaw_deg", -360, 360);

  const json& cps = r.child(j, "", "control_points");
  if (!cps.is_array() || cps.size() != 2) r.fail("control_points", "must list exactly two control points (cp1, cp2)");
  bool have1 = false, have2 = false;
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string path = "control_points[" + std::to_string(i) + "]";
    ControlPointConfig cp = control_point(r, cps[i], path);
    if (cp.name == "cp1" && cp.role == "bin") {
      c.cp1 = cp;
      have1 = true;
    } else if (cp.name == "cp2" && cp.role == "robot_intake") {
      c.cp2 = cp;
      have2 = true;
    } else {
      r.fail(path, "must be {\"name\": \"cp1\", \"role\": \"bin\"} or {\"name\": \"cp2\", \"role\": \"robot_intake\"}");
    }
  }
  if (!have1 || !have2) r.fail("control_points", "needs one cp1 (bin) and one cp2 (robot_intake)");
  const Eigen::Vector3d tmin = c.table_center_m - c.table_size_m / 2, tmax = c.table_center_m + c.table_size_m / 2;
  const Eigen::Vector3d& place = c.cp2.anchor_m;
  if (place.x() < tmin.x() || place.x() > tmax.x() || place.y() < tmin.y() || place.y() > tmax.y() ||
      std::abs(place.z() - tmax.z()) > 0.02) {
    r.fail("control_points[cp2].place_m", "must lie on the robot's table top (table.center_m +- size_m / 2)");
  }
  const Eigen::Vector3d& f = c.fixture_m;
  if (f.x() < tmin.x() || f.x() > tmax.x() || f.y() < tmin.y() || f.y() > tmax.y()) {
    r.fail("fixture.position_m", "must lie on the robot's table");
  }

  c.skeleton_sensors_path = r.file(j, "", "skeleton_sensors", false);
  c.tracking_path = r.file(j, "", "tracking", false);
  const json& ep = r.child(j, "", "endpoints");
  c.endpoints.safety_mcu = r.endpoint(ep, "endpoints", "safety_mcu");
  c.endpoints.host_bind = r.endpoint(ep, "endpoints", "host_bind");
  c.endpoints.motion = r.endpoint(ep, "endpoints", "motion");
  c.endpoints.scan = r.endpoint(ep, "endpoints", "scan");
  c.endpoints.skeleton_listen = r.endpoint(ep, "endpoints", "skeleton_listen");
  c.endpoints.display_bind = r.endpoint(ep, "endpoints", "display_bind");
  c.endpoints.key_file = r.file(ep, "endpoints", "key_file", true);

  if (j.contains("timings")) {
    const json& t = j["timings"];
    if (!t.is_object()) r.fail("timings", "must be an object");
    CellTimings& m = c.timings;
    m.scan_period_s = r.number_or(t, "timings", "scan_period_s", m.scan_period_s, 0.05, 30);
    m.scan_frames = r.whole_or(t, "timings", "scan_frames", m.scan_frames, 1, 20);
    m.human_step_confirm_s = r.number_or(t, "timings", "human_step_confirm_s", m.human_step_confirm_s, 0, 600);
    m.robot_plan_period_s = r.number_or(t, "timings", "robot_plan_period_s", m.robot_plan_period_s, 0.01, 0.2);
    m.controller_ramp_s = r.number_or(t, "timings", "controller_ramp_s", m.controller_ramp_s, 0.01, 5);
    m.spheres_period_s = r.number_or(t, "timings", "spheres_period_s", m.spheres_period_s, 0.005, 0.05);
  }
  if (j.contains("confirm_button")) {
    const json& b = j["confirm_button"];
    if (!b.is_object()) r.fail("confirm_button", "must be an object");
    ConfirmButtonSettings& m = c.confirm_button;
    m.enabled = true;
    m.modbus = r.endpoint(b, "confirm_button", "modbus");
    m.unit_id = r.whole_or(b, "confirm_button", "unit_id", m.unit_id, 1, 247);
    m.discrete_input =
        r.whole_or(b, "confirm_button", "discrete_input", m.discrete_input, 0, 65535);
    m.poll_period_s =
        r.number_or(b, "confirm_button", "poll_period_s", m.poll_period_s, 0.005, 0.1);
  }
  return c;
}

CellConfig load_cell_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CellConfigError(path + ": cannot open the cell configuration");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_cell_config(s.str(), path);
}

}  // namespace hybridcell::cell
