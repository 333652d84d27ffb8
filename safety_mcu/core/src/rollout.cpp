#include "hybridcell/safety/rollout.hpp"

#include <algorithm>
#include <cmath>

namespace hybridcell::safety {
namespace {

// Highest position a joint can reach by time t: accelerate at +a (capped at the larger of vmax
// and the current speed) during the reaction time tr, then brake to standstill at tr + tb, the
// braking time all joints share (common_braking_s). A path-synchronous stop (KR C4 STOP 1 and 2)
// slows every joint in proportion, so a joint at speed v brakes at v / tb, never harder than
// its own d: the travel is max(v^2 / 2d, v tb / 2), the larger of independent and common-time
// braking. Braking of a joint that still moves the other way is assumed instantaneous, which
// can only raise this bound.
double reach_max(double q, double v0, double a, double vmax, double d, double tr, double tb,
                 double t) {
  const double vcap = std::max(vmax, v0);
  const auto accel_phase = [&](double tt, double* v) {
    const double t1 = std::clamp((vcap - v0) / a, 0.0, tt);
    *v = std::min(v0 + a * tt, vcap);
    return q + v0 * t1 + 0.5 * a * t1 * t1 + vcap * (tt - t1);
  };
  double v = 0;
  if (t <= tr) return accel_phase(t, &v);
  const double xr = accel_phase(tr, &v);
  if (v <= 0) return xr;
  const double dec = tb > 0 ? std::min(d, v / tb) : d;
  const double tau = std::min(t - tr, v / dec);
  return xr + v * tau - 0.5 * dec * tau * tau;
}

double total_reaction_s(const RobotModel& m, const RolloutConfig& c) {
  return m.reaction_time_s + c.extra_reaction_s;
}

// Largest speed magnitude joint j can have when braking begins (after the reaction time).
double speed_after_reaction(const JointModel& jm, double v0, double tr) {
  return std::min(std::abs(v0) + jm.max_accel_rad_s2 * tr,
                  std::max(jm.max_speed_rad_s, std::abs(v0)));
}

// Time from the start of braking to standstill, shared by all joints (s): braking_time_s at
// the speeds the joints can have when braking begins.
double common_braking_s(const RobotModel& m, const RobotState& s, double tr) {
  JointVector v{};
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    v[j] = speed_after_reaction(m.joints[j], s.qd[j], tr);
  }
  return braking_time_s(m, v);
}

// Path times of the plan the measured state is consistent with. The controller drives the
// planned path at a path rate in [0, 1] (override ramps, path-maintaining STOP 1/2 braking): its
// posture is the plan's posture at some path time t and its velocity lambda x the planned one.
// Every such t within [now - lag, now + lead] counts; the earliest and latest bound them.
struct PlanMatch {
  bool position = false;  // some posture of the window is within plan_tolerance_rad
  bool found = false;     // ... with a consistent velocity
  double first_us = 0, last_us = 0;
  double rate_min = 1;  // the least path rate consistent with the velocity at a match
};

void add_match(double t0_us, double t1_us, double rate_lo, PlanMatch* m) {
  m->rate_min = m->found ? std::min(m->rate_min, rate_lo) : rate_lo;
  if (!m->found) {
    m->found = true;
    m->first_us = t0_us;
    m->last_us = t1_us;
    return;
  }
  m->first_us = std::min(m->first_us, t0_us);
  m->last_us = std::max(m->last_us, t1_us);
}

// The least lambda in [0, 1] with |qd_j - lambda v_j| <= tolerance for every joint (a segment
// velocity_consistent accepted, so one exists): the slowest the robot can be driving it.
double least_consistent_rate(const RolloutConfig& c, const RobotState& s, const double* v,
                             std::size_t n) {
  double lo = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (std::abs(v[j]) < 1e-12) continue;
    const double a = (s.qd[j] - c.plan_velocity_tolerance_rad_s) / v[j];
    const double b = (s.qd[j] + c.plan_velocity_tolerance_rad_s) / v[j];
    lo = std::max(lo, std::min(a, b));
  }
  return std::min(lo, 1.0);
}

