#include "hybridcell/planning/removal.hpp"

#include <algorithm>
#include <cmath>

namespace hybridcell::planning {

const char* to_string(RemovalMethod method) {
  switch (method) {
    case RemovalMethod::kNone:
      return "none";
    case RemovalMethod::kDirectional:
      return "directional";
    case RemovalMethod::kTranslationRrt:
      return "rrt-connect translation";
    case RemovalMethod::kSe3Rrt:
      return "rrt-connect se3";
  }
  return "?";
}

namespace {

bool disjoint(const Bounds& a, const Bounds& b) {
  return (a.max.array() < b.min.array()).any() || (b.max.array() < a.min.array()).any();
}

Bounds union_bounds(const CollisionScene& scene, const std::vector<int>& parts) {
  Bounds b;
  for (int p : parts) {
    b.add(scene.assembled_bounds(p).min);
    b.add(scene.assembled_bounds(p).max);
  }
  return b;
}

// Candidate directions: against gravity first (a part lifted out drops in), then the six axes
// (most assemblies are built along them), then both
// signs of the contact normals (where touching faces separate), then of the moving group's
// dominant face normals, deduplicated to within ~8 degrees.
std::vector<Eigen::Vector3d> candidate_directions(CollisionScene& scene,
                                                  const std::vector<int>& moving,
                                                  const std::vector<int>& obstacles,
                                                  const Eigen::Vector3d& up) {
  std::vector<Eigen::Vector3d> dirs = {up.normalized()};
  constexpr double kSameDirection = 0.99;
  constexpr std::size_t kMaxDirections = 26;
  const auto add = [&](const Eigen::Vector3d& n) {
    for (const Eigen::Vector3d& cand : {Eigen::Vector3d(n), Eigen::Vector3d(-n)}) {
      const bool known = std::any_of(dirs.begin(), dirs.end(), [&](const Eigen::Vector3d& d) {
        return d.dot(cand) > kSameDirection;
      });
      if (!known && dirs.size() < kMaxDirections) dirs.push_back(cand);
    }
  };
  for (int axis = 0; axis < 3; ++axis) add(Eigen::Vector3d::Unit((axis + 2) % 3));  // z, x, y
  for (const Eigen::Vector3d& n : scene.contact_normals(moving, obstacles)) add(n);
  for (int part : moving) {
    for (const Eigen::Vector3d& n : scene.dominant_normals(part)) add(n);
  }
  return dirs;
}

}  // namespace

bool path_is_free(CollisionScene& scene, const std::vector<int>& moving,
                  const std::vector<Displacement>& path, const std::vector<int>& obstacles,
                  double step_m) {
  if (path.empty()) return false;
  const Bounds mb = displaced_bounds(scene, moving, Displacement::Identity());
  const Eigen::Vector3d c = mb.centre();
  const double radius = 0.5 * mb.size().norm();
  if (scene.collides(moving, path.front(), obstacles)) return false;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Displacement& a = path[i - 1];
    const Displacement& b = path[i];
    // Motion of the centre plus the arc swept by the farthest point bounds the step length.
    const Eigen::Vector3d ca = a * c;
    const Eigen::Vector3d cb = b * c;
    const Eigen::Quaterniond qa(a.rotation());
    const Eigen::Quaterniond qb(b.rotation());
    const double sweep = (cb - ca).norm() + radius * qa.angularDistance(qb);
    const int n = std::max(1, static_cast<int>(std::ceil(sweep / step_m)));
    for (int s = 1; s <= n; ++s) {
      const double f = static_cast<double>(s) / n;
      const Eigen::Quaterniond q = qa.slerp(f, qb);
      const Eigen::Vector3d centre = ca + f * (cb - ca);
      Displacement d = Displacement::Identity();
      d.translate(centre);
      d.rotate(q);
      d.translate(-c);
      if (scene.collides(moving, d, obstacles)) return false;
    }
  }
  return true;
}

double path_rotation_deg(const std::vector<Displacement>& path) {
  double rad = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i)
    rad += Eigen::Quaterniond(path[i - 1].rotation())
               .angularDistance(Eigen::Quaterniond(path[i].rotation()));
  return rad * 180.0 / 3.14159265358979323846;
}

RemovalResult directional_removal(CollisionScene& scene, const std::vector<int>& moving,
                                  const std::vector<int>& obstacles, const RemovalConfig& config) {
  RemovalResult r;
  if (scene.collides(moving, Displacement::Identity(), obstacles)) {
    r.note = "overlaps its neighbours in the assembled pose by more than the contact tolerance";
    return r;
  }
  const Bounds ob = union_bounds(scene, obstacles);
  const Bounds mb = displaced_bounds(scene, moving, Displacement::Identity());
  const double reach = (ob.valid() ? ob.size().norm() : 0.0) + mb.size().norm() + config.margin_m;
  const int max_steps = static_cast<int>(std::ceil(reach / config.step_m)) + 1;
  int blocked = 0;
  for (const Eigen::Vector3d& dir : candidate_directions(scene, moving, obstacles, config.up)) {
    bool free = false;
    for (int s = 1; s <= max_steps; ++s) {
      Displacement d = Displacement::Identity();
      d.translate(dir * (config.step_m * s));
      if (!ob.valid() || disjoint(displaced_bounds(scene, moving, d), ob)) {
        d = Displacement::Identity();
        d.translate(dir * (config.step_m * s + config.margin_m));
        r.path = {Displacement::Identity(), d};
        free = true;
        break;
      }
      if (scene.collides(moving, d, obstacles)) break;
    }
    if (free) {
      r.outcome = RemovalOutcome::kRemovable;
      r.method = RemovalMethod::kDirectional;
      return r;
    }
    ++blocked;
  }
  r.note = "blocked in " + std::to_string(blocked) + " straight directions";
  return r;
}

RemovalResult test_removal(CollisionScene& scene, const std::vector<int>& moving,
                           const std::vector<int>& obstacles, const RemovalConfig& config) {
  RemovalResult r = directional_removal(scene, moving, obstacles, config);
  if (r.outcome == RemovalOutcome::kRemovable || !config.use_motion_planning ||
      config.test_budget_s <= 0.0) {
    return r;
  }
  if (r.note.rfind("overlaps", 0) == 0) return r;  // no planner can start inside an obstacle
  RemovalResult m = rrt_removal(scene, moving, obstacles, config);
  if (m.outcome != RemovalOutcome::kRemovable) m.note = r.note + "; " + m.note;
  return m;
}

}  // namespace hybridcell::planning
