#include "hybridcell/tracking/calibration.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace hybridcell::tracking {
namespace {

using nlohmann::json;

std::array<double, 4> read_numbers(const json& s, const char* key, std::size_t n,
                                   const std::string& where) {
  const auto it = s.find(key);
  if (it == s.end() || !it->is_array() || it->size() != n) {
    throw CalibrationError(where + ": \"" + key + "\" must be an array of " + std::to_string(n) +
                           " numbers");
  }
  std::array<double, 4> v{};
  for (std::size_t i = 0; i < n; ++i) {
    if (!(*it)[i].is_number()) throw CalibrationError(where + ": \"" + key + "\" has a non-number");
    v[i] = (*it)[i].get<double>();
    if (!std::isfinite(v[i])) throw CalibrationError(where + ": \"" + key + "\" not finite");
  }
  return v;
}

}  // namespace

const SensorPose* Calibration::find(std::uint16_t sensor_id) const {
  for (const SensorPose& s : sensors) {
    if (s.sensor_id == sensor_id) return &s;
  }
  return nullptr;
}

Calibration parse_calibration(const std::string& text, const std::string& source) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw CalibrationError(source + ": not valid JSON");
  if (!j.is_object() || !j.contains("sensors") || !j["sensors"].is_array()) {
    throw CalibrationError(source + ": expected an object with an array \"sensors\"");
  }
  Calibration c;
  for (std::size_t i = 0; i < j["sensors"].size(); ++i) {
    const json& s = j["sensors"][i];
    std::string where = source + ": sensors[" + std::to_string(i) + "]";
    if (!s.is_object()) throw CalibrationError(where + ": not an object");
    if (!s.contains("id") || !s["id"].is_number_unsigned() || s["id"].get<std::uint64_t>() > 65535) {
      throw CalibrationError(where + ": \"id\" must be an integer 0..65535");
    }
    SensorPose pose;
    pose.sensor_id = static_cast<std::uint16_t>(s["id"].get<std::uint64_t>());
    where += " (id " + std::to_string(pose.sensor_id) + ")";
    if (c.find(pose.sensor_id) != nullptr) throw CalibrationError(where + ": duplicate id");
    if (s.contains("name") && !s["name"].is_string()) throw CalibrationError(where + ": \"name\" must be a string");
    pose.name = s.value("name", std::string("sensor") + std::to_string(pose.sensor_id));
    const auto p = read_numbers(s, "position_m", 3, where);
    const auto q = read_numbers(s, "quaternion_wxyz", 4, where);
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    // A hand-edited quaternion a little off unit length is normalised; far off is an error.
    if (std::abs(norm - 1.0) > 0.01) {
      throw CalibrationError(where + ": \"quaternion_wxyz\" is not unit length (norm " +
                             std::to_string(norm) + ")");
    }
    if (std::abs(p[0]) > 50 || std::abs(p[1]) > 50 || std::abs(p[2]) > 50) {
      throw CalibrationError(where + ": \"position_m\" farther than 50 m from the cell origin");
    }
    if (s.contains("error_mm")) {
      const json& e = s["error_mm"];
      if (!e.is_number() || !(e.get<double>() >= 0 && e.get<double>() <= 1000)) {
        throw CalibrationError(where + ": \"error_mm\" must be a number of mm in 0..1000");
      }
      pose.error_m = e.get<double>() * 1e-3;
    }
    const Eigen::Quaterniond quat(q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm);
    pose.cell_from_sensor = Eigen::Isometry3d::Identity();
    pose.cell_from_sensor.linear() = quat.toRotationMatrix();
    pose.cell_from_sensor.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
    c.sensors.push_back(pose);
  }
  if (c.sensors.empty()) throw CalibrationError(source + ": no sensors");
  return c;
}

Calibration load_calibration(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CalibrationError("cannot open calibration file " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_calibration(ss.str(), path);
}

std::string calibration_to_json(const Calibration& calibration) {
  json sensors = json::array();
  for (const SensorPose& s : calibration.sensors) {
    const Eigen::Quaterniond q(s.cell_from_sensor.linear());
    const Eigen::Vector3d t = s.cell_from_sensor.translation();
    json entry = {{"id", s.sensor_id},
                  {"name", s.name},
                  {"position_m", {t.x(), t.y(), t.z()}},
                  {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
    if (s.error_m > 0) entry["error_mm"] = s.error_m * 1e3;
    sensors.push_back(entry);
  }
  return json{{"sensors", sensors}}.dump(2);
}

SensorPose sensor_looking_at(std::uint16_t id, const Eigen::Vector3d& position,
                             const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - position).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(z.dot(up)) > 0.99) up = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d x = up.cross(z).normalized();  // sensor's left
  const Eigen::Vector3d y = z.cross(x);
  SensorPose pose;
  pose.sensor_id = id;
  pose.name = "sensor" + std::to_string(id);
  pose.cell_from_sensor.linear().col(0) = x;
  pose.cell_from_sensor.linear().col(1) = y;
  pose.cell_from_sensor.linear().col(2) = z;
  pose.cell_from_sensor.translation() = position;
  return pose;
}

}  // namespace hybridcell::tracking
