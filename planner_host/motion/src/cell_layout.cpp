#include "hybridcell/motion/cell_layout.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace hybridcell::motion {

namespace {

using nlohmann::json;

// Errors carry the key path so a user finds the line to fix.
struct Reader {
  std::string file;
  std::string error;

  bool fail(const std::string& key, const std::string& what) {
    if (error.empty()) error = file + ": " + key + ": " + what;
    return false;
  }
  const json* find(const json& root, const std::string& path) {
    const json* j = &root;
    std::stringstream ss(path);
    std::string part;
    while (std::getline(ss, part, '.')) {
      if (!j->is_object() || !j->contains(part)) {
        fail(path, "missing");
        return nullptr;
      }
      j = &(*j)[part];
    }
    return j;
  }
  bool numbers(const json& root, const std::string& path, std::size_t n, double* out) {
    const json* j = find(root, path);
    if (j == nullptr) return false;
    if (!j->is_array() || j->size() != n) {
      return fail(path, "expected " + std::to_string(n) + " numbers");
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!(*j)[i].is_number()) return fail(path, "expected " + std::to_string(n) + " numbers");
      out[i] = (*j)[i].get<double>();
      if (!std::isfinite(out[i])) return fail(path, "not finite");
    }
    return true;
  }
  bool vec3(const json& root, const std::string& path, Eigen::Vector3d* v) {
    return numbers(root, path, 3, v->data());
  }
  bool text(const json& root, const std::string& path, std::string* out) {
    const json* j = find(root, path);
    if (j == nullptr) return false;
    if (!j->is_string() || j->get<std::string>().empty()) return fail(path, "expected a file name");
    *out = j->get<std::string>();
    return true;
  }
};

}  // namespace

bool load_cell_layout(const std::string& path, CellLayout* out, std::string* error) {
  Reader r{path, {}};
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  const json root = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded() || !root.is_object()) {
    *error = path + ": not valid JSON (or not an object)";
    return false;
  }
  CellLayout l;
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  bool ok = r.text(root, "manifest", &l.manifest_path) &&
            r.text(root, "robot.file", &l.robot_path) &&
            r.vec3(root, "robot.base_position_m", &l.base_position_m) &&
            r.vec3(root, "robot.base_rpy_deg", &l.base_rpy_deg) &&
            r.vec3(root, "table.center_m", &l.table_center_m) &&
            r.vec3(root, "table.size_m", &l.table_size_m);
  Eigen::Vector3d fixture = Eigen::Vector3d::Zero();
  double yaw_deg = 0;
  ok = ok && r.vec3(root, "fixture.position_m", &fixture);
  if (ok) {
    const json* jy = r.find(root, "fixture.yaw_deg");
    if (jy == nullptr || !jy->is_number() || !std::isfinite(jy->get<double>())) {
      r.error.clear();
      ok = r.fail("fixture.yaw_deg", "expected a number of degrees");
    } else {
      yaw_deg = jy->get<double>();
    }
  }
  if (ok) {
    for (int i = 0; i < 3; ++i) {
      if (!(l.table_size_m[i] > 0)) ok = r.fail("table.size_m", "sizes must be > 0");
    }
  }
  if (ok) {
    const json* jq = r.find(root, "robot.home_q_rad");
    if (jq == nullptr || !jq->is_array() || jq->empty() || jq->size() > safety::kMaxRobotJoints) {
      r.error.clear();
      ok = r.fail("robot.home_q_rad",
                  "expected 1.." + std::to_string(safety::kMaxRobotJoints) + " numbers");
    } else {
      l.home_joint_count = jq->size();
      ok = r.numbers(root, "robot.home_q_rad", l.home_joint_count, l.home_q_rad.data());
    }
  }
  if (ok) {
    const json* cps = r.find(root, "control_points");
    bool found = false;
    if (cps != nullptr && cps->is_array()) {
      for (std::size_t i = 0; i < cps->size() && ok; ++i) {
        const json& cp = (*cps)[i];
        if (!cp.is_object() || !cp.contains("name") || cp["name"] != "cp2") continue;
        found = true;
        ok = r.numbers(cp, "place_m", 3, l.cp2_place_m.data());
        if (!ok)
          r.error =
              path + ": control_points[" + std::to_string(i) + "].place_m: " + "expected 3 numbers";
      }
    }
    if (ok && !found) ok = r.fail("control_points", "no entry named \"cp2\" with place_m");
  }
  if (!ok) {
    *error = r.error;
    return false;
  }
  l.manifest_path = (dir / l.manifest_path).lexically_normal().string();
  l.robot_path = (dir / l.robot_path).lexically_normal().string();
  l.fixture_pose = Eigen::Isometry3d::Identity();
  l.fixture_pose.translate(fixture);
  l.fixture_pose.rotate(Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  *out = l;
  return true;
}

void apply_base(const CellLayout& layout, safety::RobotModel* robot) {
  const Eigen::Vector3d rpy = layout.base_rpy_deg * (M_PI / 180.0);
  robot->base_position = layout.base_position_m;
  robot->base_rotation = safety::rotation_from_rpy(rpy.x(), rpy.y(), rpy.z());
}

}  // namespace hybridcell::motion