bool velocity_consistent(const RolloutConfig& c, const RobotState& s, const double* v,
                         std::size_t n) {
  double vv = 0, qv = 0;
  for (std::size_t j = 0; j < n; ++j) {
    vv += v[j] * v[j];
    qv += s.qd[j] * v[j];
  }
  const double lambda = vv > 0 ? std::clamp(qv / vv, 0.0, 1.0) : 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    if (std::abs(s.qd[j] - lambda * v[j]) > c.plan_velocity_tolerance_rad_s) return false;
  }
  return true;
}

PlanMatch match_plan(const RobotModel& m, const RolloutConfig& c, const RobotState& s,
                     const protocol::RobotPlan& p, std::uint64_t now_us) {
  const std::size_t n = m.joint_count;
  const double w0 = static_cast<double>(now_us) - c.plan_max_lag_s * 1e6;
  const double w1 = static_cast<double>(now_us) + c.plan_max_lead_s * 1e6;
  const double tol = c.plan_tolerance_rad;
  const double zero[kMaxRobotJoints] = {};
  PlanMatch out;
  const auto at_rest = [&](const protocol::Waypoint& w) {
    for (std::size_t j = 0; j < n; ++j) {
      if (std::abs(static_cast<double>(w.q[j]) - s.q[j]) > tol) return false;
    }
    return true;
  };
  // Before the first waypoint the plan holds still; from anywhere in the hold the robot's future
  // is covered from the hold's end, so only that end counts.
  const double first = static_cast<double>(p.start_time_us + p.waypoints[0].t_offset_us);
  if (w0 <= first && at_rest(p.waypoints[0])) {
    out.position = true;
    if (velocity_consistent(c, s, zero, n)) {
      add_match(std::min(first, w1), std::min(first, w1), 0.0, &out);
    }
  }
  for (std::size_t w = 1; w < p.waypoint_count; ++w) {
    const double t0 = static_cast<double>(p.start_time_us + p.waypoints[w - 1].t_offset_us);
    const double t1 = static_cast<double>(p.start_time_us + p.waypoints[w].t_offset_us);
    if (!(t1 > t0) || t1 < w0 || t0 > w1) continue;
    // u in [0, 1] along the segment; each joint's tolerance band cuts an interval of u.
    double lo = std::max(0.0, (w0 - t0) / (t1 - t0));
    double hi = std::min(1.0, (w1 - t0) / (t1 - t0));
    double v[kMaxRobotJoints] = {};
    for (std::size_t j = 0; j < n && lo <= hi; ++j) {
      const double a = p.waypoints[w - 1].q[j];
      const double d = static_cast<double>(p.waypoints[w].q[j]) - a;
      v[j] = d / ((t1 - t0) * 1e-6);
      if (std::abs(d) < 1e-12) {
        if (std::abs(a - s.q[j]) > tol) hi = -1;
        continue;
      }
      const double ua = (s.q[j] - tol - a) / d, ub = (s.q[j] + tol - a) / d;
      lo = std::max(lo, std::min(ua, ub));
      hi = std::min(hi, std::max(ua, ub));
    }
    if (lo > hi) continue;
    out.position = true;
    if (velocity_consistent(c, s, v, n)) {
      add_match(t0 + lo * (t1 - t0), t0 + hi * (t1 - t0), least_consistent_rate(c, s, v, n), &out);
    }
  }
  const double last =
      static_cast<double>(p.start_time_us + p.waypoints[p.waypoint_count - 1].t_offset_us);
  if (w1 >= last && at_rest(p.waypoints[p.waypoint_count - 1])) {
    out.position = true;
    if (velocity_consistent(c, s, zero, n)) add_match(std::max(last, w0), w1, 0.0, &out);
  }
  return out;
}

