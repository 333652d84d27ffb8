#include "hybridcell/safety/robot_model.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "hybridcell/safety/kv_text.hpp"

namespace hybridcell::safety {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::string joint_key(std::size_t i, const char* field) {
  return "joint." + std::to_string(i + 1) + "." + field;
}

bool parse_vec3(KvDocument& doc, const std::string& key, Eigen::Vector3d* out, std::string* e) {
  std::array<double, 3> v{};
  if (!doc.get_doubles(key, v, e)) return false;
  *out = Eigen::Vector3d(v[0], v[1], v[2]);
  return true;
}

bool parse_joint(KvDocument& doc, std::size_t i, JointModel* j, std::string* e) {
  if (!parse_vec3(doc, joint_key(i, "origin_m"), &j->origin, e)) return false;
  if (!parse_vec3(doc, joint_key(i, "axis"), &j->axis, e)) return false;
  std::array<double, 2> lim{};
  if (!doc.get_doubles(joint_key(i, "limits_deg"), lim, e)) return false;
  j->min_rad = lim[0] * kDeg;
  j->max_rad = lim[1] * kDeg;
  double v = 0, a = 0, d = 0;
  if (!doc.get_double(joint_key(i, "max_speed_deg_s"), 0, 1e5, &v, e) ||
      !doc.get_double(joint_key(i, "max_accel_deg_s2"), 0, 1e6, &a, e) ||
      !doc.get_double(joint_key(i, "max_decel_deg_s2"), 0, 1e6, &d, e)) {
    return false;
  }
  j->max_speed_rad_s = v * kDeg;
  j->max_accel_rad_s2 = a * kDeg;
  j->max_decel_rad_s2 = d * kDeg;
  return true;
}

bool parse_stop(KvDocument& doc, std::size_t cat, std::size_t n, StopData* s, std::string* e) {
  const std::string prefix = "stop" + std::to_string(cat) + ".";
  if (!doc.get_doubles(prefix + "time_s", std::span<double>(s->time_s.data(), n), e)) return false;
  if (!doc.get_doubles(prefix + "angle_deg", std::span<double>(s->angle_rad.data(), n), e)) {
    return false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (s->time_s[i] <= 0 || s->time_s[i] > 10 || s->angle_rad[i] < 0 || s->angle_rad[i] > 720) {
      *e = prefix + "time_s/angle_deg: joint " + std::to_string(i + 1) +
           " needs 0 < time <= 10 s and 0 <= angle <= 720 deg";
      return false;
    }
    s->angle_rad[i] *= kDeg;
  }
  return true;
}

}  // namespace

Eigen::Matrix3d rotation_from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

bool finalize_robot_model(RobotModel* m, std::string* error) {
  const std::size_t n = m->joint_count;
  if (n < 1 || n > kMaxRobotJoints) {
    *error = "joint_count must be 1.." + std::to_string(kMaxRobotJoints);
    return false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    JointModel& j = m->joints[i];
    const double norm = j.axis.norm();
    if (!(norm > 1e-9) || !j.origin.allFinite()) {
      *error = joint_key(i, "axis") + " must be a non-zero finite vector";
      return false;
    }
    j.axis /= norm;
    if (!(j.min_rad < j.max_rad)) {
      *error = joint_key(i, "limits_deg") + ": minimum must be below maximum";
      return false;
    }
    if (!(j.max_speed_rad_s > 0) || !(j.max_accel_rad_s2 > 0) || !(j.max_decel_rad_s2 > 0)) {
      *error = "joint." + std::to_string(i + 1) + ": max speed, accel and decel must be > 0";
      return false;
    }
  }
  for (std::size_t k = 0; k <= n; ++k) {
    if (!(m->link_radius_m[k] > 0) || m->link_radius_m[k] > 1.0) {
      *error = "link." + std::to_string(k) + ".radius_m must be in (0, 1] m";
      return false;
    }
  }
  if (!(m->reaction_time_s >= 0) || m->reaction_time_s > 1.0) {
    *error = "reaction_time_s must be in [0, 1] s";
    return false;
  }
  // Link k runs from chain point k to k+1; its length is joint k+1's origin offset (or the tool
  // offset for the last link), independent of the posture.
  m->reach_m = 0;
  for (std::size_t k = 0; k <= n; ++k) {
    m->link_length_m[k] = k < n ? m->joints[k].origin.norm() : m->tool_offset.norm();
    m->reach_m += m->link_length_m[k];
  }
  // Joint j sits at chain point j+1, so it moves capsules k >= j+1; a point of capsule k is at
  // most the chain length from point j+1 to point k+1 away from that joint's axis.
  for (std::size_t j = 0; j < kMaxRobotJoints; ++j) {
    for (std::size_t k = 0; k < kMaxCapsules; ++k) {
      double lever = 0;
      if (j < n && k <= n && k >= j + 1) {
        for (std::size_t l = j + 1; l <= k; ++l) lever += m->link_length_m[l];
      }
      m->lever_m[j][k] = lever;
    }
  }
  return true;
}

