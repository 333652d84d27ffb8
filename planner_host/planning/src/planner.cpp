#include "planner_impl.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

namespace hybridcell::planning {

Planner::Planner(const Manifest& manifest, PlannerConfig config)
    : impl_(std::make_unique<Impl>(Impl{manifest, config, {}, -1, {}, {}, 0, {}, {}, {}})) {
  std::vector<const Mesh*> meshes;
  std::vector<Eigen::Isometry3d> poses;
  double largest = -1.0;
  for (std::size_t i = 0; i < manifest.parts.size(); ++i) {
    const PartSpec& p = manifest.parts[i];
    meshes.push_back(&p.mesh);
    poses.push_back(p.pose);
    if (!p.in_product) continue;
    const double v = std::abs(volume_of(p.mesh));
    if (v > largest) {
      largest = v;
      impl_->base = static_cast<int>(i);
    }
  }
  if (impl_->base < 0)
    throw ManifestError("manifest '" + manifest.name + "' has no part in the product");
  if (!manifest.base.empty()) impl_->base = manifest.find(manifest.base);
  for (std::size_t i = 0; i < manifest.parts.size(); ++i) {
    if (manifest.parts[i].in_product && static_cast<int>(i) != impl_->base)
      impl_->parts.push_back(static_cast<int>(i));
  }
  try {
    impl_->scene = std::make_unique<CollisionScene>(meshes, poses, config.contact_tolerance_m);
  } catch (const std::invalid_argument& e) {
    throw ManifestError(std::string("manifest '") + manifest.name + "': " + e.what());
  }
  impl_->issues = model::check_meshes(manifest);
  const std::vector<GeometryIssue> overlaps = check_overlaps(manifest, *impl_->scene);
  impl_->issues.insert(impl_->issues.end(), overlaps.begin(), overlaps.end());
  if (config.use_gravity) {
    impl_->support = analyse_support(manifest, impl_->base, config.support);
    const std::vector<GeometryIssue> unsupported = support_issues(manifest, impl_->support);
    impl_->issues.insert(impl_->issues.end(), unsupported.begin(), unsupported.end());
  }
  seed_motion_planner(config.seed);
}

Planner::~Planner() = default;

const std::vector<GeometryIssue>& Planner::geometry_issues() const { return impl_->issues; }

PlanResult Planner::plan(const ProgressFn& progress) {
  Impl& s = *impl_;
  s.start = Clock::now();
  s.tests = 0;
  s.last_failure.assign(s.manifest.parts.size(), {});
  PlanResult out;
  out.base = s.base;
  out.parts = s.parts;
  out.removal.assign(s.manifest.parts.size(), {});
  out.context.assign(s.manifest.parts.size(), {});
  out.issues = s.issues;
  if (model::refuses(s.issues, s.cfg.strict_geometry)) {
    out.status = PlanStatus::kInvalidGeometry;
    const auto first = std::find_if(s.issues.begin(), s.issues.end(), [&](const auto& i) {
      return s.cfg.strict_geometry || i.severity == IssueSeverity::kError;
    });
    out.message = "geometry not plannable (" + std::string(model::to_string(first->severity)) +
                  "): " + first->message;
    return out;
  }
  const int n = static_cast<int>(s.parts.size());
  std::vector<Eigen::Vector3d> centroids;
  for (int p : s.parts) {
    centroids.push_back(s.manifest.parts[static_cast<std::size_t>(p)].pose *
                        surface_centroid(s.manifest.parts[static_cast<std::size_t>(p)].mesh));
  }
  const std::vector<int> fixed = {s.base};
  bool done = n == 0;
  int tried = 0;
  for (int k = std::clamp(s.cfg.initial_k, 1, std::max(1, n)); !done && k <= n && s.left() > 0.0;
       ++k) {
    const std::vector<int> ids = kmeans(centroids, k, s.cfg.seed);
    std::vector<std::vector<int>> sets(
        static_cast<std::size_t>(*std::max_element(ids.begin(), ids.end()) + 1));
    for (std::size_t i = 0; i < ids.size(); ++i)
      sets[static_cast<std::size_t>(ids[i])].push_back(s.parts[i]);
    // Top level: peel part sets.
    const auto t0 = Clock::now();
    std::vector<std::vector<std::vector<int>>> set_layers;
    std::vector<int> present = s.parts;
    bool halted = false;
    while (!sets.empty()) {
      auto found = s.peel(sets, present, fixed, "layers", k, static_cast<int>(set_layers.size()),
                          tried, k == n, progress);
      if (found.empty()) {
        halted = true;
        break;
      }
      std::vector<std::vector<int>> layer;
      for (auto it = found.rbegin(); it != found.rend(); ++it) {
        const std::vector<int>& set = sets[it->first];
        if (set.size() == 1) {
          out.removal[static_cast<std::size_t>(set[0])] = it->second;
        }
        layer.insert(layer.begin(), set);
        present = minus(present, set);
        sets.erase(sets.begin() + static_cast<std::ptrdiff_t>(it->first));
      }
      set_layers.push_back(layer);
    }
    out.layers_s += std::chrono::duration<double>(Clock::now() - t0).count();
    if (halted) continue;
    // Recursion: parts of each set, one by one, in the context of their layer.
    const auto t1 = Clock::now();
    bool ok = true;
    std::vector<std::vector<int>> part_layers;
    for (std::size_t L = 0; L < set_layers.size() && ok; ++L) {
      std::vector<int> deeper = fixed;
      for (std::size_t D = L + 1; D < set_layers.size(); ++D) {
        for (const auto& set : set_layers[D]) deeper = join(deeper, set);
      }
      std::size_t first_part_layer = part_layers.size();
      for (std::size_t si = 0; si < set_layers[L].size() && ok; ++si) {
        const std::vector<int>& set = set_layers[L][si];
        std::vector<int> others;
        for (std::size_t sj = 0; sj < set_layers[L].size(); ++sj) {
          if (sj != si) others = join(others, set_layers[L][sj]);
        }
        const std::vector<int> context = join(deeper, others);
        if (set.size() == 1) {  // the set test already proved this part in this context
          out.context[static_cast<std::size_t>(set[0])] = context;
          if (part_layers.size() <= first_part_layer) part_layers.emplace_back();
          part_layers[first_part_layer].push_back(set[0]);
          continue;
        }
        std::vector<std::vector<int>> singles;
        for (int p : set) singles.push_back({p});
        std::vector<int> rem = set;
        for (std::size_t sub = 0; !singles.empty(); ++sub) {
          auto found = s.peel(singles, rem, context, "recursion", k, static_cast<int>(L), tried,
                              k == n, progress);
          if (found.empty()) {
            ok = false;
            break;
          }
          if (part_layers.size() <= first_part_layer + sub) part_layers.emplace_back();
          for (auto it = found.rbegin(); it != found.rend(); ++it) {
            const int p = singles[it->first][0];
            out.removal[static_cast<std::size_t>(p)] = it->second;
            out.context[static_cast<std::size_t>(p)] = join(context, minus(rem, {p}));
            part_layers[first_part_layer + sub].push_back(p);
          }
          for (auto it = found.rbegin(); it != found.rend(); ++it) {
            rem = minus(rem, singles[it->first]);
            singles.erase(singles.begin() + static_cast<std::ptrdiff_t>(it->first));
          }
        }
      }
    }
    out.recursion_s += std::chrono::duration<double>(Clock::now() - t1).count();
    if (!ok) continue;
    for (auto& layer : part_layers) std::sort(layer.begin(), layer.end());
    out.k_used = k;
    out.set_layers = set_layers;
    out.layers = part_layers;
    done = true;
  }
  if (!done) {
    out.status = PlanStatus::kUnknown;
    for (int p : s.parts) {
      if (out.removal[static_cast<std::size_t>(p)].outcome != RemovalOutcome::kRemovable) {
        out.unknown.push_back(p);
        out.removal[static_cast<std::size_t>(p)] = s.last_failure[static_cast<std::size_t>(p)];
        if (out.removal[static_cast<std::size_t>(p)].note.empty())
          out.removal[static_cast<std::size_t>(p)].note = "not tested before the budget ran out";
      }
    }
    char budget[96];
    (void)std::snprintf(budget, sizeof budget, "%g s (planning.time_budget_s)",
                        s.cfg.time_budget_s);
    out.message = s.left() <= 0.0 ? "time budget of " + std::string(budget) +
                                        " spent before every part had a removal path; not proven "
                                        "impossible: raise the budget"
                                  : "no grouping up to k = parts let every part set come off";
    out.removal_tests = s.tests;
    out.narrow_phase_tests = s.scene->narrow_phase_tests();
    return out;
  }
  // Gravity: the parts each part rests on go in first; refinement never tries to let a part go
  // in under one that rests on it (its path would change for an order gravity forbids).
  out.rests_on.assign(s.manifest.parts.size(), {});
  if (s.cfg.use_gravity)
    out.rests_on =
        rests_on_sets(s.manifest, s.support, s.base, s.parts, out.context, s.cfg.support);
  const std::vector<std::vector<char>> below = support_closure(out.rests_on);
  s.drop_resting_from_context(out, below);
  const auto t2 = Clock::now();
  if (s.cfg.refine) s.refine(out, below, tried, progress);
  out.refine_s = std::chrono::duration<double>(Clock::now() - t2).count();
  for (int q : s.parts) {
    out.before.emplace_back(s.base, q);
    for (int p : s.parts) {
      if (p != q && !contains(out.context[static_cast<std::size_t>(q)], p))
        out.before.emplace_back(q, p);
    }
    for (int r : out.rests_on[static_cast<std::size_t>(q)]) out.before.emplace_back(r, q);
  }
  std::sort(out.before.begin(), out.before.end());  // support repeats many geometric pairs
  out.before.erase(std::unique(out.before.begin(), out.before.end()), out.before.end());
  out.removal_tests = s.tests;
  out.narrow_phase_tests = s.scene->narrow_phase_tests();
  const std::vector<int> cycle =
      cyclic_parts(static_cast<int>(s.manifest.parts.size()), out.before);
  if (!cycle.empty()) {
    out.status = PlanStatus::kUnknown;
    out.message = "no order places every part supported: each of";
    for (int p : cycle)
      out.message += " '" + s.manifest.parts[static_cast<std::size_t>(p)].name + "'";
    out.message += " must rest on another that can only go in after it (declare a hold?)";
    out.unknown = cycle;
    for (int p : cycle)
      out.removal[static_cast<std::size_t>(p)].note = "rests on a part that must go in after it";
    return out;
  }
  out.status = PlanStatus::kComplete;
  out.message = "complete";
  return out;
}

}  // namespace hybridcell::planning
