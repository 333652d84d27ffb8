// The alpha 1.5 puzzle (data/puzzles, OMPL.app's resources) planned end to end: the ROBOT comes
// out only on a curved, rotating path, which the straight sweep cannot find and the SE(3) search
// must (issue 23). One fixed seed and one motion-planning pass (test_budget_s = the plan budget:
// the deepening passes end by the clock, a single pass ends only when it finds the path, so the
// search repeats exactly for the seed: about 4 s of CPU on seed 3), with a generous 80 s of wall
// time, well under the timeout on a loaded 2-core machine.
#include "hybridcell/planning/planner.hpp"

#include <cstdio>

#include <CppUTest/TestHarness.h>

using namespace hybridcell::planning;

TEST_GROUP(Puzzles){};

TEST(Puzzles, TheAlphaPuzzleComesApartOnARotatingPathFoundByTheSe3Search) {
  const Manifest m = load_manifest(std::string(HC_PUZZLES_DIR) + "/alpha-1.5.json");
  PlannerConfig c = config_from(m);
  c.seed = 3;
  c.time_budget_s = 80.0;
  c.removal.test_budget_s = 80.0;
  std::printf("\n  alpha-1.5, seed %u, budget %g s\n", c.seed, c.time_budget_s);
  Planner planner(m, c);
  int motion_planning_reports = 0;
  const PlanResult r = planner.plan([&](const Progress& p) {
    if (std::string(p.phase) == "motion planning") ++motion_planning_reports;
  });
  CHECK_TEXT(r.status == PlanStatus::kComplete, r.message.c_str());
  const int robot = m.find("ROBOT");
  const RemovalResult& rem = r.removal[static_cast<std::size_t>(robot)];
  STRCMP_EQUAL("rrt-connect se3", to_string(rem.method));
  std::printf("  found by %s in %.1f s: %zu waypoints simplified to %zu, %.0f deg of rotation\n",
              to_string(rem.method), rem.search_s, rem.raw_waypoints, rem.path.size(),
              path_rotation_deg(rem.path));
  CHECK(path_rotation_deg(rem.path) > 30.0);  // it has to turn to come out
  CHECK(rem.path.size() <= rem.raw_waypoints);
  CHECK(motion_planning_reports > 0);                          // progress while the search ran
  LONGS_EQUAL(-1, planner.replay({m.find("ENV"), robot}, r));  // the path replays free
}