bool parse_robot_model(std::string_view text, RobotModel* out, std::string* error) {
  KvDocument doc;
  if (!doc.parse(text, error)) return false;
  RobotModel m;
  double count = 0;
  if (!doc.get_string("name", &m.name, error) ||
      !doc.get_double("joint_count", 1, kMaxRobotJoints, &count, error)) {
    return false;
  }
  if (count != std::floor(count)) {
    *error = "joint_count must be an integer";
    return false;
  }
  m.joint_count = static_cast<std::size_t>(count);
  std::array<double, 3> rpy{};
  if (!parse_vec3(doc, "base.position_m", &m.base_position, error) ||
      !doc.get_doubles("base.rpy_deg", rpy, error) ||
      !parse_vec3(doc, "tool.offset_m", &m.tool_offset, error) ||
      !doc.get_double("reaction_time_s", 0, 1, &m.reaction_time_s, error)) {
    return false;
  }
  m.base_rotation = rotation_from_rpy(rpy[0] * kDeg, rpy[1] * kDeg, rpy[2] * kDeg);
  for (std::size_t i = 0; i < m.joint_count; ++i) {
    if (!parse_joint(doc, i, &m.joints[i], error)) return false;
  }
  for (std::size_t k = 0; k <= m.joint_count; ++k) {
    const std::string key = "link." + std::to_string(k) + ".radius_m";
    if (!doc.get_double(key, 1e-3, 1.0, &m.link_radius_m[k], error)) return false;
  }
  for (std::size_t c = 0; c < kStopCategoryCount; ++c) {
    if (!parse_stop(doc, c, m.joint_count, &m.stop[c], error)) return false;
  }
  if (!doc.opt_string("stopping_data", &m.stopping_file, error)) return false;
  if (const std::string unused = doc.first_unused(); !unused.empty()) {
    *error = unused;
    return false;
  }
  if (!finalize_robot_model(&m, error)) return false;
  *out = std::move(m);
  return true;
}

bool load_robot_model(const std::string& path, RobotModel* out, std::string* error) {
  std::string text;
  if (!read_text_file(path, &text, error)) return false;
  RobotModel m;
  if (!parse_robot_model(text, &m, error)) {
    *error = path + ": " + *error;
    return false;
  }
  if (!m.stopping_file.empty()) {
    const std::size_t slash = path.find_last_of('/');
    const std::string file = m.stopping_file.front() == '/' || slash == std::string::npos
                                 ? m.stopping_file
                                 : path.substr(0, slash + 1) + m.stopping_file;
    if (!load_stopping_table(file, m.joint_count, &m.stopping, error)) return false;
  }
  *out = std::move(m);
  return true;
}

}  // namespace hybridcell::safety
