// Evaluation of one fault-table row from the processes' logs: what safety_mcu accepted (replayed
// from udp_impair's trace with the receiver's sequence rule), when it changed mode, when
// kuka_sim started braking: pure functions over the parsed logs. And run_row(), the measuring
// loop every reaction row shares. Test-only.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cell_rig.hpp"

namespace hybridcell::test {

inline constexpr double kCycleMs = 4.0;       // cycle_period_us of the shipped configuration
inline constexpr double kWatchdogMs = 100.0;  // human_watchdog_s
inline constexpr double kControllerCycleMs = 4.0;

inline constexpr double kMaxFrameAgeMs = 50.0;  // max_frame_age_s

// Delivered later than max_frame_age after it was sent (a delay, or the relay descheduled by a
// loaded machine): safety_mcu rejects it as too old, which counts towards the reject FAULT.
bool late(const Delivery& d);

// Times of the HumanSpheres frames safety_mcu accepted: intact, from the host's address, not
// late, and with a sequence above every one accepted before (repeated, replayed, reordered
// ones fail).
std::vector<std::uint64_t> accepted_spheres(const std::vector<Delivery>& deliveries);

struct WatchdogResult {
  int gaps = 0;            // accepted-spheres gaps longer than the bound in the window
  int reacted = 0;         // of those, with the robot released when the data went stale
  double worst_ms = 0;     // last accepted spheres -> mode left RUN, worst over `reacted`
  int late = 0;            // gaps where RUN was still (or again) commanded after the bound
  int non_watchdog_stops = 0;  // mode changes in the window with causes other than stale data
  int stalled = 0;  // gaps left out: safety_mcu logged an overrun before it reacted
};

// Every time the accepted spheres are older than the watchdog, safety_mcu must not command RUN
// later than `bound_ms` after the last accepted spheres frame, until fresh data comes.
WatchdogResult check_watchdog(const std::vector<std::uint64_t>& spheres,
                              const std::vector<ModeEvent>& modes,
                              const std::vector<std::uint64_t>& overruns, std::uint64_t from_us,
                              std::uint64_t to_us, double bound_ms);

// A FAULT that the shared machine, not the row's fault, produced (a late fieldbus answer, an
// overrun, the controller's own watchdog after a stall): the attempt is void and repeated.
bool load_fault(const ModeEvent& e);

// One attempt of a row as run_row() hands it to the row's judge.
struct Attempt {
  std::uint64_t t0_us = 0;  // just before the fault was injected
  ModeEvent left_run;       // safety_mcu's first mode line after t0 that is not RUN; t_us = 0: none
};

// The judge's verdict on one attempt.
struct Sample {
  bool void_sample = false;  // the machine, not the fault, acted first: counted and repeated
  double ms = 0;             // the row's measured reaction
  double robot_ms = 0;       // kuka_sim's part (0 where the row has none)
  int pause_ms = 0;          // before the next attempt (late datagrams, reject_window_s)
};

struct RowPlan {
  int repeats = 3;           // measured samples wanted
  int extra_attempts = 3;    // attempts allowed beyond `repeats` for void ones
  int settle_ms = 150;       // the cell stays in RUN this long before the injection, else void
  bool require_released = false;  // kuka_sim must have released the robot on reaching RUN
  bool void_if_not_run = true;    // not in RUN after settling: void (false: just try again)
  int wait_ms = 1500;        // for safety_mcu to leave RUN after the injection
  std::function<void()> inject;   // opens the fault
  std::function<void()> clear;    // right after safety_mcu left RUN (or the wait ran out); may be empty
  // Measures the attempt or voids it; the test's CHECKs about the reaction go here.
  std::function<Sample(const Attempt&)> judge;
};

struct RowResult {
  double worst_ms = 0, robot_worst_ms = 0;
  int done = 0, voided = 0;
  std::string error;  // why the row could not be measured ("" when it could)
};

// Brings the cell to RUN (reach_run, 20 s; with `require_released` kuka_sim must have released
// the robot too) and keeps it there for `settle_ms`. False when it left RUN meanwhile (the
// machine stopped it: try again), with `*error` set when it never got there.
bool settle_in_run(CellRig& rig, int settle_ms, bool require_released, std::string* error);

// The loop of every reaction row: up to repeats + extra_attempts times, bring the cell to RUN
// (reach_run, 20 s), settle, inject, wait for safety_mcu to leave RUN, clear, judge. Stops at
// `repeats` measured samples or on an error (the cell never reached RUN).
RowResult run_row(CellRig& rig, const RowPlan& plan);

// One line for the test log and docs/reliability.md.
std::string row_line(const std::string& row, const std::string& what, double worst_ms,
                     double bound_ms, int samples, int voided);

}  // namespace hybridcell::test
