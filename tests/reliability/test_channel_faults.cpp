// Fault table, channel host -> safety_mcu: every impairment of udp_impair (sim/impairment)
// between the host and the safety_mcu process, with kuka_sim as the robot. Fault windows are
// opened and closed in one running cell (SIGUSR1 to udp_impair); reactions are read from the
// processes' logs (CLOCK_MONOTONIC). Impairment seeds are fixed per row.
#include <string>
#include <vector>

#include "cell_rig.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "process_util.hpp"
#include "row_checks.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::test;
namespace protocol = hybridcell::protocol;

namespace {

constexpr int kRepeats = 3;

constexpr std::uint32_t kWatchdogOnly =
    protocol::kReasonHumanDataStale | protocol::kReasonHoldTime;

bool not_run(const ModeEvent& e) { return e.mode != "RUN"; }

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
bool corrupted(const Delivery& d) { return d.corrupted; }
bool truncated(const Delivery& d) { return d.truncated; }

// Waits (bounded) for kuka_sim's first stop-state change at or after `since_us`.
RobotEvent robot_stop_after(const CellRig& rig, std::uint64_t since_us) {
  for (int i = 0; i < 60; ++i) {
    const RobotEvent r = first_robot_stop(rig.robot(), since_us);
    if (r.t_us != 0) return r;
    sleep_ms(5);
  }
  return RobotEvent{};
}

std::uint64_t window_on(const CellRig& rig, std::uint64_t since_us, std::uint64_t* last_forward) {
  for (const Toggle& t : rig.toggles()) {
    if (t.on && t.t_us >= since_us) {
      *last_forward = t.last_forward_us;
      return t.t_us;
    }
  }
  return 0;
}

// Rows whose reaction is STOP through the watchdog: `reps` windows, each held until safety_mcu
// leaves RUN; the bound counts from the last frame that got through.
void stop_row(const std::string& row, const std::vector<std::string>& impairment) {
  CellRig rig({true, impairment, true, {}});
  const double bound = kWatchdogMs + kCycleMs;
  double worst = 0, robot_worst = 0;
  int done = 0, voided = 0;
  for (int attempt = 0; attempt < kRepeats + 3 && done < kRepeats; ++attempt) {
    CHECK_TRUE_TEXT(rig.reach_run(20000), "cell never reached RUN");
    sleep_ms(150);
    if (rig.mode_now() != "RUN") {  // the machine stopped it first: start again
      ++voided;
      continue;
    }
    const std::uint64_t t0 = mono_us();
    rig.toggle_impairment();
    const ModeEvent e = rig.wait_mode(t0, not_run, 1500);
    sleep_ms(30);
    rig.toggle_impairment();
    CHECK_TRUE_TEXT(e.t_us != 0, "safety_mcu stayed in RUN during the fault window");
    if (load_fault(e)) {
      ++voided;
      continue;
    }
    CHECK_EQUAL(std::string("STOP"), e.mode);
    CHECK_TRUE(e.reasons & protocol::kReasonHumanDataStale);
    std::uint64_t last_forward = 0;
    CHECK_TRUE(window_on(rig, t0, &last_forward) != 0);
    if (overrun_within(rig.overruns(), last_forward, e.t_us)) {
      ++voided;
      continue;
    }
    const double ms = static_cast<double>(e.t_us - last_forward) / 1000.0;
    const RobotEvent r = robot_stop_after(rig, t0);
    CHECK_TRUE_TEXT(r.t_us != 0, "kuka_sim logged no stop");
    CHECK_TRUE_TEXT(r.stop == "stop2_ramping" || r.stop == "stop2_holding", r.stop.c_str());
    worst = std::max(worst, ms);
    robot_worst =
        std::max(robot_worst, static_cast<double>(r.t_us - std::min(r.t_us, e.t_us)) / 1000.0);
    ++done;
  }
  CHECK_EQUAL(kRepeats, done);
  row_line(row, "last frame through -> STOP (stale)", worst, bound, done, voided);
  row_line(row, "STOP -> kuka_sim stop 2", robot_worst, kControllerCycleMs, done, voided);
  CHECK_TRUE(worst <= bound + scheduling_allowance_ms());
  CHECK_TRUE(robot_worst <= kControllerCycleMs + scheduling_allowance_ms());
}

// Rows that must leave RUN only through the watchdog (loss at a rate, reordering, jitter
// within the age limit): a window of `window_ms`, checked against the accepted frames.
void watchdog_row(const std::string& row, const std::vector<std::string>& impairment,
                  int window_ms) {
  CellRig rig({true, impairment, true, {}});
  const double bound = kWatchdogMs + kCycleMs;
  for (int attempt = 0; attempt < 6; ++attempt) {
    CHECK_TRUE_TEXT(rig.reach_run(20000), "cell never reached RUN");
    sleep_ms(150);
    if (rig.mode_now() != "RUN") {  // the machine stopped it first: start again
      continue;
    }
    const std::uint64_t t0 = mono_us();
    rig.toggle_impairment();
    sleep_ms(window_ms);
    rig.toggle_impairment();
    const std::uint64_t t1 = mono_us();
    sleep_ms(150);
    const std::vector<ModeEvent> modes = rig.modes();
    bool void_window = false;
    for (const ModeEvent& e : modes) {
      if (e.t_us >= t0 && e.t_us <= t1 && e.mode == "FAULT") {
        CHECK_TRUE_TEXT(load_fault(e) || relay_was_late(rig, t0, e.t_us) ||
                            overrun_within(rig.overruns(), t0, e.t_us),
                        "a FAULT with causes other than the machine's load");
        void_window = true;
      }
    }
    if (void_window) continue;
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
  FAIL("every window was voided by load faults");
}

// Rows that reject frames and latch FAULT by the reject rule (a second rejected frame within
// reject_window_s): the bound counts from the datagram that completed the pair.
void fault_row(const std::string& row, const std::vector<std::string>& impairment,
               bool (*bad)(const Delivery&)) {
  CellRig rig({true, impairment, true, {}});
  double worst = 0, onset_worst = 0, robot_worst = 0;
  int done = 0, voided = 0;
  for (int attempt = 0; attempt < kRepeats + 3 && done < kRepeats; ++attempt) {
    CHECK_TRUE_TEXT(rig.reach_run(20000), "cell never reached RUN");
    // The local reset brought the controller's drives back too: kuka_sim released the robot.
    CHECK_TRUE_TEXT(rig.robot_released(), "safety_mcu in RUN but kuka_sim not released");
    sleep_ms(150);
    if (rig.mode_now() != "RUN") {  // the machine stopped it first: start again
      ++voided;
      continue;
    }
    const std::uint64_t t0 = mono_us();
    rig.toggle_impairment();
    const ModeEvent e = rig.wait_mode(t0, not_run, 1500);
    sleep_ms(30);
    rig.toggle_impairment();
    CHECK_TRUE_TEXT(e.t_us != 0, "safety_mcu stayed in RUN during the fault window");
    if (load_fault(e)) {
      ++voided;
      sleep_ms(200);
      continue;
    }
    if (e.mode == "STOP" && (e.reasons & ~kWatchdogOnly) == 0) {  // the host stalled first
      ++voided;
      sleep_ms(200);
      continue;
    }
    CHECK_EQUAL(std::string("FAULT"), e.mode);
    CHECK_TRUE(e.faults & protocol::kReasonRejectedFrames);
    if ((bad != late_frame && relay_was_late(rig, t0, e.t_us)) ||
        overrun_within(rig.overruns(), t0, e.t_us)) {
      ++voided;
      sleep_ms(200);
      continue;
    }
    std::uint64_t first_bad = 0, trigger = 0;
    int bad_count = 0;
    for (const Delivery& d : rig.deliveries()) {
      if (d.t_us < t0 || d.t_us > e.t_us || !bad(d)) continue;
      if (first_bad == 0) first_bad = d.t_us;
      trigger = d.t_us;
      ++bad_count;
    }
    CHECK_TRUE(bad_count >= 2);
    if (overrun_within(rig.overruns(), trigger, e.t_us)) {
      ++voided;
      sleep_ms(200);
      continue;
    }
    // From the injection on: kuka_sim's own watchdog may have braked first if the machine
    // stalled safety_mcu; the robot stopping earlier than the command is no failure.
    const RobotEvent r = robot_stop_after(rig, t0);
    CHECK_TRUE_TEXT(r.t_us != 0, "kuka_sim logged no stop");
    CHECK_TRUE_TEXT(r.stop == "stop1_braking" || r.stop == "stop1_off", r.stop.c_str());
    worst = std::max(worst, static_cast<double>(e.t_us - trigger) / 1000.0);
    onset_worst = std::max(onset_worst, static_cast<double>(e.t_us - first_bad) / 1000.0);
    robot_worst =
        std::max(robot_worst, static_cast<double>(r.t_us - std::min(r.t_us, e.t_us)) / 1000.0);
    ++done;
    // Let the last impaired datagrams arrive before the reset, and keep the next window more
    // than reject_window_s after this one, so that its first bad frame is not already a second.
    sleep_ms(600);
  }
  CHECK_EQUAL(kRepeats, done);
  row_line(row, "second rejected frame -> FAULT", worst, kCycleMs, done, voided);
  row_line(row, "first rejected frame -> FAULT (info)", onset_worst, 1000.0, done, voided);
  row_line(row, "FAULT -> kuka_sim stop 1", robot_worst, kControllerCycleMs, done, voided);
  CHECK_TRUE(worst <= kCycleMs + scheduling_allowance_ms());
  CHECK_TRUE(robot_worst <= kControllerCycleMs + scheduling_allowance_ms());
}

// Rows whose frames are dropped without consequence: RUN holds through the whole window.
void unchanged_row(const std::string& row, const std::vector<std::string>& impairment) {
  CellRig rig({true, impairment, true, {}});
  for (int attempt = 0; attempt < 3; ++attempt) {
    CHECK_TRUE_TEXT(rig.reach_run(20000), "cell never reached RUN");
    sleep_ms(150);
    if (rig.mode_now() != "RUN") {  // the machine stopped it first: start again
      continue;
    }
    const std::uint64_t t0 = mono_us();
    rig.toggle_impairment();
    sleep_ms(2000);
    rig.toggle_impairment();
    const std::uint64_t t1 = mono_us();
    sleep_ms(600);  // two report lines
    bool void_window = false;
    int changes = 0;
    for (const ModeEvent& e : rig.modes()) {
      if (e.t_us < t0 || e.t_us > t1) continue;
      if (load_fault(e) ||
          (e.mode == "FAULT" && (relay_was_late(rig, t0, e.t_us) ||
                                 overrun_within(rig.overruns(), t0, e.t_us)))) {
        void_window = true;
      }
      ++changes;
    }
    if (void_window) continue;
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
  FAIL("every window was voided by load faults");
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
