// Evaluation of one fault-table row from the processes' logs: what safety_mcu accepted (replayed
// from udp_impair's trace with the receiver's sequence rule), when it changed mode, when
// kuka_sim started braking. Pure functions over the parsed logs; test-only.
#pragma once

#include <cstdint>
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
// overrun): the attempt is void and repeated.
bool load_fault(const ModeEvent& e);

// One line for the test log and docs/reliability.md.
std::string row_line(const std::string& row, const std::string& what, double worst_ms,
                     double bound_ms, int samples, int voided);

}  // namespace hybridcell::test
