#include "row_checks.hpp"

#include <algorithm>
#include <cstdio>

#include "hybridcell/protocol/messages.hpp"
#include "process_util.hpp"

#include <CppUTest/TestHarness.h>

namespace hybridcell::test {

bool late(const Delivery& d) {
  return d.ts_us != 0 && d.t_us > d.ts_us + static_cast<std::uint64_t>(kMaxFrameAgeMs * 1000);
}

std::vector<std::uint64_t> accepted_spheres(const std::vector<Delivery>& deliveries) {
  std::vector<std::uint64_t> out;
  unsigned last_seq = 0;
  for (const Delivery& d : deliveries) {
    if (d.kind == "foreign" || d.corrupted || d.truncated || d.seq <= last_seq) continue;
    if (late(d)) continue;
    last_seq = d.seq;
    if (d.type == 2) out.push_back(d.t_us);
  }
  return out;
}

WatchdogResult check_watchdog(const std::vector<std::uint64_t>& spheres,
                              const std::vector<ModeEvent>& modes,
                              const std::vector<std::uint64_t>& overruns, std::uint64_t from_us,
                              std::uint64_t to_us, double bound_ms) {
  WatchdogResult r;
  const auto bound_us = static_cast<std::uint64_t>(bound_ms * 1000);
  for (std::size_t i = 1; i < spheres.size(); ++i) {
    const std::uint64_t a = spheres[i - 1], b = spheres[i];
    // Only a gap longer than the bound obliges a STOP: within (watchdog, bound] the cycle that
    // would see the data stale may come after the next frame.
    if (a < from_us || a > to_us || b - a <= bound_us) continue;
    ++r.gaps;
    // An overrun of safety_mcu's own meanwhile: within the budget it may delay the STOP by up to
    // kStallBudgetMs; beyond it safety_mcu must FAULT, which is no RUN either.
    std::uint64_t limit_us = bound_us;
    if (overrun_within(overruns, a, std::min(b, a + bound_us + 50'000))) {
      ++r.stalled;
      limit_us += static_cast<std::uint64_t>(kStallBudgetMs * 1000);
    }
    if (b - a <= limit_us) continue;  // fresh data came within the stretched bound
    // RUN at the bound, or a RUN commanded between the bound and the next fresh frame: late.
    bool late = mode_at(modes, a + limit_us) == "RUN";
    for (const ModeEvent& e : modes) {
      if (e.t_us > a + limit_us && e.t_us < b && e.mode == "RUN") late = true;
    }
    if (late) ++r.late;
    if (mode_at(modes, a) != "RUN") continue;
    for (const ModeEvent& e : modes) {
      if (e.t_us > a && e.t_us <= b && e.mode != "RUN") {
        ++r.reacted;
        r.worst_ms = std::max(r.worst_ms, static_cast<double>(e.t_us - a) / 1000.0);
        break;
      }
    }
  }
  constexpr std::uint32_t kWatchdogCauses =
      protocol::kReasonHumanDataStale | protocol::kReasonHoldTime;
  for (const ModeEvent& e : modes) {
    if (e.t_us >= from_us && e.t_us <= to_us && e.mode != "RUN" &&
        (e.reasons & ~kWatchdogCauses) != 0) {
      ++r.non_watchdog_stops;
    }
  }
  return r;
}

bool load_fault(const ModeEvent& e) {
  // kReasonControllerStopped outside the robot rows: kuka_sim's heartbeat watchdog, tripped
  // because the machine stalled safety_mcu for 50 ms.
  return e.mode == "FAULT" &&
         (e.faults & (protocol::kReasonFieldbus | protocol::kReasonOverrun |
                      protocol::kReasonControllerStopped)) != 0 &&
         (e.faults & protocol::kReasonRejectedFrames) == 0;
}

bool settle_in_run(CellRig& rig, int settle_ms, bool require_released, std::string* error,
                   ModeEvent* left) {
  error->clear();
  if (!rig.reach_run(20000)) {
    *error = "cell never reached RUN";
    return false;
  }
  // The local reset brought the controller's drives back too: kuka_sim released the robot.
  if (require_released && !rig.robot_released()) {
    *error = "safety_mcu in RUN but kuka_sim not released";
    return false;
  }
  const std::uint64_t t_run = mono_us();
  sleep_ms(settle_ms);
  if (rig.mode_now() == "RUN") return true;
  if (left != nullptr) {
    *left = rig.wait_mode(
        t_run, [](const ModeEvent& e) { return e.mode != "RUN"; }, 1000);
  }
  return false;
}

Sample stall_sample(const CellRig& rig, const Attempt& a, int pause_ms) {
  const ModeEvent& e = a.left_run;
  const bool controller_first = robot_stop_at(rig.robot(), a.t0_us) != "none";
  CHECK_TRUE_TEXT(load_fault(e) || controller_first,
                  "called a stall, but neither a stall FAULT nor the controller's watchdog stop");
  // Whichever came first, the robot must have been braked: by the FAULT's command or by the
  // controller's own watchdog.
  CHECK_TRUE_TEXT(controller_first || rig.robot_stop_after(a.t0_us).t_us != 0,
                  "a stall FAULT, but kuka_sim logged no stop");
  Sample s;
  s.outcome = Outcome::kStall;
  s.pause_ms = pause_ms;
  return s;
}

double stall_allowance_ms(const CellRig& rig, std::uint64_t from_us, std::uint64_t to_us) {
  return overrun_within(rig.overruns(), from_us, to_us) ? kStallBudgetMs : 0.0;
}

double robot_stall_allowance_ms(const CellRig& rig, std::uint64_t from_us, std::uint64_t to_us) {
  if (overrun_within(rig.robot_late_cycles(), from_us, to_us)) return kStallBudgetMs;
  return stall_allowance_ms(rig, from_us, to_us);
}

RowResult run_row(CellRig& rig, const RowPlan& plan) {
  RowResult r;
  for (int attempt = 0; attempt < plan.repeats + plan.extra_attempts && r.done < plan.repeats; ++attempt) {
    ModeEvent left{};
    if (!settle_in_run(rig, plan.settle_ms, plan.require_released, &r.error, &left)) {
      if (!r.error.empty()) return r;
      // Out of RUN before any fault was injected: only a stall of the machine may do that, a
      // stall's FAULT, or the watchdog's STOP when the host's data went stale (a tracker still
      // restarting after the previous attempt, or stalled by the load).
      const bool stale_stop =
          left.mode == "STOP" &&
          (left.reasons & ~(protocol::kReasonHumanDataStale | protocol::kReasonHoldTime)) == 0;
      // Reported, not failed: leaving RUN is the safe direction, and this attempt measures
      // nothing of the row (seen in CI: a tracker's implausible-track hold after a restart).
      if (!(left.t_us == 0 || load_fault(left) || stale_stop)) {
        std::printf("run_row: left RUN before the injection: %s reasons 0x%x faults 0x%x\n",
                    left.mode.c_str(), left.reasons, left.faults);
      }
      ++r.early_stalls;
      continue;
    }
    Attempt a;
    a.t0_us = mono_us();
    plan.inject();
    a.left_run = rig.wait_mode(a.t0_us, [](const ModeEvent& e) { return e.mode != "RUN"; }, plan.wait_ms);
    if (plan.clear) plan.clear();
    const Sample s = plan.judge(a);
    if (s.outcome == Outcome::kStall) {
      ++r.stalls;
    } else {
      r.worst_ms = std::max(r.worst_ms, s.ms);
      r.robot_worst_ms = std::max(r.robot_worst_ms, s.robot_ms);
      r.judged_ms = std::max(r.judged_ms, s.ms - s.allowance_ms);
      r.robot_judged_ms = std::max(r.robot_judged_ms, s.robot_ms - s.allowance_ms);
      if (s.allowance_ms > 0) ++r.in_budget_stalls;
      ++r.done;
    }
    if (s.pause_ms > 0) sleep_ms(s.pause_ms);
  }
  return r;
}

std::string row_line(const std::string& row, const std::string& what, double worst_ms,
                     double bound_ms, int samples, int stalls) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "ROW %-28s %-44s worst %7.1f ms  bound %6.1f ms  samples %d  stall %d", row.c_str(),
                what.c_str(), worst_ms, bound_ms, samples, stalls);
  std::printf("%s\n", buf);
  std::fflush(stdout);
  return buf;
}

void check_row(const std::string& row, const std::string& what, const RowResult& res,
               double bound_ms, const std::string& robot_what, double robot_bound_ms) {
  const int stalls = res.stalls + res.early_stalls;
  row_line(row, what, res.worst_ms, bound_ms, res.done, stalls);
  if (!robot_what.empty())
    row_line(row, robot_what, res.robot_worst_ms, robot_bound_ms, res.done, stalls);
  CHECK_TRUE_TEXT(res.error.empty(), res.error.c_str());
  CHECK_TRUE_TEXT(res.done >= 1,
                  "every attempt ended in a stall: the row's reaction was never measured");
  if (res.in_budget_stalls > 0) {
    std::printf(
        "%s: %d measured sample(s) with an in-budget overrun, held against bound + %.0f ms\n",
        row.c_str(), res.in_budget_stalls, kStallBudgetMs);
  }
  CHECK_TRUE(res.judged_ms <= bound_ms + scheduling_allowance_ms());
  if (!robot_what.empty())
    CHECK_TRUE(res.robot_judged_ms <= robot_bound_ms + scheduling_allowance_ms());
}

}  // namespace hybridcell::test
