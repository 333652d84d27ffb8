// Checks (a) and (b) of safety_checks.hpp over a trace and a truth log.
#include "hybridcell/verify/safety_checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "hybridcell/safety/geometry.hpp"
#include "hybridcell/safety/kinematics.hpp"
#include "hybridcell/safety/rollout.hpp"

namespace hybridcell::verify {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSweepStepM = 0.01;  // link-point travel between two swept postures, at most

struct PersonTruth {
  std::vector<const TruthSample*> samples;  // increasing t
};

// A body capsule with its bounding sphere, for culling.
struct Piece {
  Eigen::Vector3d a, b, mid;
  double r = 0, reach = 0;
};

enum class Cover { kOk, kOutside, kGap };

// The person's body at t, linearly interpolated between the bracketing samples.
Cover body_at(const PersonTruth& p, double t, double max_gap_s, std::vector<Piece>* out) {
  const auto& s = p.samples;
  if (s.empty() || t < s.front()->t_s || t > s.back()->t_s) return Cover::kOutside;
  const auto it = std::lower_bound(s.begin(), s.end(), t,
                                   [](const TruthSample* x, double v) { return x->t_s < v; });
  const TruthSample* hi = *it;
  const TruthSample* lo = it == s.begin() ? hi : *(it - 1);
  if (hi->t_s - lo->t_s > max_gap_s) return Cover::kGap;
  const double span = hi->t_s - lo->t_s;
  const double w = span > 0 ? (t - lo->t_s) / span : 0.0;
  const bool same = lo->capsules.size() == hi->capsules.size();
  const TruthSample* only = w < 0.5 ? lo : hi;
  const std::size_t n = same ? lo->capsules.size() : only->capsules.size();
  for (std::size_t k = 0; k < n; ++k) {
    Piece pc;
    if (same) {
      const BodyCapsule& c0 = lo->capsules[k];
      const BodyCapsule& c1 = hi->capsules[k];
      pc.a = c0.a + w * (c1.a - c0.a);
      pc.b = c0.b + w * (c1.b - c0.b);
      pc.r = std::max(c0.radius_m, c1.radius_m);
    } else {
      pc.a = only->capsules[k].a;
      pc.b = only->capsules[k].b;
      pc.r = only->capsules[k].radius_m;
    }
    pc.mid = 0.5 * (pc.a + pc.b);
    pc.reach = 0.5 * (pc.b - pc.a).norm() + pc.r;
    out->push_back(pc);
  }
  return Cover::kOk;
}

// Smallest gap between the body and the posed links; `bound`: only values below it matter.
double body_robot_gap(const std::vector<Piece>& body, const safety::RobotPose& pose, double bound) {
  double best = bound;
  for (std::size_t l = 0; l < pose.capsule_count; ++l) {
    const safety::Capsule& c = pose.capsules[l];
    for (const Piece& p : body) {
      const double lb = safety::point_segment_distance(p.mid, c.a, c.b) - p.reach - c.radius;
      if (lb >= best) continue;
      best = std::min(best, capsule_gap(p.a, p.b, p.r, c.a, c.b, c.radius));
    }
  }
  return best;
}

// Gap between the body and the links swept over [t, t + horizon] at the measured joint speeds,
// less half the largest link-point travel between two sampled postures (so no posture between
// samples is closer than the result).
double swept_gap(const safety::RobotModel& robot, const KukaSample& s, double horizon_s,
                 const std::vector<Piece>& body, double gap_now) {
  double speed_sum = 0;
  for (std::size_t j = 0; j < s.joint_count; ++j) speed_sum += std::fabs(s.qd[j]);
  const double travel = robot.reach_m * speed_sum * horizon_s;  // bound on any link point
  if (travel <= 0) return gap_now;
  const auto steps =
      static_cast<std::size_t>(std::clamp(std::ceil(travel / kSweepStepM), 1.0, 64.0));
  const double step_travel = travel / static_cast<double>(steps);
  double best = gap_now + 0.5 * step_travel;
  safety::RobotPose pose;
  for (std::size_t n = 1; n <= steps; ++n) {
    const double tau = horizon_s * static_cast<double>(n) / static_cast<double>(steps);
    safety::JointVector q = s.q;
    for (std::size_t j = 0; j < s.joint_count; ++j) q[j] += s.qd[j] * tau;
    safety::forward_kinematics(robot, q, &pose);
    best = body_robot_gap(body, pose, best);
  }
  return best - 0.5 * step_travel;
}

safety::RobotState state_of(const KukaSample& s) {
  safety::RobotState r;
  r.joint_count = static_cast<std::uint8_t>(s.joint_count);
  r.q = s.q;
  r.qd = s.qd;
  r.stop = s.stop;
  return r;
}

void add_violation(VerifyResult* r, Violation v) {
  ++r->violation_count;
  r->violations_a += v.check == 'a';
  r->violations_b += v.check == 'b';
  r->violations_g += v.check == 'g';
  v.t_end_s = v.t_s;
  // One listed entry per episode: the same check again within 50 ms continues the last one.
  for (auto it = r->violations.rbegin(); it != r->violations.rend(); ++it) {
    if (it->check == v.check) {
      if (v.t_s - it->t_end_s < 0.05) {
        it->t_end_s = v.t_s;
        return;
      }
      break;
    }
  }
  if (r->violations.size() < kMaxListedViolations) r->violations.push_back(std::move(v));
}

}  // namespace

