// bench_planning [--json] [--manifest PATH] [--max-parts N] [--puzzles DIR] [--puzzle NAME]...
//                [--seeds N] [--no-puzzles] [--only-puzzles] [--puzzle-budget S]
//                [--twist-locks N] [--only-twist-locks] [--no-twist-locks]
// --twist-locks N: the rotation assembly's lock count (N + 1 parts, default 40: 41 parts; up to
// the 600 s planning budget of a case).
// --puzzle-budget S: wall budget of both the planner and the baseline per puzzle run (a loaded
// machine gives each less CPU per wall second).
// Plans the jet engine and generated tower assemblies of 20, 40 and 80 parts, times the
// feasibility oracle, and counts the gearbox's admitted sequences that place a part where it
// does not rest stably on the parts already in (gravity_floaters_rejected: must be 0; the same
// count without gravity is what the planner admitted before issue 23). Prints one line per case
// and, with --json, one JSON object last. Targets (issue 6): jet engine <= 5 s, 80 parts <= 300 s,
// oracle <= 1000 ns per query. Then the narrow-passage puzzles (puzzle_bench.hpp; issue 23 targets:
// each puzzle solved within 2x bare OMPL's median, jet engine and 80 parts still <= 1 s).
#include "hybridcell/planning/planner.hpp"
#include "hybridcell/planning/precedence.hpp"
#include "hybridcell/planning/synthetic.hpp"
#include "puzzle_bench.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <iostream>
#include <random>

using namespace hybridcell::planning;
using Clock = std::chrono::steady_clock;

