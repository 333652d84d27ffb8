// plan_transfer: grasp candidates, the five motions and their jobs (motion_planner.hpp).
#include <chrono>
#include <cmath>

#include "hybridcell/motion/motion_planner.hpp"
#include "ik.hpp"
#include "planner_impl.hpp"

namespace hybridcell::motion {

namespace {

// Tool frame in the part frame: tool point on the part's top face, approach (tool x) along the
// part's -z, tool y at angle `yaw` in the part's xy plane.
Eigen::Isometry3d grasp_in_part(double x, double y, double top, double yaw) {
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitZ();
  R.col(1) = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
  R.col(2) = R.col(0).cross(R.col(1));
  Eigen::Isometry3d g = Eigen::Isometry3d::Identity();
  g.linear() = R;
  g.translation() = Eigen::Vector3d(x, y, top);
  return g;
}

// Centre grasps first (four wrist angles), then rim grasps at 70 % and 90 % of the radius: a
// disc threaded onto a shaft cannot be held at its centre, and the wrist above the gripper
// needs room beside the shaft.
std::vector<Eigen::Isometry3d> grasp_candidates(double top, double radius) {
  std::vector<Eigen::Isometry3d> out;
  for (int k = 0; k < 4; ++k) out.push_back(grasp_in_part(0, 0, top, k * M_PI / 2));
  for (double f : {0.7, 0.9}) {
    for (int k = 0; k < 4; ++k) {
      const double a = k * M_PI / 2;
      out.push_back(grasp_in_part(f * radius * std::cos(a), f * radius * std::sin(a), top, a));
    }
  }
  return out;
}

struct Stage {
  int rank = -1;  // how far a candidate got; the deepest failure is reported
  MotionResult result;
};

}  // namespace

// The five motions for one grasp. Leaves the scene in an arbitrary state; the caller resets it.
class TransferAttempt {
 public:
  TransferAttempt(const safety::RobotModel& robot, CellScene& scene, const MotionConfig& config,
                  MotionPlanner& planner, const MotionPlanner::Impl& impl)
      : robot_(robot), scene_(scene), config_(config), planner_(planner), impl_(impl) {}

  Stage run(const TransferRequest& req, const Eigen::Vector3d& dir, const Eigen::Isometry3d& g,
            TransferPlan* out);

 private:
  // Straight tool translation by `delta` (cell frame) from q_from, IK every check step.
  MotionResult straight(const JointArray& q_from, const Eigen::Vector3d& delta, bool tolerant,
                        std::vector<JointArray>* line);
  Stage fail(int rank, MotionResult r) { return {rank, std::move(r)}; }

