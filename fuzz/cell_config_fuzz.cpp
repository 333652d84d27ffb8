// libFuzzer target: the cell configuration (config/cell/*.json), which planner_host reads twice:
// parse_cell_config for the cell, then load_cell_layout for robot motion (robot_driver.cpp), after
// the other threads have started. Contract:
//   - parse_cell_config returns a configuration within its documented ranges, or throws
//     CellConfigError naming the file; any other exception escaping is a finding;
//   - load_cell_layout never throws and names the file when it refuses;
//   - what the first reader accepts, the second accepts too, with the same values: a file that
//     passed the start-up check must not stop the robot driver later.
// Each input is written to <tmp>/config/cell/fuzz.json, beside links to the repository's data,
// robots and tracking files, so the seeds' relative paths resolve and the checks behind the
// file-existence checks are reached.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "hybridcell/cell/cell_config.hpp"
#include "hybridcell/motion/cell_layout.hpp"
#include "hybridcell/safety/robot_io.hpp"
#include "input_file.hpp"

namespace fs = std::filesystem;
using namespace hybridcell;

namespace {

// Once per process: the folders and links the seeds' relative paths need, around the input.
void link_repository_files() {
  const fs::path root(hc_fuzz::scratch_dir()), src(HC_FUZZ_SOURCE_DIR);
  fs::create_directories(root / "config" / "cell");
  fs::create_directory_symlink(src / "data", root / "data");
  fs::create_directory_symlink(src / "planner_host", root / "planner_host");
  fs::create_directory_symlink(src / "config" / "robots", root / "config" / "robots");
  fs::create_symlink(src / "config" / "cell" / "jet_engine_sim_sensors.json",
                     root / "config" / "cell" / "jet_engine_sim_sensors.json");
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

bool same(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).cwiseAbs().maxCoeff() == 0.0; }

void check_point(const cell::ControlPointConfig& cp) {
  if (!finite(cp.region_min_m) || !finite(cp.region_max_m) || !finite(cp.anchor_m)) __builtin_trap();
  if ((cp.region_min_m.array() >= cp.region_max_m.array()).any()) __builtin_trap();
  if (cp.sensors.empty() || cp.sensors.size() > 4) __builtin_trap();
  for (const auto& s : cp.sensors) {
    if (!finite(s.position_m) || !finite(s.look_at_m) || (s.position_m - s.look_at_m).norm() < 0.1) __builtin_trap();
  }
  const auto& d = cp.decision;
  if (d.agree_scans < 1 || d.agree_scans > 5 || d.position_tolerance_m < d.agree_position_m) __builtin_trap();
}

void check_accepted(const cell::CellConfig& c) {
  if (c.home_q_rad.empty() || c.home_q_rad.size() > safety::kMaxRobotJoints) __builtin_trap();
  for (double q : c.home_q_rad) {
    if (!std::isfinite(q)) __builtin_trap();
  }
  if (!finite(c.robot_base_m) || !finite(c.table_center_m) || !finite(c.fixture_m)) __builtin_trap();
  if (!(c.table_size_m.array() > 0).all()) __builtin_trap();
  check_point(c.cp1);
  check_point(c.cp2);
  const auto& e = c.endpoints;
  for (const cell::Endpoint* p : {&e.safety_mcu, &e.host_bind, &e.motion, &e.scan, &e.skeleton_listen, &e.display_bind}) {
    if (p->port == 0 || p->host.empty()) __builtin_trap();
  }
  const auto& t = c.timings;
  if (t.scan_frames < 1 || t.scan_frames > 20 || !(t.scan_period_s > 0) || !(t.spheres_period_s > 0) ||
      !(t.robot_plan_period_s > 0) || !(t.controller_ramp_s > 0)) {
    __builtin_trap();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool linked = (link_repository_files(), true);
  (void)linked;
  const std::string path = hc_fuzz::write_input("config/cell/fuzz.json", data, size);
  const std::string text(reinterpret_cast<const char*>(data), size);

  bool accepted = false;
  cell::CellConfig c;
  try {
    c = cell::parse_cell_config(text, path);
    accepted = true;
  } catch (const cell::CellConfigError& e) {
    if (!starts_with(e.what(), path + ": ")) __builtin_trap();
  }
  if (accepted) check_accepted(c);

  motion::CellLayout l;
  std::string error;
  const bool laid_out = motion::load_cell_layout(path, &l, &error);
  if (!laid_out && !starts_with(error, path + ": ")) __builtin_trap();
  if (!accepted) return 0;
  if (!laid_out) {
    std::fprintf(stderr, "cell_config accepted, cell_layout refused: %s\n", error.c_str());
    __builtin_trap();
  }
  if (!same(l.base_position_m, c.robot_base_m) || !same(l.base_rpy_deg, c.robot_base_rpy_deg) ||
      !same(l.table_center_m, c.table_center_m) || !same(l.table_size_m, c.table_size_m) ||
      !same(l.fixture_pose.translation(), c.fixture_m) || !same(l.cp2_place_m, c.cp2.anchor_m) ||
      l.home_joint_count != c.home_q_rad.size()) {
    __builtin_trap();
  }
  for (std::size_t i = 0; i < l.home_joint_count; ++i) {
    if (l.home_q_rad[i] != c.home_q_rad[i]) __builtin_trap();
  }
  if (fs::path(l.manifest_path).lexically_normal() != fs::path(c.manifest_path).lexically_normal()) __builtin_trap();
  return 0;
}