double capsule_gap(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double ra,
                   const Eigen::Vector3d& q0, const Eigen::Vector3d& q1, double rb) {
  // Closest points of two segments (clamped parameters, degenerate segments as points).
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kEps = 1e-12;
  double s = 0, t = 0;
  if (a <= kEps && e <= kEps) {
    return r.norm() - ra - rb;
  }
  if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm() - ra - rb;
}

VerifyResult verify_safety(const safety::RobotModel& robot, const VerifyConfig& cfg,
                           const TruthLog& truth, const KukaTrace& trace) {
  VerifyResult res;
  std::map<std::uint32_t, PersonTruth> people;
  for (const TruthSample& s : truth.samples) people[s.person].samples.push_back(&s);

  const std::vector<KukaSample>& ks = trace.samples;
  std::vector<safety::RobotPose> poses(ks.size());
  for (std::size_t i = 0; i < ks.size(); ++i) safety::forward_kinematics(robot, ks[i].q, &poses[i]);

  safety::RolloutConfig rollout;
  rollout.extra_reaction_s = cfg.extra_reaction_s;
  const double fixed_sep = cfg.intrusion_m + cfg.tracking_uncertainty_m + cfg.robot_uncertainty_m;

  std::vector<Piece> body;
  std::size_t k = 0;  // first sample at or after t + latency
  for (std::size_t i = 0; i < ks.size(); ++i) {
    ++res.instants;
    const double t = ks[i].t_s;
    body.clear();
    bool gap = false, any = false;
    for (const auto& [id, p] : people) {
      const Cover c = body_at(p, t, cfg.max_truth_gap_s, &body);
      gap = gap || c == Cover::kGap;
      any = any || c == Cover::kOk;
    }
    if (gap) {
      add_violation(&res, {'g', t, t, 0, 0, "no truth sample within the allowed gap"});
      continue;
    }
    while (k < ks.size() && ks[k].t_s < t + cfg.latency_s) ++k;
    if (!any) {
      ++res.outside;
      continue;
    }
    ++res.covered;
    const double d_true = body_robot_gap(body, poses[i], kInf);
    res.min_distance_m = std::min(res.min_distance_m, d_true);
    const bool moving = !at_rest(ks[i], cfg.rest_speed_rad_s);
    if (moving) {
      ++res.moving;
      if (d_true < res.min_distance_moving_m) {
        res.min_distance_moving_m = d_true;
        res.min_distance_moving_t_s = t;
      }
      if (d_true <= 0)
        add_violation(&res, {'b', t, t, d_true, 0, "robot moving while touching the body"});
    }

    if (k == ks.size()) continue;  // the trace ends before t + L: (a) cannot be judged here
    ++res.judged_a;
    const double t_stop = safety::stopping_horizon_s(robot, rollout, state_of(ks[i]));
    const double required = cfg.human_speed_m_s * (cfg.latency_s + t_stop) + fixed_sep;
    const double d_sweep = swept_gap(robot, ks[i], cfg.latency_s + t_stop, body, d_true);
    if (d_sweep < required) ++res.in_range;
    const bool stopping = controller_stopping(ks[k]) || at_rest(ks[k], cfg.rest_speed_rad_s);
    if (!stopping) {
      if (d_sweep - required < res.worst_margin_a_m) {
        res.worst_margin_a_m = d_sweep - required;
        res.worst_margin_a_t_s = t;
      }
      if (d_sweep < required) {
        add_violation(&res,
                      {'a', t, t, d_sweep, required,
                       "body within the required separation, robot not stopping by t + latency"});
      }
    }
  }
  return res;
}

}  // namespace hybridcell::verify