  const safety::RobotModel& robot_;
  CellScene& scene_;
  const MotionConfig& config_;
  MotionPlanner& planner_;
  const MotionPlanner::Impl& impl_;
};

MotionResult TransferAttempt::straight(const JointArray& q_from, const Eigen::Vector3d& delta,
                                       bool tolerant, std::vector<JointArray>* line) {
  const Eigen::Isometry3d start = scene_.tool_pose(q_from);
  const auto steps =
      static_cast<int>(std::max(1.0, std::ceil(delta.norm() / config_.check_step_m)));
  const detail::IkParams params{config_.ik_max_iterations, config_.ik_damping,
                                config_.ik_tolerance_m, config_.ik_tolerance_rad};
  *line = {q_from};
  ContactReport hit;
  for (int k = 1; k <= steps; ++k) {
    Eigen::Isometry3d target = start;
    target.translation() += delta * (static_cast<double>(k) / steps);
    JointArray q{};
    if (!detail::ik_from_seed(robot_, target, line->back(), params, &q) ||
        detail::joint_distance(robot_, q, line->back()) > 0.2) {
      return {MotionError::kStraightBlocked,
              "the straight tool motion leaves the reachable or "
              "continuous workspace at step " +
                  std::to_string(k)};
    }
    if (!impl_.segment_free(robot_, scene_, line->back(), q, tolerant, config_.check_step_m,
                            &hit)) {
      return {MotionError::kStraightBlocked, "straight tool motion: " + describe(hit)};
    }
    line->push_back(q);
  }
  return {};
}

Stage TransferAttempt::run(const TransferRequest& req, const Eigen::Vector3d& dir,
                           const Eigen::Isometry3d& g, TransferPlan* out) {
  std::string err;
  Eigen::Isometry3d assembled;
  (void)scene_.assembled_pose(req.part, &assembled);  // the part name was validated
  const Eigen::Isometry3d grasp = req.part_pose_cp2 * g;
  const Eigen::Isometry3d place = assembled * g;
  const Eigen::Vector3d down_grasp = grasp.linear().col(0);  // tool approach axis
  const Eigen::Vector3d down_place = place.linear().col(0);
  Eigen::Isometry3d pre_grasp = grasp;
  pre_grasp.translation() -= config_.approach_m * down_grasp;

  // 1 q_start -> pre-grasp.
  JointArray q_pre_grasp{};
  MotionResult r = planner_.solve_ik(pre_grasp, req.q_start, true, &q_pre_grasp);
  if (!r.ok()) return fail(0, {r.error, "pre-grasp: " + r.reason});
  std::vector<JointArray> m1, m2, lift, m3, m4, retreat, m5;
  r = detail::connect(robot_, scene_, config_, impl_, req.q_start, q_pre_grasp, &m1);
  if (!r.ok()) return fail(1, {r.error, "move to pre-grasp: " + r.reason});
  // 2 pick: straight down onto the part.
  r = straight(q_pre_grasp, config_.approach_m * down_grasp, false, &m2);
  if (!r.ok()) return fail(2, {r.error, "pick descent: " + r.reason});
  // The gripper closes: the part leaves CP2 and moves with the tool.
  if (!scene_.set_part_at_cp2("", Eigen::Isometry3d::Identity(), &err) ||
      !scene_.attach(req.part, g.inverse(), &err)) {
    return fail(2, {MotionError::kBadInput, err});
  }
  out->held_extent_m = scene_.held_extent_m();
  r = straight(m2.back(), -config_.approach_m * down_grasp, true, &lift);
  if (!r.ok()) return fail(3, {r.error, "lift off CP2: " + r.reason});
  // 4 place: the pre-place clears the assembly's top along `dir` (insertion_clearance_m) by a
  // centimetre, and is at least insertion_m back; a straight insertion along `dir` follows.
  // When that posture is out of reach, one half-length further back is tried.
  const double clear = std::max(config_.insertion_m,
                                scene_.insertion_clearance_m(req.part, req.assembled, dir) + 0.01);
  MotionResult place_fail{MotionError::kUnreachable, "no pre-place posture"};
  JointArray q_pre_place{};
  bool have_pre_place = false;
  for (double len : {clear, 1.5 * clear}) {
    if (have_pre_place) break;
    Eigen::Isometry3d pre_place = place;
    pre_place.translation() -= len * dir;
    r = planner_.solve_ik(pre_place, lift.back(), true, &q_pre_place);
    if (!r.ok()) {
      place_fail = {r.error, "pre-place: " + r.reason};
      continue;
    }
    r = straight(q_pre_place, len * dir, true, &m4);
    if (!r.ok()) {
      place_fail = {r.error, "insertion: " + r.reason};
      continue;
    }
    have_pre_place = true;
  }
  if (!have_pre_place) return fail(4, place_fail);
  // 3 transfer: lift end -> pre-place with the part in the gripper.
  r = detail::connect(robot_, scene_, config_, impl_, lift.back(), q_pre_place, &m3);
  if (!r.ok()) return fail(5, {r.error, "transfer: " + r.reason});
  // The gripper opens: the part joins the assembly.
  std::vector<std::string> now_assembled = req.assembled;
  now_assembled.push_back(req.part);
  if (!scene_.attach("", Eigen::Isometry3d::Identity(), &err) ||
      !scene_.set_assembled(now_assembled, &err)) {
    return fail(5, {MotionError::kBadInput, err});
  }
  // 5 retreat up the tool axis, then home.
  r = straight(m4.back(), -config_.approach_m * down_place, false, &retreat);
  if (!r.ok()) return fail(6, {r.error, "retreat: " + r.reason});
  if (req.return_home) {
    r = detail::connect(robot_, scene_, config_, impl_, retreat.back(), scene_.layout().home_q_rad,
                        &m5);
    if (!r.ok()) return fail(7, {r.error, "return home: " + r.reason});
  }

  // Timing: every job starts and ends at rest (the controller runs jobs one after another).
  const TimingConfig& tc = config_.timing;
  TimedPath p1, p2, p3a, p3b, p4, p5a, p5b;
  bool ok = time_polyline(robot_, m1, tc, &p1) && time_dense_polyline(robot_, m2, tc, &p2) &&
            time_dense_polyline(robot_, lift, tc, &p3a) && time_polyline(robot_, m3, tc, &p3b) &&
            time_dense_polyline(robot_, m4, tc, &p4) &&
            time_dense_polyline(robot_, retreat, tc, &p5a) &&
            (m5.empty() || time_polyline(robot_, m5, tc, &p5b));
  if (!ok) return fail(8, {MotionError::kBadInput, "timing config out of range"});
  p3a.append(p3b);
  p5a.append(p5b);
  out->path = TimedPath{};
  out->job_end_s.clear();
  for (const TimedPath* p : {&p1, &p2, &p3a, &p4, &p5a}) {
    out->path.append(*p);
    out->job_end_s.push_back(out->path.duration_s());
  }
  const hw::JobType types[5] = {hw::JobType::kMove, hw::JobType::kPick, hw::JobType::kMove,
                                hw::JobType::kPlace, hw::JobType::kMove};
  out->jobs.clear();
  double t0 = 0;
  for (std::size_t i = 0; i < 5; ++i) {
    const std::string part = types[i] == hw::JobType::kMove ? std::string() : req.part;
    out->jobs.push_back(planner_.make_job(out->path, t0, out->job_end_s[i], types[i], part,
                                          config_.first_job_id + static_cast<std::uint32_t>(i)));
    t0 = out->job_end_s[i];
  }
  out->grasp_tool = grasp;
  out->place_tool = place;
  return {9, {}};
}

MotionResult MotionPlanner::plan_transfer(const TransferRequest& req, TransferPlan* out) {
  const auto t_start = std::chrono::steady_clock::now();
  *out = TransferPlan{};
  std::string err;
  double top = 0, radius = 0;
  if (!scene_.part_top_z(req.part, &top) || !scene_.part_radius(req.part, &radius)) {
    return {MotionError::kBadInput, "unknown part '" + req.part + "'"};
  }
  if (!req.part_pose_cp2.matrix().allFinite() || !req.insertion_direction.allFinite() ||
      !(req.insertion_direction.norm() > 1e-9)) {
    return {MotionError::kBadInput, "CP2 pose or insertion direction not finite (or zero)"};
  }
  if (!detail::within_limits(robot_, req.q_start)) {
    return {MotionError::kStartOutsideLimits,
            "start posture outside the joint limits (or not finite)"};
  }
  const auto reset_scene = [&]() {
    return scene_.attach("", Eigen::Isometry3d::Identity(), &err) &&
           scene_.set_assembled(req.assembled, &err) &&
           scene_.set_part_at_cp2(req.part, req.part_pose_cp2, &err);
  };
  if (!reset_scene()) return {MotionError::kBadInput, err};
  ContactReport hit;
  if (scene_.in_collision(req.q_start, &hit)) {
    return {MotionError::kStartInCollision, "start posture: " + describe(hit)};
  }
  const Eigen::Vector3d dir = req.insertion_direction.normalized();
  TransferAttempt attempt(robot_, scene_, config_, *this, *impl_);
  Stage best;
  for (const Eigen::Isometry3d& g : grasp_candidates(top, radius)) {
    if (!reset_scene()) return {MotionError::kBadInput, err};
    Stage s = attempt.run(req, dir, g, out);
    if (s.result.ok()) {
      (void)reset_scene();
      out->planning_time_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
      return {};
    }
    if (s.rank > best.rank) best = s;
  }
  (void)reset_scene();
  *out = TransferPlan{};
  return best.result;
}

}  // namespace hybridcell::motion
