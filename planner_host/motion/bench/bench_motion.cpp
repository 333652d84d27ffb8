// bench_motion [--json] [--cell PATH] [--repeats N] [--base-z M]
// Plans the robot's transfer (CP2 -> assembled place -> home) for every part the robot places in
// the jet engine (manifest order, base first, so each part sees the parts before it assembled),
// with RRTConnect and with BiTRRT in the same run, `repeats` seeds each. Prints one line per
// planner and part and, with --json, one JSON object last. --base-z overrides the robot base
// height of the cell config (a what-if for a pedestal; the default is the config's value).
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "hybridcell/motion/cell_layout.hpp"
#include "hybridcell/motion/cell_scene.hpp"
#include "hybridcell/motion/motion_planner.hpp"
#include "hybridcell/planning/manifest.hpp"

using namespace hybridcell;
using Clock = std::chrono::steady_clock;

namespace {

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Stats {
  std::vector<double> plan_s, cpu_s, duration_s;
  int failures = 0;
  std::string first_error;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double maximum(const std::vector<double>& v) {
  return v.empty() ? 0 : *std::max_element(v.begin(), v.end());
}

const char* planner_name(motion::PlannerKind k) {
  switch (k) {
    case motion::PlannerKind::kRRTConnect:
      return "RRTConnect";
    case motion::PlannerKind::kBiTRRT:
      return "BiTRRT";
    case motion::PlannerKind::kPRMstar:
      return "PRMstar";
  }
  return "?";
}

// The part standing upright on the table at `p` (its lowest vertex on the table top).
Eigen::Isometry3d resting_at(const Eigen::Vector3d& p, const planning::PartSpec& part) {
  double bottom = 1e300;
  for (const Eigen::Vector3d& v : part.mesh.vertices) bottom = std::min(bottom, v.z());
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = p - bottom * Eigen::Vector3d::UnitZ();
  return pose;
}

}  // namespace

int main(int argc, char** argv) {
  std::string cell = HC_DEFAULT_CELL;
  bool json_out = false;
  int repeats = 5;
  double base_z = NAN;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json")
      json_out = true;
    else if (a == "--cell" && i + 1 < argc)
      cell = argv[++i];
    else if (a == "--repeats" && i + 1 < argc)
      repeats = std::max(1, std::atoi(argv[++i]));
    else if (a == "--base-z" && i + 1 < argc)
      base_z = std::atof(argv[++i]);
    else {
      std::cerr << "usage: bench_motion [--json] [--cell PATH] [--repeats N] [--base-z M]\n";
      return 2;
    }
  }
  std::string err;
  motion::CellLayout layout;
  if (!motion::load_cell_layout(cell, &layout, &err)) {
    std::cerr << "bench_motion: " << err << "\n";
    return 1;
  }
  if (std::isfinite(base_z)) layout.base_position_m.z() = base_z;
  safety::RobotModel robot;
  if (!safety::load_robot_model(layout.robot_path, &robot, &err)) {
    std::cerr << "bench_motion: " << err << "\n";
    return 1;
  }
  motion::apply_base(layout, &robot);
  planning::Manifest manifest;
  try {
    manifest = planning::load_manifest(layout.manifest_path);
  } catch (const std::exception& e) {
    std::cerr << "bench_motion: " << e.what() << "\n";
    return 1;
  }
  auto scene = motion::CellScene::create(layout, manifest, robot, {}, &err);
  if (!scene) {
    std::cerr << "bench_motion: " << err << "\n";
    return 1;
  }
  std::vector<std::string> order;
  for (const planning::PartSpec& p : manifest.parts) {
    if (p.in_product) order.push_back(p.name);
  }
  const std::string base = manifest.base.empty() ? order.front() : manifest.base;
  std::erase(order, base);

  nlohmann::ordered_json report;
  report["cell"] = cell;
  report["base_z_m"] = layout.base_position_m.z();
  report["repeats"] = repeats;
  const time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof(date), "%Y-%m-%d", std::gmtime(&now));
  report["date"] = date;
  for (motion::PlannerKind kind :
       {motion::PlannerKind::kRRTConnect, motion::PlannerKind::kBiTRRT}) {
    nlohmann::ordered_json rows = nlohmann::json::array();
    std::vector<double> all_plan, all_cpu;
    int all_fail = 0;
    for (std::size_t i = 0; i < order.size(); ++i) {
      std::vector<std::string> assembled{base};
      assembled.insert(assembled.end(), order.begin(), order.begin() + static_cast<long>(i));
      Stats st;
      for (int r = 0; r < repeats; ++r) {
        motion::MotionConfig config;
        config.planner = kind;
        config.seed = static_cast<unsigned>(r + 1);
        motion::MotionPlanner planner(robot, *scene, config);
        motion::TransferRequest req;
        req.q_start = layout.home_q_rad;
        req.part = order[i];
        req.part_pose_cp2 = resting_at(
            layout.cp2_place_m, manifest.parts[static_cast<std::size_t>(manifest.find(order[i]))]);
        req.assembled = assembled;
        motion::TransferPlan plan;
        const auto t0 = Clock::now();
        const double c0 = thread_cpu_s();
        const motion::MotionResult res = planner.plan_transfer(req, &plan);
        const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
        const double dc = thread_cpu_s() - c0;
        if (!res.ok()) {
          ++st.failures;
          if (st.first_error.empty())
            st.first_error = std::string(to_string(res.error)) + ": " + res.reason;
          continue;
        }
        st.plan_s.push_back(dt);
        st.cpu_s.push_back(dc);
        st.duration_s.push_back(plan.path.duration_s());
      }
      all_plan.insert(all_plan.end(), st.plan_s.begin(), st.plan_s.end());
      all_cpu.insert(all_cpu.end(), st.cpu_s.begin(), st.cpu_s.end());
      all_fail += st.failures;
      std::cout << planner_name(kind) << "  " << order[i] << ": plan median "
                << median(st.plan_s) * 1e3 << " ms, max " << maximum(st.plan_s) * 1e3
                << " ms (CPU median " << median(st.cpu_s) * 1e3 << " ms), path "
                << median(st.duration_s) << " s, failures " << st.failures << "/" << repeats
                << (st.first_error.empty() ? "" : " (" + st.first_error + ")") << "\n";
      rows.push_back({{"part", order[i]},
                      {"plan_median_ms", median(st.plan_s) * 1e3},
                      {"plan_max_ms", maximum(st.plan_s) * 1e3},
                      {"cpu_median_ms", median(st.cpu_s) * 1e3},
                      {"cpu_max_ms", maximum(st.cpu_s) * 1e3},
                      {"path_median_s", median(st.duration_s)},
                      {"failures", st.failures},
                      {"first_error", st.first_error}});
    }
    std::cout << planner_name(kind) << "  all: plan median " << median(all_plan) * 1e3
              << " ms, max " << maximum(all_plan) * 1e3 << " ms, CPU median "
              << median(all_cpu) * 1e3 << " ms, max " << maximum(all_cpu) * 1e3 << " ms, failures "
              << all_fail << "\n";
    report[planner_name(kind)] = {{"parts", rows},
                                  {"plan_median_ms", median(all_plan) * 1e3},
                                  {"plan_max_ms", maximum(all_plan) * 1e3},
                                  {"cpu_median_ms", median(all_cpu) * 1e3},
                                  {"cpu_max_ms", maximum(all_cpu) * 1e3},
                                  {"failures", all_fail}};
  }
  if (json_out) std::cout << report.dump() << "\n";
  return 0;
}
