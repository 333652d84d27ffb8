#include "hybridcell/motion/motion_planner.hpp"

#include <algorithm>
#include <cmath>

#include "ik.hpp"
#include "ompl_query.hpp"
#include "planner_impl.hpp"

namespace hybridcell::motion {

const char* to_string(MotionError e) {
  switch (e) {
    case MotionError::kNone:
      return "none";
    case MotionError::kBadInput:
      return "bad input";
    case MotionError::kStartOutsideLimits:
      return "start outside the joint limits";
    case MotionError::kStartInCollision:
      return "start in collision";
    case MotionError::kUnreachable:
      return "pose unreachable";
    case MotionError::kGoalInCollision:
      return "goal in collision";
    case MotionError::kStraightBlocked:
      return "straight motion blocked";
    case MotionError::kNoPath:
      return "no path found";
    case MotionError::kPathCheckFailed:
      return "path failed the dense check";
  }
  return "?";
}

std::string describe(const ContactReport& c) { return c.robot_part + " hits " + c.obstacle; }

bool MotionPlanner::Impl::segment_free(const safety::RobotModel& robot, CellScene& scene,
                                       const JointArray& a, const JointArray& b, bool tolerant,
                                       double step, ContactReport* why) const {
  // |tool displacement| <= sum_j |dq_j| * (lever of joint j to the tool + held part extent).
  const std::size_t n = robot.joint_count;
  double bound = 0;
  for (std::size_t j = 0; j < n; ++j) {
    bound += std::abs(b[j] - a[j]) * (robot.lever_m[j][n] + scene.held_extent_m());
  }
  const auto count = static_cast<std::size_t>(std::max(1.0, std::ceil(bound / step)));
  JointArray q{};
  for (std::size_t k = 1; k <= count; ++k) {
    const double u = static_cast<double>(k) / static_cast<double>(count);
    for (std::size_t j = 0; j < n; ++j) q[j] = a[j] + u * (b[j] - a[j]);
    if (scene.in_collision(q, why, tolerant)) return false;
  }
  return true;
}

bool MotionPlanner::Impl::polyline_free(const safety::RobotModel& robot, CellScene& scene,
                                        const std::vector<JointArray>& v, bool tolerant,
                                        double step, ContactReport* why) const {
  if (v.empty()) return true;
  if (scene.in_collision(v.front(), why, tolerant)) return false;
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (!segment_free(robot, scene, v[i - 1], v[i], tolerant, step, why)) return false;
  }
  return true;
}

std::vector<JointArray> MotionPlanner::Impl::shortcut(const safety::RobotModel& robot,
                                                      CellScene& scene,
                                                      const std::vector<JointArray>& v,
                                                      double step) const {
  if (v.size() <= 2) return v;
  std::vector<JointArray> out{v.front()};
  std::size_t i = 0;
  while (i + 1 < v.size()) {
    std::size_t next = i + 1;
    for (std::size_t j = v.size() - 1; j > i + 1; --j) {
      if (segment_free(robot, scene, v[i], v[j], false, step, nullptr)) {
        next = j;
        break;
      }
    }
    out.push_back(v[next]);
    i = next;
  }
  return out;
}

MotionResult detail::connect(const safety::RobotModel& robot, CellScene& scene,
                             const MotionConfig& config, const MotionPlanner::Impl& impl,
                             const JointArray& from, const JointArray& to,
                             std::vector<JointArray>* path) {
  *path = {from, to};
  if (!impl.segment_free(robot, scene, from, to, false, config.check_step_m, nullptr)) {
    const OmplQuery query{config.planner, config.planning_time_s, config.seed, 0.002};
    std::string why;
    const auto valid = [&scene](const JointArray& q) { return !scene.in_collision(q); };
    if (!plan_joint_path(robot, valid, from, to, query, path, &why)) {
      return {MotionError::kNoPath, why};
    }
    *path = impl.shortcut(robot, scene, *path, config.check_step_m);
  }
  ContactReport hit;
  if (!impl.polyline_free(robot, scene, *path, false, config.check_step_m, &hit)) {
    return {MotionError::kPathCheckFailed, "dense re-check: " + describe(hit)};
  }
  return {};
}

MotionPlanner::MotionPlanner(const safety::RobotModel& robot, CellScene& scene,
                             const MotionConfig& config)
    : robot_(robot), scene_(scene), config_(config), impl_(std::make_unique<Impl>()) {}

MotionPlanner::~MotionPlanner() = default;