namespace {

struct Case {
  double total_s{0};  // wall
  double cpu_s{0};    // process CPU: the machine is shared, so wall time includes waiting
  PlanResult plan;
};

double cpu_now() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

Case run(const Manifest& m, bool verbose, bool gravity = true) {
  const auto t0 = Clock::now();
  const double c0 = cpu_now();
  PlannerConfig c = config_from(m);
  c.use_gravity = gravity;
  c.time_budget_s = 600.0;
  Planner planner(m, c);
  auto last = Clock::now();
  Case out;
  out.plan = planner.plan([&](const Progress& p) {
    if (!verbose || Clock::now() - last < std::chrono::seconds(2)) return;
    last = Clock::now();
    std::cerr << "  " << p.phase << " k=" << p.k << " layer=" << p.layer + 1
              << " tried=" << p.sets_tried << " elapsed=" << p.elapsed_s << " s\n";
  });
  out.total_s = std::chrono::duration<double>(Clock::now() - t0).count();
  out.cpu_s = cpu_now() - c0;
  return out;
}

nlohmann::ordered_json phases(const Case& c) {
  return {{"total_s", c.total_s},
          {"cpu_s", c.cpu_s},
          {"layers_s", c.plan.layers_s},
          {"recursion_s", c.plan.recursion_s},
          {"refine_s", c.plan.refine_s},
          {"k", c.plan.k_used},
          {"removal_tests", c.plan.removal_tests},
          {"narrow_phase_tests", c.plan.narrow_phase_tests},
          {"complete", c.plan.status == PlanStatus::kComplete}};
}

// Mean time of one may_insert + completable_after pair over random closed states.
double oracle_ns(const FeasibilityOracle& o) {
  std::mt19937_64 rng(7);
  std::vector<PartMask> states;
  std::vector<int> parts;
  for (int i = 0; i < 4096; ++i) {
    // A random prefix of a random feasible order: a closed state, the case the cell queries.
    PartMask s = 0;
    const int steps = static_cast<int>(rng() % static_cast<unsigned>(o.size() + 1));
    for (int k = 0; k < steps; ++k) {
      std::vector<int> ready;
      for (int p = 0; p < o.size(); ++p) {
        if (o.may_insert(s, p)) ready.push_back(p);
      }
      if (ready.empty()) break;
      s |= bit(ready[rng() % ready.size()]);
    }
    states.push_back(s);
    parts.push_back(static_cast<int>(rng() % static_cast<unsigned>(o.size())));
  }
  constexpr int kQueries = 20'000'000;
  unsigned sink = 0;
  const auto t0 = Clock::now();
  for (int i = 0; i < kQueries; ++i) {
    const std::size_t j = static_cast<std::size_t>(i) & 4095u;
    sink += static_cast<unsigned>(o.may_insert(states[j], parts[j])) +
            static_cast<unsigned>(o.completable_after(states[j], parts[j]));
  }
  const double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / kQueries;
  if (sink == 0xFFFFFFFFu) std::cerr << "";  // keeps the loop observable
  return ns;
}

// The assembly that needs rotations to come apart (make_twist_lock_assembly): planned, and each
// key's removal checked to turn (its path rotates) and to have been found by the SE(3) search.
nlohmann::ordered_json twist_locks(int locks) {
  const Manifest m = make_twist_lock_assembly(locks);
  const Case c = run(m, true);
  int keys = 0, turned = 0, se3 = 0;
  double max_turn = 0;
  for (std::size_t i = 0; i < m.parts.size(); ++i) {
    if (m.parts[i].name.rfind("KEY", 0) != 0) continue;
    ++keys;
    if (i >= c.plan.removal.size()) continue;
    const RemovalResult& r = c.plan.removal[i];
    const double deg = path_rotation_deg(r.path);
    max_turn = std::max(max_turn, deg);
    if (r.outcome == RemovalOutcome::kRemovable && deg >= 45) ++turned;
    if (r.method == RemovalMethod::kSe3Rrt) ++se3;
  }
  const bool complete = c.plan.status == PlanStatus::kComplete;
  std::cout << "twist locks, " << m.parts.size() << " parts: " << c.total_s << " s wall, "
            << c.cpu_s << " s cpu, " << (complete ? "complete" : "INCOMPLETE") << ", " << turned
            << " of " << keys << " keys removed turning >= 45 deg (" << se3
            << " by the SE(3) search, most turn " << max_turn << " deg)\n";
  nlohmann::ordered_json j;
  j["twist_locks_parts"] = m.parts.size();
  j["twist_locks_s"] = c.total_s;
  j["twist_locks_cpu_s"] = c.cpu_s;
  j["twist_locks_solved"] = complete;
  j["twist_locks_keys_turned"] = turned;
  j["twist_locks_keys"] = keys;
  j["twist_locks"] = phases(c);
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  std::string manifest = "data/jet_engine/manifest.json";
  int max_parts = 80;
  bench::PuzzleOptions puzzles;
  bool run_puzzles = true;
  bool only_puzzles = false;
  bool named = false;
  int locks = 20;
  bool only_locks = false;
  bool run_locks = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--puzzles" && i + 1 < argc) {
      puzzles.dir = argv[++i];
    } else if (a == "--puzzle" && i + 1 < argc) {
      if (!named) puzzles.names.clear();
      named = true;
      puzzles.names.emplace_back(argv[++i]);
    } else if (a == "--seeds" && i + 1 < argc) {
      puzzles.seeds.clear();
      for (unsigned s = 1, n = static_cast<unsigned>(std::stoi(argv[++i])); s <= n; ++s)
        puzzles.seeds.push_back(s);
    } else if (a == "--puzzle-budget" && i + 1 < argc) {
      puzzles.planner_budget_s = std::stod(argv[++i]);
      puzzles.bare_budget_s = puzzles.planner_budget_s;
    } else if (a == "--twist-locks" && i + 1 < argc) {
      locks = std::max(1, std::stoi(argv[++i]));
    } else if (a == "--only-twist-locks") {
      only_locks = true;
    } else if (a == "--no-twist-locks") {
      run_locks = false;
    } else if (a == "--no-puzzles") {
      run_puzzles = false;
    } else if (a == "--only-puzzles") {
      only_puzzles = true;
    } else if (a == "--json") {
      json = true;
    } else if (a == "--manifest" && i + 1 < argc) {
      manifest = argv[++i];
    } else if (a == "--max-parts" && i + 1 < argc) {
      max_parts = std::stoi(argv[++i]);
    } else {
      std::cerr
          << "usage: bench_planning [--json] [--manifest PATH] [--max-parts N] [--puzzles DIR]"
             " [--puzzle NAME]... [--seeds N] [--no-puzzles] [--only-puzzles] [--puzzle-budget "
             "S] [--twist-locks N] [--only-twist-locks] [--no-twist-locks]\n";
      return 2;
    }
  }
  nlohmann::ordered_json j;
  try {
    if (only_locks) {
      j = twist_locks(locks);
      if (json) std::cout << j.dump() << "\n";
      return 0;
    }
    if (only_puzzles) {
      j = bench::run_puzzles(puzzles);
      if (json) std::cout << j.dump() << "\n";
      return 0;
    }
    const Manifest jet = load_manifest(manifest);
    const Case je = run(jet, true);
    std::cout << "jet engine: " << je.total_s << " s wall, " << je.cpu_s << " s cpu (layers "
              << je.plan.layers_s << ", recursion " << je.plan.recursion_s << ", refinement "
              << je.plan.refine_s << ", k " << je.plan.k_used << ")\n";
    j["jet_engine_s"] = je.total_s;
    j["jet_engine"] = phases(je);
    for (int n : {20, 40, 80}) {
      if (n > max_parts) continue;
      const Case c = run(make_tower_assembly(n), true);
      std::cout << n << " parts: " << c.total_s << " s wall, " << c.cpu_s << " s cpu (layers "
                << c.plan.layers_s << ", recursion " << c.plan.recursion_s << ", refinement "
                << c.plan.refine_s << ", k " << c.plan.k_used << ", "
                << (c.plan.status == PlanStatus::kComplete ? "complete" : "INCOMPLETE") << ")\n";
      j["parts" + std::to_string(n) + "_s"] = c.total_s;
      j["parts" + std::to_string(n)] = phases(c);
    }
    PartMask product = 0;
    for (std::size_t i = 0; i < jet.parts.size(); ++i) {
      if (jet.parts[i].in_product) product |= bit(static_cast<int>(i));
    }
    const FeasibilityOracle jet_oracle(static_cast<int>(jet.parts.size()), je.plan.before, product);
    // The 64-part worst case: a generated 64-part assembly's constraints.
    const Case c64 = run(make_tower_assembly(64), false);
    const FeasibilityOracle big(64, c64.plan.before, ~PartMask{0});
    const double ns_jet = oracle_ns(jet_oracle);
    const double ns_64 = oracle_ns(big);
    std::cout << "oracle: " << ns_jet << " ns per query pair (jet engine), " << ns_64
              << " ns (64 parts)\n";
    j["oracle_ns"] = std::max(ns_jet, ns_64);
    const Manifest gearbox = make_gearbox_assembly();
    const Case g = run(gearbox, false);
    const FloatingCount with = count_floating_sequences(gearbox, g.plan.before, g.plan.base, {});
    const FloatingCount without =
        count_floating_sequences(gearbox, run(gearbox, false, false).plan.before, g.plan.base, {});
    std::cout << "gearbox: " << g.total_s << " s wall, " << with.sequences << " sequences, "
              << with.floating << " with a floating part (without gravity: " << without.floating
              << " of " << without.sequences << ")\n";
    j["gearbox_s"] = g.total_s;
    j["gearbox_sequences"] = with.sequences;
    j["gravity_floaters_rejected"] = with.floating;
    j["gearbox_sequences_without_gravity"] = without.sequences;
    j["gearbox_floaters_without_gravity"] = without.floating;
    j["oracle_jet_engine_ns"] = ns_jet;
    j["oracle_64_parts_ns"] = ns_64;
    if (run_locks) j.update(twist_locks(locks));
    if (run_puzzles) j.update(bench::run_puzzles(puzzles));
  } catch (const std::exception& e) {
    std::cerr << "bench_planning: " << e.what() << "\n";
    return 1;
  }
  if (json) std::cout << j.dump() << "\n";
  return 0;
}
