#include "puzzle_bench.hpp"

#include "bare_ompl.hpp"
#include "hybridcell/planning/planner.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <iostream>

namespace hybridcell::planning::bench {

namespace {

// Process CPU seconds: the bench machine is shared, and the planner and the baseline are both
// single-threaded, so CPU time compares them where wall time also counts waiting.
double cpu_now() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// "alpha-1.5" -> "alpha_1_5": a JSON key part.
std::string key(const std::string& name) {
  std::string k = name;
  for (char& c : k) {
    if (c == '-' || c == '.') c = '_';
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return k;
}

}  // namespace

nlohmann::ordered_json run_puzzles(const PuzzleOptions& options) {
  nlohmann::ordered_json j;
  for (const std::string& name : options.names) {
    const Manifest m = load_manifest(options.dir + "/" + name + ".json");
    std::vector<double> ours;
    std::vector<double> bare;
    std::vector<double> ours_cpu;
    std::vector<double> bare_cpu;
    int ours_solved = 0;
    int bare_solved = 0;
    nlohmann::ordered_json runs = nlohmann::ordered_json::array();
    for (const unsigned seed : options.seeds) {
      PlannerConfig c = config_from(m);
      c.seed = seed;
      if (options.planner_budget_s > 0.0) c.time_budget_s = options.planner_budget_s;
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = cpu_now();
      Planner planner(m, c);
      auto last = t0;
      const PlanResult r = planner.plan([&](const Progress& p) {
        if (std::chrono::steady_clock::now() - last < std::chrono::seconds(10)) return;
        last = std::chrono::steady_clock::now();
        std::cerr << "  " << name << " seed " << seed << ": " << p.phase << ", " << p.elapsed_s
                  << " s\n";
      });
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double s_cpu = cpu_now() - c0;
      const bool ok = r.status == PlanStatus::kComplete;
      ours.push_back(s);
      ours_cpu.push_back(s_cpu);
      ours_solved += ok ? 1 : 0;
      const int robot = r.parts.empty() ? 1 : r.parts.front();
      const RemovalResult& rem = r.removal[static_cast<std::size_t>(robot)];
      const double b0 = cpu_now();
      const BareRun b = bare_rrt_connect(m, robot, seed, options.bare_budget_s);
      const double b_cpu = cpu_now() - b0;
      bare.push_back(b.wall_s);
      bare_cpu.push_back(b_cpu);
      bare_solved += b.solved ? 1 : 0;
      std::cout << name << " seed " << seed << ": planner " << s << " s (" << s_cpu << " s cpu) "
                << (ok ? "solved" : "UNKNOWN") << " by " << to_string(rem.method) << " ("
                << rem.raw_waypoints << " raw -> " << rem.path.size() << " waypoints, "
                << path_rotation_deg(rem.path) << " deg of rotation); bare OMPL " << b.wall_s
                << " s (" << b_cpu << " s cpu) " << (b.solved ? "solved" : "unsolved") << " ("
                << b.waypoints << " waypoints)\n";
      runs.push_back({{"seed", seed},
                      {"planner_s", s},
                      {"planner_cpu_s", s_cpu},
                      {"planner_solved", ok},
                      {"method", to_string(rem.method)},
                      {"waypoints", rem.path.size()},
                      {"raw_waypoints", rem.raw_waypoints},
                      {"rotation_deg", path_rotation_deg(rem.path)},
                      {"bare_s", b.wall_s},
                      {"bare_cpu_s", b_cpu},
                      {"bare_solved", b.solved}});
    }
    const std::string k = key(name);
    j["puzzle_" + k + "_s"] = median(ours);
    j["puzzle_" + k + "_cpu_s"] = median(ours_cpu);
    j["puzzle_" + k + "_solved"] = ours_solved;
    j["bare_" + k + "_s"] = median(bare);
    j["bare_" + k + "_cpu_s"] = median(bare_cpu);
    j["bare_" + k + "_solved"] = bare_solved;
    j["puzzle_" + k + "_runs"] = runs;
    std::cout << name << ": planner median " << median(ours) << " s, " << median(ours_cpu)
              << " s cpu (" << ours_solved << "/" << options.seeds.size() << "), bare OMPL median "
              << median(bare) << " s, " << median(bare_cpu) << " s cpu (" << bare_solved << "/"
              << options.seeds.size() << ")\n";
  }
  return j;
}

}  // namespace hybridcell::planning::bench