PlanVerdict plan_verdict(const RobotModel& m, const RolloutConfig& c, const RobotState& s,
                         const PlanInput& in, std::uint64_t now_us, double horizon_s,
                         double* from_us, double* to_us, double* rate_min) {
  const protocol::RobotPlan& p = in.plan;
  if (!in.present || p.joint_count != m.joint_count || p.waypoint_count == 0 ||
      p.waypoint_count > protocol::kMaxWaypoints) {
    return PlanVerdict::kAbsent;
  }
  // A state measured before the plan arrived (a tolerated link error: the roll-out starts at
  // the state's time) is judged against the plan all the same; only age counts.
  if (now_us > in.received_us &&
      static_cast<double>(now_us - in.received_us) > c.plan_max_age_s * 1e6) {
    return PlanVerdict::kStale;
  }
  const double first_us = static_cast<double>(p.start_time_us + p.waypoints[0].t_offset_us);
  if (first_us > static_cast<double>(now_us) + c.plan_max_lead_s * 1e6) return PlanVerdict::kFuture;
  const PlanMatch match = match_plan(m, c, s, p, now_us);
  if (!match.position) return PlanVerdict::kPosition;
  if (!match.found) return PlanVerdict::kVelocity;
  *from_us = match.first_us;
  *to_us = match.last_us + horizon_s * 1e6;
  *rate_min = match.rate_min;
  // Beyond its last waypoint a plan would say "holds still"; only a plan that says so
  // explicitly (its last waypoint at or after the roll-out's end) may be read that way.
  const double last =
      static_cast<double>(p.start_time_us + p.waypoints[p.waypoint_count - 1].t_offset_us);
  if (last < *to_us) return PlanVerdict::kShort;
  // Every planned segment the roll-out touches must be one the robot can actually drive.
  for (std::size_t w = 1; w < p.waypoint_count; ++w) {
    const double t0 = static_cast<double>(p.start_time_us + p.waypoints[w - 1].t_offset_us);
    const double t1 = static_cast<double>(p.start_time_us + p.waypoints[w].t_offset_us);
    if (t1 <= *from_us || t0 >= *to_us) continue;
    const double dt = (t1 - t0) * 1e-6;
    if (!(dt > 0)) return PlanVerdict::kSpeed;
    for (std::size_t j = 0; j < m.joint_count; ++j) {
      const double v = std::abs(static_cast<double>(p.waypoints[w].q[j]) -
                                static_cast<double>(p.waypoints[w - 1].q[j])) /
                       dt;
      if (v > m.joints[j].max_speed_rad_s * c.plan_speed_margin) return PlanVerdict::kSpeed;
    }
  }
  return PlanVerdict::kUsed;
}

}  // namespace

const char* to_string(PlanVerdict v) {
  switch (v) {
    case PlanVerdict::kUsed: return "used";
    case PlanVerdict::kAbsent: return "absent";
    case PlanVerdict::kStale: return "stale";
    case PlanVerdict::kPosition: return "position";
    case PlanVerdict::kVelocity: return "velocity";
    case PlanVerdict::kSpeed: return "speed";
    case PlanVerdict::kShort: return "short";
    case PlanVerdict::kFuture: return "future";
  }
  return "?";
}

