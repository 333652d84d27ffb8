// Checks (a) and (b) of safety_checks.hpp over a trace and a truth log.
#include "hybridcell/verify/safety_checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "body_geometry.hpp"
#include "hybridcell/safety/kinematics.hpp"
#include "hybridcell/verify/braking_evidence.hpp"

namespace hybridcell::verify {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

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

struct Window {
  std::size_t last = 0;  // last sample of the window (inclusive)
  double horizon_s = 0;  // H
  bool truncated = false;
};

// [t_i, t_i + H] of (a): to the robot's rest or the cap, whichever comes first.
Window window_of(const std::vector<KukaSample>& ks, const TraceMotion& m, std::size_t i,
                 double cap_s) {
  const std::size_t n = ks.size();
  const double t = ks[i].t_s;
  const double t_rest = m.rest_at[i] < n ? ks[m.rest_at[i]].t_s : kInf;
  const double t_end = std::min(t_rest, t + cap_s);
  Window w;
  if (t_end > ks.back().t_s) {
    w.truncated = true;
    w.last = n - 1;
    w.horizon_s = ks.back().t_s - t;
    return w;
  }
  const auto it = std::lower_bound(ks.begin() + static_cast<std::ptrdiff_t>(i), ks.end(), t_end,
                                   [](const KukaSample& s, double v) { return s.t_s < v; });
  w.last = static_cast<std::size_t>(it - ks.begin());
  w.horizon_s = t_end - t;
  return w;
}

// Smallest gap between `body` and the links that move in the window, at the recorded postures
// i..last, each less half the link travel to its neighbours inside the window; `bound` as in
// body_robot_gap. A link that does not move in the window cannot reach anyone.
double window_gap(const Body& body, const std::vector<safety::RobotPose>& poses,
                  const TraceMotion& m, std::size_t i, std::size_t last, double bound) {
  std::uint32_t links = 0;
  for (std::size_t k = i; k <= last; ++k) links |= m.moving_links[k];
  double best = bound;
  for (std::size_t k = i; k <= last; ++k) {
    const double before = k > i ? m.travel_m[k - 1] : 0.0;
    const double after = k < last ? m.travel_m[k] : 0.0;
    const double half = 0.5 * std::max(before, after);
    best = lower_gap(best, body_robot_gap(body, poses[k], best + half, links), half);
  }
  return best;
}

}  // namespace

double lower_gap(double best, double gap_at_cap, double half) {
  if (gap_at_cap >= best + half) return best;
  return std::min(best, gap_at_cap - half);
}

double approach_distance_m(const VerifyConfig& c, double horizon_s) {
  const double near = c.approach_speed_near_m_s * horizon_s;
  if (near <= c.approach_transition_m) return near;
  return std::max(c.approach_transition_m, c.approach_speed_m_s * horizon_s);
}

VerifyResult verify_safety(const safety::RobotModel& robot, const VerifyConfig& cfg,
                           const TruthLog& truth, const KukaTrace& trace) {
  VerifyResult res;
  std::map<std::uint32_t, PersonTruth> people;
  for (const TruthSample& s : truth.samples) people[s.person].samples.push_back(&s);

  const std::vector<KukaSample>& ks = trace.samples;
  std::vector<safety::RobotPose> poses(ks.size());
  for (std::size_t i = 0; i < ks.size(); ++i) safety::forward_kinematics(robot, ks[i].q, &poses[i]);
  const TraceMotion motion = trace_motion(robot, trace, cfg.rest_speed_rad_s);
  const BrakingEvidence evidence = braking_evidence(trace, motion);
  res.stops = evidence.episodes.size();
  res.slowest_stop_s = evidence.slowest_stop_s;

  Body body;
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
      add_violation(&res, {'g', t, t, 0, 0, 0, "no truth sample within the allowed gap"});
      continue;
    }
    if (!any) {
      ++res.outside;
      continue;
    }
    ++res.covered;
    body.close();
    const double d_true = body_robot_gap(body, poses[i], kInf);
    res.min_distance_m = std::min(res.min_distance_m, d_true);
    if (!motion.moving[i]) continue;  // at rest: nothing to reach before rest
    ++res.moving;
    if (d_true < res.min_distance_moving_m) {
      res.min_distance_moving_m = d_true;
      res.min_distance_moving_t_s = t;
    }
    if (d_true <= 0)
      add_violation(&res, {'b', t, t, d_true, 0, 0, "robot moving while touching the body"});

    const double cap = cfg.reaction_s + evidence.stopping_bound_s(motion.speed_frac[i]);
    const Window w = window_of(ks, motion, i, cap);
    const double required = approach_distance_m(cfg, w.horizon_s) + cfg.margin_m;
    const double bound = w.truncated ? required : required + std::max(0.0, res.worst_margin_a_m);
    const double d_window = window_gap(body, poses, motion, i, w.last, bound);
    const bool violated = d_window < required;
    if (w.truncated && !violated) {
      ++res.truncated;
      continue;
    }
    ++res.judged_a;
    if (d_window - required < res.worst_margin_a_m) {
      res.worst_margin_a_m = d_window - required;
      res.worst_margin_a_t_s = t;
      res.worst_margin_a_horizon_s = w.horizon_s;
    }
    if (violated) {
      add_violation(&res, {'a', t, t, d_window, required, w.horizon_s,
                           "body within reach of the robot's motion before it came to rest"});
    }
  }
  return res;
}

}  // namespace hybridcell::verify
