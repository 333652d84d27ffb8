#include "hybridcell/safety/rollout.hpp"

#include <algorithm>
#include <cmath>

namespace hybridcell::safety {
namespace {

// Highest position a joint can reach by time t: accelerate at +a (capped at the larger of vmax
// and the current speed) during the reaction time tr, then brake at d. Braking of a joint that
// still moves the other way is assumed instantaneous, which can only raise this bound.
double reach_max(double q, double v0, double a, double vmax, double d, double tr, double t) {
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
  const double tau = std::min(t - tr, v / d);
  return xr + v * tau - 0.5 * d * tau * tau;
}

double total_reaction_s(const RobotModel& m, const RolloutConfig& c) {
  return m.reaction_time_s + c.extra_reaction_s;
}

PlanVerdict plan_verdict(const RobotModel& m, const RolloutConfig& c, const RobotState& s,
                 const PlanInput& in, std::uint64_t now_us, double horizon_s) {
  if (!in.present || in.plan.joint_count != m.joint_count || in.plan.waypoint_count == 0) {
    return PlanVerdict::kAbsent;
  }
  // A state measured before the plan arrived (a tolerated link error: the roll-out starts at
  // the state's time) is judged against the plan all the same; only age counts.
  if (now_us > in.received_us &&
      static_cast<double>(now_us - in.received_us) > c.plan_max_age_s * 1e6) {
    return PlanVerdict::kStale;
  }
  JointVector q{}, qd{};
  if (!sample_plan(in.plan, m.joint_count, now_us, &q, &qd)) return PlanVerdict::kAbsent;
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    if (std::abs(q[j] - s.q[j]) > c.plan_tolerance_rad) return PlanVerdict::kPosition;
  }
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    if (std::abs(qd[j] - s.qd[j]) > c.plan_velocity_tolerance_rad_s) return PlanVerdict::kVelocity;
  }
  // Every planned segment the horizon touches must be one the robot can actually drive.
  const std::uint64_t end_us = now_us + static_cast<std::uint64_t>(horizon_s * 1e6);
  const protocol::RobotPlan& p = in.plan;
  for (std::size_t w = 1; w < p.waypoint_count; ++w) {
    const std::uint64_t t0 = p.start_time_us + p.waypoints[w - 1].t_offset_us;
    const std::uint64_t t1 = p.start_time_us + p.waypoints[w].t_offset_us;
    if (t1 <= now_us || t0 >= end_us) continue;
    const double dt = static_cast<double>(t1 - t0) * 1e-6;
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
  }
  return "?";
}

namespace {

void worst_case_rollout(const RobotModel& m, const RolloutConfig& c, const RobotState& s,
                        Rollout* out) {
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
      const double hi = std::max(reach_max(s.q[j], s.qd[j], a, v, d, tr, t0),
                                 reach_max(s.q[j], s.qd[j], a, v, d, tr, t1));
      const double lo = -std::max(reach_max(-s.q[j], -s.qd[j], a, v, d, tr, t0),
                                  reach_max(-s.q[j], -s.qd[j], a, v, d, tr, t1));
      centre[j] = 0.5 * (hi + lo);
      iv.pad_rad[j] = 0.5 * (hi - lo);
    }
  }
  out->posture_count = count;
}

void plan_rollout(const RobotModel& m, const RolloutConfig& c, const PlanInput& in,
                  std::uint64_t now_us, Rollout* out) {
  const std::size_t n = m.joint_count;
  const std::size_t count = out->interval_count;
  const protocol::RobotPlan& p = in.plan;
  JointVector qd{};
  for (std::size_t k = 0; k <= count; ++k) {
    const double t = out->horizon_s * static_cast<double>(k) / static_cast<double>(count);
    const std::uint64_t tk = now_us + static_cast<std::uint64_t>(t * 1e6);
    (void)sample_plan(p, n, tk, &out->postures[k], &qd);  // usability was checked
  }
  out->posture_count = count + 1;
  for (std::size_t k = 0; k < count; ++k) {
    RolloutInterval& iv = out->intervals[k];
    iv.from = static_cast<std::uint8_t>(k);
    iv.to = static_cast<std::uint8_t>(k + 1);
    iv.pad_rad = JointVector{};
    for (std::size_t j = 0; j < n; ++j) iv.pad_rad[j] = c.plan_tolerance_rad;
    // A waypoint inside the interval bends the joint path away from the straight segment; on
    // a piecewise-linear path the largest deviation is at a waypoint, so widening the pad by
    // it keeps every planned posture of the interval covered.
    const double ta = out->horizon_s * static_cast<double>(k) / static_cast<double>(count);
    const double tb = out->horizon_s * static_cast<double>(k + 1) / static_cast<double>(count);
    const double a_us = static_cast<double>(now_us) + ta * 1e6;
    const double b_us = static_cast<double>(now_us) + tb * 1e6;
    for (std::size_t w = 0; w < p.waypoint_count; ++w) {
      const double tw = static_cast<double>(p.start_time_us + p.waypoints[w].t_offset_us);
      if (tw <= a_us || tw >= b_us) continue;
      const double u = (tw - a_us) / (b_us - a_us);
      for (std::size_t j = 0; j < n; ++j) {
        const double chord =
            out->postures[k][j] + u * (out->postures[k + 1][j] - out->postures[k][j]);
        iv.pad_rad[j] += std::abs(static_cast<double>(p.waypoints[w].q[j]) - chord);
      }
    }
  }
}

}  // namespace

double stopping_horizon_s(const RobotModel& m, const RolloutConfig& c, const RobotState& s) {
  const double tr = total_reaction_s(m, c);
  double t_stop = 0;
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    const JointModel& jm = m.joints[j];
    const double v = std::min(std::abs(s.qd[j]) + jm.max_accel_rad_s2 * tr,
                              std::max(jm.max_speed_rad_s, std::abs(s.qd[j])));
    t_stop = std::max(t_stop, v / jm.max_decel_rad_s2);
  }
  return std::max(tr + t_stop, c.min_horizon_s);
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
  out->horizon_s = stopping_horizon_s(model, config, s);
  out->interval_count = std::clamp<std::size_t>(config.intervals, 1, kMaxRolloutIntervals);
  out->plan_verdict = plan_verdict(model, config, s, plan, now_us, out->horizon_s);
  if (out->plan_verdict == PlanVerdict::kUsed) {
    out->source = RolloutSource::kPlan;
    plan_rollout(model, config, plan, now_us, out);
  } else {
    out->source = RolloutSource::kWorstCase;
    worst_case_rollout(model, config, s, out);
  }
}

}  // namespace hybridcell::safety