MotionResult MotionPlanner::solve_ik(const Eigen::Isometry3d& tool, const JointArray& near,
                                     bool collision_free, JointArray* q) {
  if (!tool.matrix().allFinite()) return {MotionError::kBadInput, "tool pose is not finite"};
  const detail::IkParams params{config_.ik_max_iterations, config_.ik_damping,
                                config_.ik_tolerance_m, config_.ik_tolerance_rad};
  impl_->rng.seed(config_.seed);
  bool any = false, found = false;
  double best = INFINITY;
  ContactReport hit;
  for (int s = 0; s <= std::max(config_.ik_seeds, 0); ++s) {
    JointArray seed = near;
    if (s > 0) {
      for (std::size_t j = 0; j < robot_.joint_count; ++j) {
        std::uniform_real_distribution<double> d(robot_.joints[j].min_rad,
                                                 robot_.joints[j].max_rad);
        seed[j] = d(impl_->rng);
      }
    }
    JointArray x{};
    if (!detail::ik_from_seed(robot_, tool, seed, params, &x)) continue;
    detail::unwrap_towards(robot_, near, &x);
    any = true;
    const double d = detail::joint_distance(robot_, x, near);
    if (d >= best) continue;
    if (collision_free && scene_.in_collision(x, &hit)) continue;
    best = d;
    *q = x;
    found = true;
  }
  if (found) return {};
  const Eigen::Vector3d p = tool.translation();
  const std::string where = "(" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " +
                            std::to_string(p.z()) + ")";
  if (!any)
    return {MotionError::kUnreachable,
            "no IK solution within the joint limits for the tool at " + where};
  return {MotionError::kGoalInCollision,
          "every IK solution for the tool at " + where + " collides (" + describe(hit) + ")"};
}

MotionResult MotionPlanner::plan_move(const JointArray& from, const JointArray& to,
                                      TimedPath* out) {
  *out = TimedPath{};
  if (!detail::within_limits(robot_, from)) {
    return {MotionError::kStartOutsideLimits,
            "start posture outside the joint limits (or not finite)"};
  }
  if (!detail::within_limits(robot_, to))
    return {MotionError::kBadInput, "goal posture outside the joint limits"};
  ContactReport hit;
  if (scene_.in_collision(from, &hit))
    return {MotionError::kStartInCollision, "start posture: " + describe(hit)};
  if (scene_.in_collision(to, &hit))
    return {MotionError::kGoalInCollision, "goal posture: " + describe(hit)};
  std::vector<JointArray> path;
  const MotionResult r = detail::connect(robot_, scene_, config_, *impl_, from, to, &path);
  if (!r.ok()) return r;
  if (!time_polyline(robot_, path, config_.timing, out))
    return {MotionError::kBadInput, "timing config out of range"};
  return {};
}

hw::MotionJob MotionPlanner::make_job(const TimedPath& path, double t0_s, double t1_s,
                                      hw::JobType type, const std::string& part,
                                      std::uint32_t id) const {
  hw::MotionJob job;
  job.id = id;
  job.type = type;
  job.part = part;
  job.joint_count = static_cast<std::uint8_t>(robot_.joint_count);
  if (path.empty()) return job;
  t0_s = std::clamp(t0_s, 0.0, path.duration_s());
  t1_s = std::clamp(t1_s, t0_s, path.duration_s());
  const double span = t1_s - t0_s;
  const double dt = std::max(config_.job_sample_s, span / static_cast<double>(hw::kMaxWaypoints));
  const auto count = static_cast<std::size_t>(std::max(1.0, std::ceil(span / dt - 1e-9)));
  JointArray prev{}, q{};
  (void)path.sample(t0_s, &prev);
  double t_prev = t0_s;
  for (std::size_t k = 1; k <= count; ++k) {
    const double t =
        k == count ? t1_s : t0_s + span * static_cast<double>(k) / static_cast<double>(count);
    (void)path.sample(t, &q);
    // kuka_sim gives a segment max_j |dq_j| / (speed * v_max_j): choose the speed that makes
    // that the path's own segment duration. The channel carries 4 decimals.
    double speed = 0;
    for (std::size_t j = 0; j < robot_.joint_count; ++j) {
      speed = std::max(
          speed, std::abs(q[j] - prev[j]) / (robot_.joints[j].max_speed_rad_s * (t - t_prev)));
    }
    if (!std::isfinite(speed)) speed = 0;
    if (speed < 1e-4 && k < count) continue;  // no motion yet: fold into the next point
    speed = std::clamp(std::round(speed * 1e4) / 1e4, 1e-4, 1.0);
    job.points.push_back({q, speed});
    prev = q;
    t_prev = t;
  }
  return job;
}

}  // namespace hybridcell::motion
