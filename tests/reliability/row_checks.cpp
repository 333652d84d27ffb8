#include "row_checks.hpp"

#include <algorithm>
#include <cstdio>

#include "hybridcell/protocol/messages.hpp"
#include "process_util.hpp"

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
    if (overrun_within(overruns, a, std::min(b, a + bound_us + 50'000))) {
      ++r.stalled;
      continue;
    }
    ++r.gaps;
    // RUN at the bound, or a RUN commanded between the bound and the next fresh frame: late.
    bool late = mode_at(modes, a + bound_us) == "RUN";
    for (const ModeEvent& e : modes) {
      if (e.t_us > a + bound_us && e.t_us < b && e.mode == "RUN") late = true;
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

bool settle_in_run(CellRig& rig, int settle_ms, bool require_released, std::string* error) {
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
  sleep_ms(settle_ms);
  return rig.mode_now() == "RUN";
}

RowResult run_row(CellRig& rig, const RowPlan& plan) {
  RowResult r;
  for (int attempt = 0; attempt < plan.repeats + plan.extra_attempts && r.done < plan.repeats; ++attempt) {
    if (!settle_in_run(rig, plan.settle_ms, plan.require_released, &r.error)) {
      if (!r.error.empty()) return r;
      if (plan.void_if_not_run) ++r.voided;
      continue;
    }
    Attempt a;
    a.t0_us = mono_us();
    plan.inject();
    a.left_run = rig.wait_mode(a.t0_us, [](const ModeEvent& e) { return e.mode != "RUN"; }, plan.wait_ms);
    if (plan.clear) plan.clear();
    const Sample s = plan.judge(a);
    if (s.void_sample) {
      ++r.voided;
    } else {
      r.worst_ms = std::max(r.worst_ms, s.ms);
      r.robot_worst_ms = std::max(r.robot_worst_ms, s.robot_ms);
      ++r.done;
    }
    if (s.pause_ms > 0) sleep_ms(s.pause_ms);
  }
  return r;
}

std::string row_line(const std::string& row, const std::string& what, double worst_ms,
                     double bound_ms, int samples, int voided) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "ROW %-28s %-44s worst %7.1f ms  bound %6.1f ms  samples %d  void %d", row.c_str(),
                what.c_str(), worst_ms, bound_ms, samples, voided);
  std::printf("%s\n", buf);
  std::fflush(stdout);
  return buf;
}

}  // namespace hybridcell::test
