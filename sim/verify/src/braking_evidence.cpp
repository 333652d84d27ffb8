// Motion and stop episodes from kuka_sim's trace (braking_evidence.hpp).
#include "hybridcell/verify/braking_evidence.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace hybridcell::verify {
namespace {

bool stop_requested(const KukaSample& s) { return s.requested != 0 || controller_stopping(s); }

}  // namespace

double BrakingEvidence::stopping_bound_s(double speed_frac) const {
  if (!any()) return std::numeric_limits<double>::infinity();
  if (speed_frac <= top_speed_frac) return slowest_stop_s;
  return slowest_stop_s * speed_frac / top_speed_frac;
}

TraceMotion trace_motion(const safety::RobotModel& robot, const KukaTrace& trace,
                         double rest_speed_rad_s, double min_rest_s) {
  const std::vector<KukaSample>& ks = trace.samples;
  const std::size_t n = ks.size();
  TraceMotion m;
  m.moving.assign(n, false);
  m.speed_frac.assign(n, 0.0);
  m.rest_at.assign(n, n);
  m.travel_m.assign(n, 0.0);
  m.moving_links.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const KukaSample& s = ks[i];
    const double dt = i + 1 < n ? ks[i + 1].t_s - s.t_s : 0.0;
    bool moving = false;
    double frac = 0, travel = 0;
    std::uint32_t links = 0;
    std::array<double, safety::kMaxCapsules> link_travel{};
    for (std::size_t j = 0; j < s.joint_count; ++j) {
      const double dq = i + 1 < n ? std::fabs(ks[i + 1].q[j] - s.q[j]) : 0.0;
      const double moved = std::max(0.0, dq - kTraceQResolutionRad);
      const double speed = std::max(std::fabs(s.qd[j]), dt > 0 ? moved / dt : 0.0);
      const bool joint_moves = speed > rest_speed_rad_s;
      moving = moving || joint_moves;
      frac = std::max(frac, speed / robot.joints[j].max_speed_rad_s);
      for (std::size_t k = 0; k <= robot.joint_count && k < safety::kMaxCapsules; ++k) {
        link_travel[k] += robot.lever_m[j][k] * dq;
        if (joint_moves && robot.lever_m[j][k] > 0) links |= 1u << k;
      }
    }
    for (const double t : link_travel) travel = std::max(travel, t);
    m.moving[i] = moving;
    m.moving_links[i] = links;
    m.speed_frac[i] = frac;
    m.travel_m[i] = travel;
  }
  // A rest run [k, e] is sustained when t_e - t_k >= min_rest_s or e is the trace's last sample.
  std::size_t run_end = n;  // last sample of the rest run containing i (n: none)
  for (std::size_t i = n; i-- > 0;) {
    if (m.moving[i]) {
      run_end = n;
      m.rest_at[i] = i + 1 < n ? m.rest_at[i + 1] : n;
      continue;
    }
    if (run_end == n) run_end = i;
    const bool sustained = run_end == n - 1 || ks[run_end].t_s - ks[i].t_s >= min_rest_s;
    m.rest_at[i] = sustained ? i : (i + 1 < n ? m.rest_at[i + 1] : n);
  }
  return m;
}

BrakingEvidence braking_evidence(const KukaTrace& trace, const TraceMotion& motion) {
  const std::vector<KukaSample>& ks = trace.samples;
  BrakingEvidence ev;
  for (std::size_t i = 1; i < ks.size(); ++i) {
    const bool starts = motion.moving[i] && stop_requested(ks[i]) &&
                        !(motion.moving[i - 1] && stop_requested(ks[i - 1]));
    if (!starts) continue;
    const std::size_t k = motion.rest_at[i];
    if (k == ks.size()) continue;  // cut off by the trace's end
    bool held = true;              // released before rest: no evidence
    for (std::size_t j = i; j < k && held; ++j) held = stop_requested(ks[j]);
    if (!held) continue;
    const StopEpisode e{ks[i].t_s, ks[k].t_s, motion.speed_frac[i]};
    ev.slowest_stop_s = std::max(ev.slowest_stop_s, e.t_rest_s - e.t_start_s);
    ev.top_speed_frac = std::max(ev.top_speed_frac, e.speed_frac);
    ev.episodes.push_back(e);
  }
  return ev;
}

}  // namespace hybridcell::verify
