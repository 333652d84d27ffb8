#include "config_check.hpp"

#include <filesystem>
#include <functional>

#include "hybridcell/planning/manifest.hpp"
#include "hybridcell/protocol/key_file.hpp"
#include "hybridcell/safety/robot_model.hpp"
#include "hybridcell/tracking/calibration.hpp"
#include "hybridcell/tracking/tracking_config.hpp"

namespace hybridcell::cell {
namespace {

// Runs one loader; its exception (the loaders throw naming file and key) becomes `field: what`.
bool load(const char* field, const std::string& path, const std::function<void()>& loader,
          std::string* report, std::string* error) {
  try {
    loader();
  } catch (const std::exception& e) {
    *error = std::string(field) + ": " + e.what();
    return false;
  }
  *report += std::string("  ") + field + " = " + path + " (ok)\n";
  return true;
}

}  // namespace

std::string check_host_config(const CellConfig& c, const HostOptions& o, std::string* report) {
  std::string e;
  const auto robot = [&] {
    safety::RobotModel m;
    std::string why;
    if (!safety::load_robot_model(c.robot_file, &m, &why)) throw std::runtime_error(why);
  };
  if (!load(
          "manifest", c.manifest_path, [&] { (void)planning::load_manifest(c.manifest_path); },
          report, &e) ||
      !load("robot.file", c.robot_file, robot, report, &e) ||
      !load(
          "tracking", c.tracking_path,
          [&] { (void)tracking::load_tracker_config(c.tracking_path); }, report, &e) ||
      !load(
          "skeleton_sensors", c.skeleton_sensors_path,
          [&] { (void)tracking::load_calibration(c.skeleton_sensors_path); }, report, &e)) {
    return e;
  }
  if (!c.endpoints.key_file.empty()) {
    protocol::Key key;
    if (!protocol::load_key_file(c.endpoints.key_file, &key, &e)) return "key_file: " + e;
    *report += "  key_file = " + c.endpoints.key_file + " (ok)\n";
  }
  const std::string web = o.web_root.empty() ? std::string(HC_DISPLAY_WEB_ROOT) : o.web_root;
  if (!std::filesystem::is_regular_file(web + "/index.html")) {
    return "web_root: no index.html in '" + web + "' (--web-root)";
  }
  *report += "  web_root = " + web + " (ok)\n";
  return "";
}

}  // namespace hybridcell::cell
