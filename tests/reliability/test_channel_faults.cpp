// Fault table, channel host -> safety_mcu: every impairment of udp_impair (sim/impairment)
// between the host and the safety_mcu process, with kuka_sim as the robot. Fault windows are
// opened and closed in one running cell (SIGUSR1 to udp_impair); reactions are read from the
// processes' logs (CLOCK_MONOTONIC). Impairment seeds are fixed per row.
#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "cell_rig.hpp"
#include "hybridcell/protocol/frame.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "process_util.hpp"
#include "row_checks.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::test;
namespace protocol = hybridcell::protocol;

namespace {

constexpr std::uint32_t kWatchdogOnly =
    protocol::kReasonHumanDataStale | protocol::kReasonHoldTime;

// Windows a row may try: a window with a stall FAULT in it (checked to be the machine's: a late
// relay, a cycle overrun, a fieldbus timeout) is the required reaction to that stall and is
// counted, but it measured nothing about the row's impairment, so another window follows. Six
// in a row were stall windows in a clean-clone CI run beside a parallel build (2026-12-14).
constexpr int kWindowAttempts = 12;

// A genuine frame the relay itself delivered too late (descheduled on the loaded machine)
// between `from_us` and `to_us`: a FAULT on rejected frames there is the machine's, not the row's.
bool relay_was_late(const CellRig& rig, std::uint64_t from_us, std::uint64_t to_us) {
  for (const Delivery& d : rig.deliveries()) {
    if (d.t_us >= from_us && d.t_us <= to_us && (d.kind == "clean" || d.kind == "original") &&
        late(d)) {
      return true;
    }
  }
  return false;
}

bool late_frame(const Delivery& d) { return late(d); }
// The rig's frames all carry an HMAC tag (a key is configured): a flip inside the tag passes the
// CRC, which covers only what precedes it, and fails the HMAC, which docs/protocol.md names
// `forged`, a frame anybody can send, dropped and never held against the host. Only a flip before
// the tag is a `corrupt` frame (seen in CI: one flip in a tag, and the FAULT came on the third
// corrupted frame, which this test had judged against the second).
bool corrupted(const Delivery& d) {
  return d.corrupted && d.bit / 8 < d.len - std::min(d.len, protocol::kTagSize);
}
bool truncated(const Delivery& d) { return d.truncated; }

std::uint64_t window_on(const CellRig& rig, std::uint64_t since_us, std::uint64_t* last_forward) {
  for (const Toggle& t : rig.toggles()) {
    if (t.on && t.t_us >= since_us) {
      *last_forward = t.last_forward_us;
      return t.t_us;
    }
  }
  return 0;
}

// udp_impair between the host thread and safety_mcu. The fieldbus is not what these rows test:
// safety_mcu tolerates 3 consecutive failed link transactions here (shipped: 1), since at the
// shipped setting a loaded machine latches a fieldbus FAULT every few seconds, which spoils whole
// 2-s windows (docs/reliability.md).
RigOptions channel_rig(const std::vector<std::string>& impairment) {
  return {true, impairment, true, {{"max_consecutive_link_errors", "3"}}};
}

// A fault window of udp_impair, opened at the injection and closed 30 ms after safety_mcu
// left RUN.
RowPlan window_plan(const CellRig& rig) {
  RowPlan plan;
  plan.inject = [&rig] { rig.toggle_impairment(); };
  plan.clear = [&rig] {
    sleep_ms(30);
    rig.toggle_impairment();
  };
  return plan;
}

// A udp_impair window of `window_ms` in a cell settled in RUN: its start and end, or {0, 0}
// when the machine stopped the cell first (try again).
std::pair<std::uint64_t, std::uint64_t> fixed_window(CellRig& rig, int window_ms) {
  std::string error;
  if (!settle_in_run(rig, 150, false, &error)) {
    CHECK_TRUE_TEXT(error.empty(), error.c_str());
    return {0, 0};
  }
  const std::uint64_t t0 = mono_us();
  rig.toggle_impairment();
  sleep_ms(window_ms);
  rig.toggle_impairment();
  return {t0, mono_us()};
}

// Rows whose reaction is STOP through the watchdog: `reps` windows, each held until safety_mcu
// leaves RUN; the bound counts from the last frame that got through.
void stop_row(const std::string& row, const std::vector<std::string>& impairment) {
  CellRig rig(channel_rig(impairment));
  const double bound = kWatchdogMs + kCycleMs;
  RowPlan plan = window_plan(rig);
  plan.judge = [&](const Attempt& a) {
    const ModeEvent& e = a.left_run;
    CHECK_TRUE_TEXT(e.t_us != 0, "safety_mcu stayed in RUN during the fault window");
    if (load_fault(e)) return stall_sample(rig, a);
    CHECK_EQUAL(std::string("STOP"), e.mode);
    CHECK_TRUE(e.reasons & protocol::kReasonHumanDataStale);
    std::uint64_t last_forward = 0;
    CHECK_TRUE(window_on(rig, a.t0_us, &last_forward) != 0);
    const RobotEvent r = rig.robot_stop_after(a.t0_us);
    CHECK_TRUE_TEXT(r.t_us != 0, "kuka_sim logged no stop");
    CHECK_TRUE_TEXT(r.stop == "stop2_ramping" || r.stop == "stop2_holding", r.stop.c_str());
    Sample s;
    s.ms = static_cast<double>(e.t_us - last_forward) / 1000.0;
    s.robot_ms = static_cast<double>(r.t_us - std::min(r.t_us, e.t_us)) / 1000.0;
    s.allowance_ms = stall_allowance_ms(rig, last_forward, e.t_us);
    return s;
  };
  check_row(row, "last frame through -> STOP (stale)", run_row(rig, plan), bound,
            "STOP -> kuka_sim stop 2", kControllerCycleMs);
}

// Rows that must leave RUN only through the watchdog (loss at a rate, reordering, jitter
// within the age limit): a window of `window_ms`, checked against the accepted frames.
void watchdog_row(const std::string& row, const std::vector<std::string>& impairment,
                  int window_ms) {
  CellRig rig(channel_rig(impairment));
  const double bound = kWatchdogMs + kCycleMs;
  for (int attempt = 0; attempt < kWindowAttempts; ++attempt) {
    const auto [t0, t1] = fixed_window(rig, window_ms);
    if (t0 == 0) continue;
    sleep_ms(150);
    const std::vector<ModeEvent> modes = rig.modes();
    bool stall_window = false;
    for (const ModeEvent& e : modes) {
      if (e.t_us >= t0 && e.t_us <= t1 && e.mode == "FAULT") {
        CHECK_TRUE_TEXT(load_fault(e) || relay_was_late(rig, t0, e.t_us) ||
                            overrun_within(rig.overruns(), t0, e.t_us),
                        "a FAULT with causes other than the machine's load");
        stall_window = true;
      }
    }
    if (stall_window) {
      std::printf("%s: window %d ended in a stall FAULT (checked the machine's); next window\n",
                  row.c_str(), attempt + 1);
      continue;
    }
    const WatchdogResult w =
        check_watchdog(accepted_spheres(rig.deliveries()), modes, rig.overruns(), t0, t1, bound);
    char what[96];
    std::snprintf(what, sizeof what, "stale -> STOP (%d gaps > bound, %d from RUN, %d stalled)",
                  w.gaps, w.reacted, w.stalled);
    row_line(row, what, w.worst_ms, bound, w.reacted, attempt);
    CHECK_EQUAL(0, w.late);
    CHECK_EQUAL(0, w.non_watchdog_stops);
    CHECK_TRUE(w.worst_ms <= bound + scheduling_allowance_ms());
    return;
  }
  FAIL("every window ended in a stall FAULT: the row was never measured");
}

// Rows that reject frames and latch FAULT by the reject rule (a second rejected frame within
// reject_window_s): the bound counts from the datagram that completed the pair.
void fault_row(const std::string& row, const std::vector<std::string>& impairment,
               bool (*bad)(const Delivery&)) {
  CellRig rig(channel_rig(impairment));
  double onset_worst = 0;
  RowPlan plan = window_plan(rig);
  plan.require_released = true;
  plan.judge = [&](const Attempt& a) {
    const ModeEvent& e = a.left_run;
    CHECK_TRUE_TEXT(e.t_us != 0, "safety_mcu stayed in RUN during the fault window");
    if (load_fault(e)) return stall_sample(rig, a, 200);
    // The relay stalled before the second bad frame got through: the data went stale first and
    // safety_mcu stopped on the watchdog, the required reaction to that stall. Checked: it is the
    // watchdog's STOP and kuka_sim braked.
    if (e.mode == "STOP" && (e.reasons & ~kWatchdogOnly) == 0) {
      CHECK_TRUE_TEXT(rig.robot_stop_after(a.t0_us).t_us != 0,
                      "a watchdog STOP, but kuka_sim logged no stop");
      Sample s;
      s.outcome = Outcome::kStall;
      s.pause_ms = 200;
      return s;
    }
    CHECK_EQUAL(std::string("FAULT"), e.mode);
    CHECK_TRUE(e.faults & protocol::kReasonRejectedFrames);
    std::uint64_t first_bad = 0, trigger = 0;
    int bad_count = 0;
    for (const Delivery& d : rig.deliveries()) {
      if (d.t_us < a.t0_us || d.t_us > e.t_us || !bad(d)) continue;
      if (first_bad == 0) first_bad = d.t_us;
      trigger = d.t_us;
      ++bad_count;
    }
    CHECK_TRUE(bad_count >= 2);
    // From the injection on: kuka_sim's own watchdog may have braked first if the machine
    // stalled safety_mcu; the robot stopping earlier than the command is no failure.
    const RobotEvent r = rig.robot_stop_after(a.t0_us);
    CHECK_TRUE_TEXT(r.t_us != 0, "kuka_sim logged no stop");
    CHECK_TRUE_TEXT(r.stop == "stop1_braking" || r.stop == "stop1_off", r.stop.c_str());
    onset_worst = std::max(onset_worst, static_cast<double>(e.t_us - first_bad) / 1000.0);
    // Let the last impaired datagrams arrive before the reset, and keep the next window more
    // than reject_window_s after this one, so that its first bad frame is not already a second.
    Sample s;
    s.ms = static_cast<double>(e.t_us - trigger) / 1000.0;
    s.robot_ms = static_cast<double>(r.t_us - std::min(r.t_us, e.t_us)) / 1000.0;
    s.pause_ms = 600;
    s.allowance_ms = stall_allowance_ms(rig, trigger, e.t_us);
    return s;
  };
  const RowResult res = run_row(rig, plan);
  row_line(row, "first rejected frame -> FAULT (info)", onset_worst, 1000.0, res.done,
           res.stalls + res.early_stalls);
  check_row(row, "second rejected frame -> FAULT", res, kCycleMs, "FAULT -> kuka_sim stop 1",
            kControllerCycleMs);
}

// Rows whose frames are dropped without consequence: RUN holds through the whole window.
void unchanged_row(const std::string& row, const std::vector<std::string>& impairment) {
  CellRig rig(channel_rig(impairment));
  for (int attempt = 0; attempt < kWindowAttempts; ++attempt) {
    const auto [t0, t1] = fixed_window(rig, 2000);
    if (t0 == 0) continue;
    sleep_ms(600);  // two report lines
    bool stall_window = false;
    int changes = 0;
    for (const ModeEvent& e : rig.modes()) {
      if (e.t_us < t0 || e.t_us > t1) continue;
      if (load_fault(e) ||
          (e.mode == "FAULT" && (relay_was_late(rig, t0, e.t_us) ||
                                 overrun_within(rig.overruns(), t0, e.t_us)))) {
        stall_window = true;
      }
      ++changes;
    }
    if (stall_window) {
      std::printf("%s: window %d ended in a stall FAULT (the machine's); next window\n",
                  row.c_str(), attempt + 1);
      continue;
    }
    int copies = 0;
    for (const Delivery& d : rig.deliveries()) {
      if (d.t_us >= t0 && d.t_us <= t1 && d.kind != "original") ++copies;
    }
    const std::string log = rig.mcu_log();
    const std::size_t at = log.rfind(" ignored=");
    const long ignored = at == std::string::npos ? 0 : std::atol(log.c_str() + at + 9);
    char what[96];
    std::snprintf(what, sizeof what, "mode changes %d; %d copies sent, %ld ignored", changes,
                  copies, ignored);
    row_line(row, what, 0, 0, 1, attempt);
    CHECK_EQUAL(0, changes);
    CHECK_TRUE(copies >= 30);
    CHECK_TRUE(ignored >= copies / 2);
    return;
  }
  FAIL("every window ended in a stall FAULT: the row was never measured");
}

}  // namespace

