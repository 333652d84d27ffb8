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

// The reaction budget a stall of safety_mcu may use without a FAULT: max_write_gap_us of the
// shipped configuration (extra reaction 12 ms minus one cycle). A longer stall must end in FAULT
// (kReasonOverrun); a shorter one may delay a reaction by at most this much.
inline constexpr double kStallBudgetMs = 8.0;

struct WatchdogResult {
  int gaps = 0;            // accepted-spheres gaps longer than the bound in the window
  int reacted = 0;         // of those, with the robot released when the data went stale
  double worst_ms = 0;     // last accepted spheres -> mode left RUN, worst over `reacted`
  int late = 0;            // gaps where RUN was still (or again) commanded after the bound
  int non_watchdog_stops = 0;  // mode changes in the window with causes other than stale data
  int stalled = 0;  // of `gaps`, with a safety_mcu overrun: judged against bound + kStallBudgetMs
};

// Every time the accepted spheres are older than the watchdog, safety_mcu must not command RUN
// later than `bound_ms` after the last accepted spheres frame (plus kStallBudgetMs where
// safety_mcu itself overran meanwhile), until fresh data comes. No gap is left out.
WatchdogResult check_watchdog(const std::vector<std::uint64_t>& spheres,
                              const std::vector<ModeEvent>& modes,
                              const std::vector<std::uint64_t>& overruns, std::uint64_t from_us,
                              std::uint64_t to_us, double bound_ms);

// A FAULT that a stall of the shared machine produces (a late fieldbus answer, an overrun, the
// controller's own watchdog after a stall): the required reaction to a stall beyond the budget.
bool load_fault(const ModeEvent& e);

// One attempt of a row as run_row() hands it to the row's judge.
struct Attempt {
  std::uint64_t t0_us = 0;  // just before the fault was injected
  ModeEvent left_run;       // safety_mcu's first mode line after t0 that is not RUN; t_us = 0: none
};

// How an attempt ended. No attempt is voided: each one is either the row's own reaction,
// measured against the row's bound, or a stall of the shared machine beyond the reaction budget
// that the cell met in the required way (FAULT, or the controller's watchdog braking first),
// and the judge checks which before it says so.
enum class Outcome {
  kMeasured,  // the row's reaction; `ms` and `robot_ms` are held against the row's bounds
  kStall,     // a stall beyond the budget ended in FAULT / the controller's stop (checked)
};

// The judge's verdict on one attempt.
struct Sample {
  Outcome outcome = Outcome::kMeasured;
  double ms = 0;        // the row's measured reaction
  double robot_ms = 0;  // kuka_sim's part (0 where the row has none)
  int pause_ms = 0;     // before the next attempt (late datagrams, reject_window_s)
  // kStallBudgetMs where an in-budget stall of safety_mcu may have delayed the reaction: the
  // sample is held against bound + allowance (both figures).
  double allowance_ms = 0;
};

// The stall outcome, after checking that it is one: `e` (safety_mcu's first line out of RUN) is
// a FAULT a stall produces (load_fault), or kuka_sim had already braked on its own heartbeat
// watchdog at the injection; and kuka_sim stopped the robot. Fails the test (CHECK) otherwise.
Sample stall_sample(const CellRig& rig, const Attempt& a, int pause_ms = 0);

// kStallBudgetMs when safety_mcu logged an overrun in [from_us, to_us], else 0: the delay an
// in-budget stall may add to a reaction.
double stall_allowance_ms(const CellRig& rig, std::uint64_t from_us, std::uint64_t to_us);

// The same for a reaction that runs through kuka_sim as well: kStallBudgetMs also when kuka_sim
// logged a late cycle in [from_us, to_us] (the simulated controller's cycle, delayed by the
// shared machine, is part of the chain a fault travels; a real controller's is not delayed).
double robot_stall_allowance_ms(const CellRig& rig, std::uint64_t from_us, std::uint64_t to_us);

struct RowPlan {
  int repeats = 3;           // measured samples wanted
  int extra_attempts = 3;    // attempts beyond `repeats`, only after stall outcomes
  int settle_ms = 150;       // the cell stays in RUN this long before the injection
  bool require_released = false;  // kuka_sim must have released the robot on reaching RUN
  int wait_ms = 1500;        // for safety_mcu to leave RUN after the injection
  std::function<void()> inject;   // opens the fault
  std::function<void()> clear;    // right after safety_mcu left RUN (or the wait ran out); may be empty
  // Measures the attempt or shows it a stall (stall_sample); the CHECKs about the reaction go here.
  std::function<Sample(const Attempt&)> judge;
};

struct RowResult {
  double worst_ms = 0, robot_worst_ms = 0;  // over measured samples, as measured
  // The same, less each sample's stall allowance: what check_row holds against the bounds.
  double judged_ms = 0, robot_judged_ms = 0;
  int done = 0;              // measured samples
  int in_budget_stalls = 0;  // of `done`, with an in-budget overrun of safety_mcu (allowance used)
  int stalls = 0;            // attempts that ended in a checked stall outcome (kept, reported)
  int early_stalls = 0;      // settles that a checked stall FAULT interrupted before the injection
  std::string error;         // why the row could not be measured ("" when it could)
};

// Brings the cell to RUN (reach_run, 20 s; with `require_released` kuka_sim must have released
// the robot too) and keeps it there for `settle_ms`. False when it left RUN meanwhile; then
// `*left` is the mode line that ended RUN (to be checked a stall), and `*error` is set when the
// cell never got there at all.
bool settle_in_run(CellRig& rig, int settle_ms, bool require_released, std::string* error,
                   ModeEvent* left = nullptr);

// The loop of every reaction row: bring the cell to RUN, settle, inject, wait for safety_mcu to
// leave RUN, clear, judge. Every attempt counts: measured ones towards `repeats`, stall ones
// (checked by the judge) are reported in `stalls`; a settle that a stall interrupted is checked
// to be one (load_fault) and counted in `early_stalls`. At most repeats + extra_attempts
// attempts; stops on an error (the cell never reached RUN).
RowResult run_row(CellRig& rig, const RowPlan& plan);

// The row's figures must stand: at least one measured sample (a row all stalls measured nothing)
// and worst cases within the bounds plus the scheduling allowance. Prints the row's lines.
void check_row(const std::string& row, const std::string& what, const RowResult& res,
               double bound_ms, const std::string& robot_what = "", double robot_bound_ms = 0);

// One line for the test log and docs/reliability.md.
std::string row_line(const std::string& row, const std::string& what, double worst_ms,
                     double bound_ms, int samples, int stalls);

}  // namespace hybridcell::test
