#include "planner_impl.hpp"

namespace hybridcell::planning {

void Planner::Impl::refine(PlanResult& out, const std::vector<std::vector<char>>& below, int tried,
                           const ProgressFn& progress) {
  Impl& s = *this;
  {
    for (int q : s.parts) {
      auto& ctx = out.context[static_cast<std::size_t>(q)];
      auto& rem = out.removal[static_cast<std::size_t>(q)];
      for (int p : s.parts) {
        if (p == q || contains(ctx, p) || s.left() <= 0.0 ||
            below[static_cast<std::size_t>(q)][static_cast<std::size_t>(p)])
          continue;
        const Bounds end = displaced_bounds(*s.scene, {q}, rem.path.back());
        const Bounds& pb = s.scene->assembled_bounds(p);
        const bool clear_at_end =
            (end.max.array() < pb.min.array()).any() || (pb.max.array() < end.min.array()).any();
        if (clear_at_end && path_is_free(*s.scene, {q}, rem.path, {p}, s.cfg.removal.step_m)) {
          ctx = join(ctx, {p});
          continue;
        }
        RemovalResult r = s.removal({q}, join(ctx, {p}));
        if (r.outcome == RemovalOutcome::kRemovable) {
          rem = std::move(r);
          ctx = join(ctx, {p});
        }
      }
      if (progress) progress({"refinement", out.k_used, 0, tried, s.elapsed(), s.left()});
    }
  }
}

}  // namespace hybridcell::planning