namespace {

void worst_case_rollout(const RobotModel& m, const RolloutConfig& c, const RobotState& s,
                        double tb, Rollout* out) {
  const double tr = total_reaction_s(m, c);
  const std::size_t n = m.joint_count;
  const std::size_t count = out->interval_count;
  for (std::size_t k = 0; k < count; ++k) {
    const double t0 = out->horizon_s * static_cast<double>(k) / static_cast<double>(count);
    const double t1 = out->horizon_s * static_cast<double>(k + 1) / static_cast<double>(count);
    RolloutInterval& iv = out->intervals[k];
    iv.from = iv.to = static_cast<std::uint8_t>(k);
    JointVector& centre = out->postures[k];
    centre = JointVector{};
    iv.pad_rad = JointVector{};
    for (std::size_t j = 0; j < n; ++j) {
      const JointModel& jm = m.joints[j];
      const double a = jm.max_accel_rad_s2, d = jm.max_decel_rad_s2, v = jm.max_speed_rad_s;
      // Reach extremes are monotone after the reaction time and have no interior maximum
      // before it, so the interval's extremes are at its end points.
      const double hi = std::max(reach_max(s.q[j], s.qd[j], a, v, d, tr, tb, t0),
                                 reach_max(s.q[j], s.qd[j], a, v, d, tr, tb, t1));
      const double lo = -std::max(reach_max(-s.q[j], -s.qd[j], a, v, d, tr, tb, t0),
                                  reach_max(-s.q[j], -s.qd[j], a, v, d, tr, tb, t1));
      centre[j] = 0.5 * (hi + lo);
      iv.pad_rad[j] = 0.5 * (hi - lo);
    }
  }
  out->posture_count = count;
}

// Postures of the plan over the path times [from_us, to_us] (see match_plan) in `count`
// equal steps, as intervals first .. first + count - 1 (posture `first` is sampled too).
void plan_intervals(const RobotModel& m, const RolloutConfig& c, const PlanInput& in,
                    double from_us, double to_us, std::size_t first, std::size_t count,
                    Rollout* out) {
  const std::size_t n = m.joint_count;
  const protocol::RobotPlan& p = in.plan;
  // The last posture sits exactly at to_us: speed scaling compares path times with it.
  const auto time_at = [&](std::size_t k) {
    return k == count
               ? to_us
               : from_us + (to_us - from_us) * static_cast<double>(k) / static_cast<double>(count);
  };
  JointVector qd{};
  for (std::size_t k = 0; k <= count; ++k) {
    const double t = std::max(time_at(k), 0.0);
    (void)sample_plan(p, n, static_cast<std::uint64_t>(std::llround(t)), &out->postures[first + k],
                      &qd);  // usability was checked
    out->posture_time_us[first + k] = time_at(k);
  }
  out->posture_count = first + count + 1;
  const double tr = total_reaction_s(m, c);
  for (std::size_t k = 0; k < count; ++k) {
    RolloutInterval& iv = out->intervals[first + k];
    iv.from = static_cast<std::uint8_t>(first + k);
    iv.to = static_cast<std::uint8_t>(first + k + 1);
    iv.pad_rad = JointVector{};
    // The robot follows the plan within plan_tolerance_rad (checked by the match). The deviation
    // it could gain until the stop takes effect (full acceleration for T_r, issue 19 §2) is
    // added only with plan_deviation_by_acceleration: the shipped cells' worker waits where the
    // narrower band clears, and the wider one stalls the full assembly (docs/safety.md).
    for (std::size_t j = 0; j < n; ++j) {
      const double a = m.joints[j].max_accel_rad_s2;
      iv.pad_rad[j] = c.plan_tolerance_rad;
      if (c.plan_deviation_by_acceleration) {
        iv.pad_rad[j] += c.plan_velocity_tolerance_rad_s * tr + 0.5 * a * tr * tr;
      }
    }
    // A waypoint inside the interval bends the joint path away from the straight segment; on
    // a piecewise-linear path the largest deviation is at a waypoint, so widening the pad by
    // it keeps every planned posture of the interval covered.
    const double a_us = time_at(k);
    const double b_us = time_at(k + 1);
    const JointVector& qa = out->postures[first + k];
    const JointVector& qb = out->postures[first + k + 1];
    for (std::size_t w = 0; w < p.waypoint_count; ++w) {
      const double tw = static_cast<double>(p.start_time_us + p.waypoints[w].t_offset_us);
      if (tw <= a_us || tw >= b_us) continue;
      const double u = (tw - a_us) / (b_us - a_us);
      for (std::size_t j = 0; j < n; ++j) {
        const double chord = qa[j] + u * (qb[j] - qa[j]);
        iv.pad_rad[j] += std::abs(static_cast<double>(p.waypoints[w].q[j]) - chord);
      }
    }
  }
}

}  // namespace

double braking_time_s(const RobotModel& m, const JointVector& speed) {
  double tb = 0;
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    const JointModel& jm = m.joints[j];
    const double v = std::abs(speed[j]);
    tb = std::max(tb, v / jm.max_decel_rad_s2);
    const double table =
        table_stopping_time_s(m.stopping, j, v / jm.max_speed_rad_s, m.reaction_time_s);
    tb = std::max(tb, table - m.reaction_time_s);
  }
  return tb;
}

double stopping_horizon_s(const RobotModel& m, const RolloutConfig& c, const RobotState& s) {
  const double tr = total_reaction_s(m, c);
  return std::max(tr + common_braking_s(m, s, tr), c.min_horizon_s);
}

