#include "hybridcell/world/world_config.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

namespace hybridcell::world {
namespace {

using nlohmann::json;

struct Reader {
  std::string file;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw WorldConfigError(file + ": " + key + ": " + what);
  }
  const json& at(const json& j, const std::string& key, const std::string& path) const {
    if (!j.is_object() || !j.contains(key)) fail(path + key, "missing");
    return j.at(key);
  }
  Eigen::Vector3d vec3(const json& j, const std::string& key, const std::string& path) const {
    const json& v = at(j, key, path);
    if (!v.is_array() || v.size() != 3) fail(path + key, "must be an array of 3 numbers");
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      if (!v[static_cast<std::size_t>(i)].is_number()) fail(path + key, "must be an array of 3 numbers");
      out[i] = v[static_cast<std::size_t>(i)].get<double>();
      if (!std::isfinite(out[i]) || std::abs(out[i]) > 100) fail(path + key, "value out of range (|v| <= 100 m)");
    }
    return out;
  }
  std::string text(const json& j, const std::string& key, const std::string& path) const {
    const json& v = at(j, key, path);
    if (!v.is_string() || v.get<std::string>().empty()) fail(path + key, "must be a non-empty string");
    return v.get<std::string>();
  }
  double number(const json& j, const std::string& key, const std::string& path) const {
    const json& v = at(j, key, path);
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(path + key, "must be a number");
    return v.get<double>();
  }
};

json parse_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw WorldConfigError(path + ": cannot open");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw WorldConfigError(path + ": not valid JSON: " + e.what());
  }
}

ControlPointConfig control_point(const Reader& r, const json& cp, const std::string& path, const char* surface_key) {
  ControlPointConfig c;
  c.name = r.text(cp, "name", path);
  c.region_min_m = r.vec3(cp, "region_min_m", path);
  c.region_max_m = r.vec3(cp, "region_max_m", path);
  if (!(c.region_min_m.array() < c.region_max_m.array()).all()) r.fail(path + "region_max_m", "must exceed region_min_m");
  c.surface_m = r.vec3(cp, surface_key, path);
  const bool many = cp.is_object() && cp.contains("sensors");
  if (many == (cp.is_object() && cp.contains("sensor"))) r.fail(path + "sensor", "give exactly one of \"sensor\" and \"sensors\"");
  const json& list = many ? r.at(cp, "sensors", path) : json::array({r.at(cp, "sensor", path)});
  if (!list.is_array() || list.empty() || list.size() > 4) r.fail(path + "sensors", "must be an array of 1..4 sensors");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string sp = path + (many ? "sensors[" + std::to_string(i) + "]." : std::string("sensor."));
    DepthSensorPose d;
    d.position_m = r.vec3(list[i], "position_m", sp);
    d.look_at_m = r.vec3(list[i], "look_at_m", sp);
    if ((d.look_at_m - d.position_m).norm() < 0.1) r.fail(sp + "look_at_m", "too close to position_m");
    // look_at() takes +z as the image's up: a view straight along it has no image axes.
    if ((d.look_at_m - d.position_m).normalized().head<2>().norm() < 0.02) r.fail(sp + "look_at_m", "straight below or above position_m (tilt it by at least 1 deg)");
    c.sensors.push_back(d);
  }
  return c;
}

}  // namespace

Eigen::Vector3d ControlPointConfig::sensors_centre() const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const DepthSensorPose& s : sensors) sum += s.position_m;
  return sensors.empty() ? sum : sum / static_cast<double>(sensors.size());
}

namespace {

std::vector<SkeletonSensorPose> skeleton_sensors(const std::string& path) {
  const Reader r{path};
  const json j = parse_file(path);
  const json& list = r.at(j, "sensors", "");
  if (!list.is_array() || list.empty() || list.size() > 16) r.fail("sensors", "must be an array of 1..16 sensors");
  std::vector<SkeletonSensorPose> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string p = "sensors[" + std::to_string(i) + "].";
    SkeletonSensorPose s;
    const double id = r.number(list[i], "id", p);
    if (id < 1 || id > 65535 || id != std::floor(id)) r.fail(p + "id", "must be an integer 1..65535");
    s.id = static_cast<int>(id);
    const json& q = r.at(list[i], "quaternion_wxyz", p);
    if (!q.is_array() || q.size() != 4 || !q[0].is_number() || !q[1].is_number() || !q[2].is_number() || !q[3].is_number()) {
      r.fail(p + "quaternion_wxyz", "must be an array of 4 numbers");
    }
    Eigen::Quaterniond quat(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>());
    if (!(std::abs(quat.norm() - 1) < 1e-3)) r.fail(p + "quaternion_wxyz", "must be a unit quaternion");
    s.cell_from_sensor.linear() = quat.normalized().toRotationMatrix();
    s.cell_from_sensor.translation() = r.vec3(list[i], "position_m", p);
    out.push_back(s);
  }
  return out;
}

}  // namespace

WorldConfig load_world_config(const std::string& path) {
  const Reader r{path};
  const json j = parse_file(path);
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  const auto resolve = [&](const std::string& p) {
    return std::filesystem::path(p).is_absolute() ? p : (dir / p).lexically_normal().string();
  };
  WorldConfig c;
  c.manifest_path = resolve(r.text(j, "manifest", ""));
  const json& table = r.at(j, "table", "");
  c.table_center_m = r.vec3(table, "center_m", "table.");
  c.table_size_m = r.vec3(table, "size_m", "table.");
  if (!(c.table_size_m.array() > 0).all()) r.fail("table.size_m", "must be positive");
  const json& fixture = r.at(j, "fixture", "");
  c.fixture_m = r.vec3(fixture, "position_m", "fixture.");
  c.fixture_yaw_rad = r.number(fixture, "yaw_deg", "fixture.") * M_PI / 180.0;
  c.robot_base_m = r.vec3(r.at(j, "robot", ""), "base_position_m", "robot.");
  const json& cps = r.at(j, "control_points", "");
  if (!cps.is_array()) r.fail("control_points", "must be an array");
  bool have1 = false, have2 = false;
  for (std::size_t i = 0; i < cps.size(); ++i) {
    const std::string p = "control_points[" + std::to_string(i) + "].";
    const std::string name = r.text(cps[i], "name", p);
    if (name == "cp1") {
      c.cp1 = control_point(r, cps[i], p, "bin_top_m");
      have1 = true;
    } else if (name == "cp2") {
      c.cp2 = control_point(r, cps[i], p, "place_m");
      have2 = true;
    }
  }
  if (!have1 || !have2) r.fail("control_points", "needs entries named cp1 and cp2");
  c.skeleton_sensors = skeleton_sensors(resolve(r.text(j, "skeleton_sensors", "")));
  return c;
}

}  // namespace hybridcell::world