TEST_GROUP(ChannelFaults){};

TEST(ChannelFaults, DroppingEveryFrameStopsWithinTheWatchdogPlusOneCycle) {
  stop_row("drop all (blackout)", {"--drop", "1"});
}

TEST(ChannelFaults, DroppingAThirdOfTheFramesStopsWheneverTheDataGoesStale) {
  watchdog_row("drop 30 %", {"--drop", "0.3", "--seed", "301"}, 2000);
}

TEST(ChannelFaults, DroppingTwoThirdsOfTheFramesStopsWheneverTheDataGoesStale) {
  watchdog_row("drop 70 %", {"--drop", "0.7", "--seed", "701"}, 2000);
}

TEST(ChannelFaults, FramesDelayedBeyondTheMaximumAgeAreRejectedAndFault) {
  fault_row("delay 60 ms > max_frame_age", {"--delay-ms", "60"}, late_frame);
}

TEST(ChannelFaults, JitterWithinTheMaximumAgeStopsOnlyThroughTheWatchdog) {
  watchdog_row("jitter 0-30 ms", {"--jitter-ms", "30", "--seed", "330"}, 2000);
}

TEST(ChannelFaults, ReorderedFramesAreDroppedAndStopOnlyThroughTheWatchdog) {
  watchdog_row("reorder 30 %", {"--reorder", "0.3", "--seed", "303"}, 2000);
}

TEST(ChannelFaults, CorruptedFramesAreRejectedAndFaultOnTheSecond) {
  fault_row("corrupt (1 bit, every frame)", {"--corrupt", "1", "--seed", "101"}, corrupted);
}

TEST(ChannelFaults, TruncatedFramesAreRejectedAndFaultOnTheSecond) {
  fault_row("truncate (every frame)", {"--truncate", "1", "--seed", "102"}, truncated);
}

TEST(ChannelFaults, DuplicatedFramesNeverChangeTheMode) {
  unchanged_row("duplicate (every frame)", {"--duplicate", "1", "--seed", "201"});
}

TEST(ChannelFaults, ReplayedFramesNeverChangeTheMode) {
  unchanged_row("replay (every frame)", {"--replay", "1", "--seed", "202"});
}

TEST(ChannelFaults, FramesFromAForeignSenderNeverChangeTheMode) {
  unchanged_row("foreign sender (every frame)", {"--foreign", "1", "--seed", "203"});
}