bool sample_plan(const protocol::RobotPlan& p, std::size_t joint_count, std::uint64_t t_us,
                 JointVector* q, JointVector* qd) {
  if (p.waypoint_count == 0 || p.waypoint_count > protocol::kMaxWaypoints ||
      p.joint_count != joint_count) {
    return false;
  }
  *qd = JointVector{};
  const auto set_q = [&](const protocol::Waypoint& w) {
    for (std::size_t j = 0; j < joint_count; ++j) (*q)[j] = static_cast<double>(w.q[j]);
  };
  const std::uint64_t first = p.start_time_us + p.waypoints[0].t_offset_us;
  if (t_us <= first) {
    set_q(p.waypoints[0]);
    return true;
  }
  for (std::size_t w = 1; w < p.waypoint_count; ++w) {
    const std::uint64_t t0 = p.start_time_us + p.waypoints[w - 1].t_offset_us;
    const std::uint64_t t1 = p.start_time_us + p.waypoints[w].t_offset_us;
    if (t_us > t1 || t1 <= t0) continue;
    const double dt = static_cast<double>(t1 - t0) * 1e-6;
    const double u = static_cast<double>(t_us - t0) * 1e-6 / dt;
    for (std::size_t j = 0; j < joint_count; ++j) {
      const double a = p.waypoints[w - 1].q[j], b = p.waypoints[w].q[j];
      (*q)[j] = a + u * (b - a);
      (*qd)[j] = (b - a) / dt;
    }
    return true;
  }
  set_q(p.waypoints[p.waypoint_count - 1]);
  return true;
}

void compute_rollout(const RobotModel& model, const RolloutConfig& config, const RobotState& s,
                     const PlanInput& plan, std::uint64_t now_us, Rollout* out) {
  const double tr = total_reaction_s(model, config);
  const double tb = common_braking_s(model, s, tr);
  out->horizon_s = std::max(tr + tb, config.min_horizon_s);
  out->interval_count = std::clamp<std::size_t>(config.intervals, 1, kMaxRolloutIntervals);
  double from_us = 0, to_us = 0, rate_min = 0;
  out->plan_verdict =
      plan_verdict(model, config, s, plan, now_us, out->horizon_s, &from_us, &to_us, &rate_min);
  if (out->plan_verdict == PlanVerdict::kUsed) {
    out->source = RolloutSource::kPlan;
    out->plan_from_us = from_us;
    out->plan_to_us = to_us;
    out->plan_last_us = to_us - out->horizon_s * 1e6;
    out->plan_rate_min = rate_min;
    plan_intervals(model, config, plan, from_us, to_us, 0, out->interval_count, out);
  } else {
    out->source = RolloutSource::kWorstCase;
    worst_case_rollout(model, config, s, tb, out);
  }
  out->stop_interval_count = out->interval_count;
}

std::size_t extend_plan_rollout(const RobotModel& model, const RolloutConfig& config,
                                const PlanInput& plan, double to_us, std::size_t count,
                                Rollout* out) {
  if (out->source != RolloutSource::kPlan) return 0;
  const protocol::RobotPlan& p = plan.plan;
  const double from_us = out->posture_time_us[out->interval_count];
  count = std::min(count, kMaxRolloutIntervals - out->interval_count);
  // Beyond its last waypoint the plan says nothing, and a segment faster than the robot can
  // drive is no plan: the extension ends before either.
  const double last =
      static_cast<double>(p.start_time_us + p.waypoints[p.waypoint_count - 1].t_offset_us);
  to_us = std::min(to_us, last);
  for (std::size_t w = 1; w < p.waypoint_count; ++w) {
    const double t0 = static_cast<double>(p.start_time_us + p.waypoints[w - 1].t_offset_us);
    const double t1 = static_cast<double>(p.start_time_us + p.waypoints[w].t_offset_us);
    if (t1 <= from_us || t0 >= to_us) continue;
    const double dt = (t1 - t0) * 1e-6;
    bool fast = !(dt > 0);
    for (std::size_t j = 0; j < model.joint_count && !fast; ++j) {
      const double v = std::abs(static_cast<double>(p.waypoints[w].q[j]) -
                                static_cast<double>(p.waypoints[w - 1].q[j])) /
                       dt;
      fast = v > model.joints[j].max_speed_rad_s * config.plan_speed_margin;
    }
    if (fast) to_us = std::min(to_us, t0);
  }
  if (count == 0 || !(to_us > from_us)) return 0;
  plan_intervals(model, config, plan, from_us, to_us, out->interval_count, count, out);
  out->interval_count += count;
  return count;
}

}  // namespace hybridcell::safety
