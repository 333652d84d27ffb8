// Planner internals shared by planner.cpp (layers and recursion), planner_refine.cpp
// (refinement) and planner_replay.cpp (configuration and replay). Not installed.
#pragma once

#include "hybridcell/planning/planner.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>

namespace hybridcell::planning {

// Small list helpers of the planner's units (sorted-unique results from join).

using Clock = std::chrono::steady_clock;

inline std::vector<int> minus(const std::vector<int>& a, const std::vector<int>& b) {
  std::vector<int> out;
  for (int x : a) {
    if (std::find(b.begin(), b.end(), x) == b.end()) out.push_back(x);
  }
  return out;
}

inline std::vector<int> join(std::vector<int> a, const std::vector<int>& b) {
  a.insert(a.end(), b.begin(), b.end());
  std::sort(a.begin(), a.end());
  a.erase(std::unique(a.begin(), a.end()), a.end());
  return a;
}

inline bool contains(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

struct Planner::Impl {
  const Manifest& manifest;
  PlannerConfig cfg;
  std::unique_ptr<CollisionScene> scene;
  int base{-1};
  std::vector<int> parts;
  Clock::time_point start;
  long tests{0};
  std::vector<RemovalResult> last_failure;  // per manifest index, to say why a part is UNKNOWN
  std::vector<GeometryIssue> issues;
  std::vector<PartSupport> support;  // per manifest index, assembled pose

  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start).count(); }
  double left() const { return cfg.time_budget_s - elapsed(); }

  // rrt_budget_s > 0: motion planning with that budget (capped by what is left), progress
  // reported between its slices; 0: straight directions only.
  // `search` holds the set's motion-planning search across deepening passes (created on first
  // use), so a deeper pass continues the trees of the last.
  RemovalResult removal(const std::vector<int>& moving, const std::vector<int>& obstacles,
                        double rrt_budget_s = 0.0, const std::function<void()>& tick = {},
                        std::unique_ptr<RemovalSearch>* search = nullptr) {
    ++tests;
    if (rrt_budget_s <= 0.0) return directional_removal(*scene, moving, obstacles, cfg.removal);
    RemovalConfig rc = cfg.removal;
    if (tick) rc.progress = [tick](const RemovalProgress&) { tick(); };
    const double budget = std::min(rrt_budget_s, std::max(0.0, left()));
    if (search == nullptr) return RemovalSearch(*scene, moving, obstacles, rc).run(budget);
    if (!*search) *search = std::make_unique<RemovalSearch>(*scene, moving, obstacles, rc);
    return (*search)->run(budget);
  }

  // A part that rests on q is never in when q goes in: drop it from q's context, and where that
  // happened look again for a straight path (the axis against gravity first), so q is shown
  // dropping in rather than sliding in under parts that cannot be there yet.
  void drop_resting_from_context(PlanResult& out, const std::vector<std::vector<char>>& below) {
    for (int q : parts) {
      auto& ctx = out.context[static_cast<std::size_t>(q)];
      const auto kept = static_cast<std::ptrdiff_t>(
          std::remove_if(ctx.begin(), ctx.end(),
                         [&](int p) {
                           return below[static_cast<std::size_t>(q)][static_cast<std::size_t>(p)] !=
                                  0;
                         }) -
          ctx.begin());
      if (kept == static_cast<std::ptrdiff_t>(ctx.size())) continue;
      ctx.erase(ctx.begin() + kept, ctx.end());
      RemovalResult r = removal({q}, ctx);
      if (r.outcome == RemovalOutcome::kRemovable)
        out.removal[static_cast<std::size_t>(q)] = std::move(r);
    }
  }

  // One peeling round over `candidates` (part sets). Directional tests first; motion planning
  // only when no set comes off straight and allow_rrt (the planner allows it at the finest
  // grouping, k = parts, when a larger k can no longer help), so curved paths cost time only
  // where they are needed. Motion-planning passes deepen: test_budget_s per set, then 4x that,
  // and so on until a set comes off or time_budget_s is spent, so a short default budget costs
  // easy curved paths little while hard ones still get the whole plan budget. Each pass starts
  // fresh searches: RRT-Connect's time to solve is heavy-tailed, and on alpha 1.5 restarts
  // solved 3/3 seeds where searches resumed across passes (removal(..., search)) solved 1/3.
  std::vector<std::pair<std::size_t, RemovalResult>> peel(
      const std::vector<std::vector<int>>& candidates, const std::vector<int>& present,
      const std::vector<int>& fixed, const char* phase, int k, int layer, int& tried,
      bool allow_rrt, const ProgressFn& progress) {
    std::vector<std::pair<std::size_t, RemovalResult>> found;
    const bool may_plan =
        allow_rrt && cfg.removal.use_motion_planning && cfg.removal.test_budget_s > 0.0;
    double budget = 0.0;
    for (int pass = 0; found.empty() && left() > 0.0 && (pass == 0 || may_plan); ++pass) {
      budget = pass == 0 ? 0.0 : pass == 1 ? cfg.removal.test_budget_s : 4.0 * budget;
      const std::function<void()> tick = [&] {
        if (progress) progress({"motion planning", k, layer, tried, elapsed(), left()});
      };
      for (std::size_t i = 0; i < candidates.size(); ++i) {
        if (left() <= 0.0) return found;
        const std::vector<int> obstacles = join(fixed, minus(present, candidates[i]));
        RemovalResult r = removal(candidates[i], obstacles, budget, tick);
        ++tried;
        if (progress) progress({phase, k, layer, tried, elapsed(), left()});
        if (r.outcome == RemovalOutcome::kRemovable) {
          found.emplace_back(i, std::move(r));
        } else if (candidates[i].size() == 1) {
          last_failure[static_cast<std::size_t>(candidates[i][0])] = std::move(r);
        }
      }
    }
    return found;
  }

  // Refinement (planner_refine.cpp): let q go in while p is already there whenever q's path
  // clears p, except under a part that rests on q (below[q][p] != 0).
  void refine(PlanResult& out, const std::vector<std::vector<char>>& below, int tried,
              const ProgressFn& progress);
};

}  // namespace hybridcell::planning
