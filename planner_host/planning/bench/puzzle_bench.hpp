// The narrow-passage puzzle cases of bench_planning (issue 23): each puzzle in data/puzzles is
// planned by the planner (its manifest's budgets, the defaults unless it sets them) and by the bare
// OMPL baseline (bare_ompl.hpp), once per seed, one after the other. Prints one line per run and
// returns, per puzzle, puzzle_<name>_s and bare_<name>_s (medians over the seeds, failed runs
// counted at their full time), the same medians of process CPU time (*_cpu_s: on a shared machine
// the fairer comparison), puzzle_<name>_solved and bare_<name>_solved (runs solved), and the
// per-seed figures. Cost: the puzzles' planning times, tens of seconds each.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hybridcell::planning::bench {

struct PuzzleOptions {
  std::string dir{"data/puzzles"};
  std::vector<std::string> names{"alpha-1.5", "Twistycool-closed"};
  std::vector<unsigned> seeds{1, 2, 3};
  double bare_budget_s{120.0};
  double planner_budget_s{0.0};  // > 0: overrides the manifest's planning.time_budget_s
};

[[nodiscard]] nlohmann::ordered_json run_puzzles(const PuzzleOptions& options);

}  // namespace hybridcell::planning::bench
