#include "planner_impl.hpp"

namespace hybridcell::planning {

PlannerConfig config_from(const Manifest& m) {
  PlannerConfig c;
  c.seed = m.planning.seed;
  c.time_budget_s = m.planning.time_budget_s;
  c.initial_k = m.planning.initial_k;
  c.contact_tolerance_m = m.contact_tolerance_m;
  c.removal.step_m = m.step_m;
  c.removal.test_budget_s = m.planning.test_budget_s;
  c.removal.up = -m.gravity.normalized();
  c.support.contact_gap_m = 2.0 * m.contact_tolerance_m;
  return c;
}

int Planner::replay(const std::vector<int>& sequence, const PlanResult& plan) {
  Impl& s = *impl_;
  std::vector<int> present = {s.base};
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const int q = sequence[i];
    if (q == s.base) continue;
    if (q < 0 || q >= static_cast<int>(s.manifest.parts.size()) || contains(present, q))
      return static_cast<int>(i);
    const RemovalResult& planned = plan.removal[static_cast<std::size_t>(q)];
    bool ok = false;
    if (!planned.path.empty()) {
      const Bounds end = displaced_bounds(*s.scene, {q}, planned.path.back());
      Bounds all;
      for (int p : present) {
        all.add(s.scene->assembled_bounds(p).min);
        all.add(s.scene->assembled_bounds(p).max);
      }
      const bool clear =
          (end.max.array() < all.min.array()).any() || (all.max.array() < end.min.array()).any();
      ok = clear && path_is_free(*s.scene, {q}, planned.path, present, s.cfg.removal.step_m);
    }
    if (!ok)
      ok = directional_removal(*s.scene, {q}, present, s.cfg.removal).outcome ==
           RemovalOutcome::kRemovable;
    if (!ok) return static_cast<int>(i);
    if (static_cast<std::size_t>(q) < plan.rests_on.size()) {
      for (int r : plan.rests_on[static_cast<std::size_t>(q)]) {
        if (!contains(present, r)) return static_cast<int>(i);  // it would fall
      }
    }
    present.push_back(q);
  }
  return -1;
}

}  // namespace hybridcell::planning
