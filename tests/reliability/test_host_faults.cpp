// Fault table, host side: the real tracking chain (sim_kinects: four virtual Kinects watching
// the scripted worker -> track_humans -> authenticated HumanSpheres -> safety_mcu -> kuka_sim).
// The tracking process is killed (SIGKILL) or paused (SIGSTOP, later SIGCONT), or the Kinects
// freeze (sim_kinects --freeze-on-signal, SIGUSR1). The robot base is put 8 m away so the worker
// never stops it: every STOP here is the fault's.
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "cell_rig.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "process_util.hpp"
#include "row_checks.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::test;
namespace protocol = hybridcell::protocol;

namespace {

// The frozen-sensor rule of the shipped tracking.json (config/tracking) and the
// virtual Kinects' timing (sim/humans: 30 Hz, latency 50 ms + 10 ms per sensor index, +-10 ms).
constexpr double kFrozenAfterFrames = 3;
constexpr double kKinectPeriodMs = 1000.0 / 30;
constexpr double kKinectLatencyMaxMs = 50 + 10 * 3 + 10;

// The fieldbus is not what these rows test: 3 failed link transactions in a row are tolerated
// (shipped: 1), as in the channel rows, so that a loaded machine does not void every attempt.
RigOptions far_robot() {
  return {false, {}, false, {{"robot_base.position_m", "8 8 0"}, {"max_consecutive_link_errors", "3"}}};
}

class Tracking {
 public:
  explicit Tracking(const CellRig& rig) : rig_(rig) {
    skel_port_ = free_loopback_port(SOCK_DGRAM);
    const pid_t calib = spawn_to_file(
        {HC_BIN_DIR "/sim_kinects", "--scenario", "worker", "--sensors", "4", "--seconds", "0.1",
         "--record", rig.dir() + "/calib.rec", "--calibration-out", rig.dir() + "/sensors.json"},
        rig.dir() + "/calib.out");
    wait_exit(calib);
    start_tracker();
    kinects_ = spawn_to_file({HC_BIN_DIR "/sim_kinects", "--scenario", "worker", "--sensors", "4",
                              "--seconds", "120", "--send",
                              "127.0.0.1:" + std::to_string(skel_port_), "--freeze-on-signal", "all"},
                             rig.dir() + "/sim_kinects.out");
  }
  ~Tracking() {
    for (const pid_t p : {tracker_, kinects_}) {
      if (p <= 0) continue;
      kill(p, SIGCONT);
      kill(p, SIGTERM);
      waitpid(p, nullptr, 0);
    }
  }
  Tracking(const Tracking&) = delete;
  Tracking& operator=(const Tracking&) = delete;

  void start_tracker() {
    tracker_ = spawn_to_file(
        {HC_BIN_DIR "/track_humans", "--calibration", rig_.dir() + "/sensors.json", "--listen",
         "127.0.0.1:" + std::to_string(skel_port_), "--publish",
         "127.0.0.1:" + std::to_string(rig_.mcu_port()), "--bind",
         "127.0.0.1:" + std::to_string(rig_.host_port()), "--key", rig_.key_path(), "--duration",
         "120"},
        rig_.dir() + "/track_humans." + std::to_string(++starts_) + ".out");
  }
  void kill_tracker() {
    kill(tracker_, SIGKILL);
    waitpid(tracker_, nullptr, 0);
    tracker_ = -1;
  }
  pid_t tracker() const { return tracker_; }
  void toggle_freeze() const { kill(kinects_, SIGUSR1); }
  // CLOCK_MONOTONIC µs of sim_kinects' first `event=freeze on` line at or after `since_us`
  // (waiting up to 200 ms for it); 0 if none.
  std::uint64_t freeze_on_after(std::uint64_t since_us) const {
    for (int i = 0; i < 40; ++i) {
      std::ifstream in(rig_.dir() + "/sim_kinects.out");
      std::string line;
      while (std::getline(in, line)) {
        const auto at = line.find("event=freeze on ");
        const auto t = line.find(" t_us=");
        if (at == std::string::npos || t == std::string::npos) continue;
        const std::uint64_t t_us = std::strtoull(line.c_str() + t + 6, nullptr, 10);
        if (t_us >= since_us) return t_us;
      }
      sleep_ms(5);
    }
    return 0;
  }

 private:
  const CellRig& rig_;
  int skel_port_ = 0, starts_ = 0;
  pid_t tracker_ = -1, kinects_ = -1;
};

}  // namespace

TEST_GROUP(HostFaults){};

TEST(HostFaults, KillingTheTrackingProcessStopsWithinTheWatchdogPlusOneCycle) {
  CellRig rig(far_robot());
  Tracking tracking(rig);
  const double bound = kWatchdogMs + kCycleMs;
  RowPlan plan;
  plan.require_released = true;
  plan.settle_ms = 200;
  plan.inject = [&] { tracking.kill_tracker(); };
  plan.clear = [&] { tracking.start_tracker(); };  // a restart: new session, adopted after 0.5 s of silence
  plan.judge = [&](const Attempt& a) {
    const ModeEvent& e = a.left_run;
    CHECK_TRUE_TEXT(e.t_us != 0, "safety_mcu stayed in RUN");
    if (load_fault(e)) return stall_sample(rig, a);
    CHECK_EQUAL(std::string("STOP"), e.mode);
    CHECK_TRUE(e.reasons & protocol::kReasonHumanDataStale);
    // kuka_sim's own watchdog braked before the kill (a stall of safety_mcu): checked a stall.
    if (robot_stop_at(rig.robot(), a.t0_us) != "none") return stall_sample(rig, a);
    const RobotEvent r = rig.robot_stop_after(a.t0_us);
    CHECK_TRUE_TEXT(r.t_us != 0, "kuka_sim logged no stop");
    CHECK_TRUE_TEXT(r.stop == "stop2_ramping" || r.stop == "stop2_holding", r.stop.c_str());
    Sample s;
    s.ms = static_cast<double>(e.t_us - a.t0_us) / 1000.0;
    s.robot_ms = static_cast<double>(r.t_us - std::min(r.t_us, e.t_us)) / 1000.0;
    s.allowance_ms = stall_allowance_ms(rig, a.t0_us, e.t_us);
    return s;
  };
  check_row("tracking killed (SIGKILL)", "kill -> STOP (stale)", run_row(rig, plan), bound,
            "STOP -> kuka_sim stop 2", kControllerCycleMs);
}

// SIGSTOP freezes the host mid-stream; after SIGCONT it sends again with fresh timestamps (what
// it had queued meanwhile is stale data, which the watchdog keeps out), so safety_mcu returns to
// RUN by itself after the hold time: a pause is a STOP, never a FAULT, and needs no reset.
TEST(HostFaults, PausingTheTrackingProcessStopsAndItResumesAfterTheHoldTimeWithoutAReset) {
  CellRig rig(far_robot());
  Tracking tracking(rig);
  const double bound = kWatchdogMs + kCycleMs;
  double resume_worst = 0, resume_best = 1e9;
  RowPlan plan;
  plan.settle_ms = 200;
  plan.inject = [&] { kill(tracking.tracker(), SIGSTOP); };
  plan.judge = [&](const Attempt& a) {
    const ModeEvent& e = a.left_run;
    sleep_ms(1000);
    const std::uint64_t t1 = mono_us();
    kill(tracking.tracker(), SIGCONT);
    const ModeEvent back =
        rig.wait_mode(t1, [](const ModeEvent& m) { return m.mode == "RUN" || m.mode == "FAULT"; }, 4000);
    CHECK_TRUE_TEXT(e.t_us != 0, "safety_mcu stayed in RUN");
    if (load_fault(e)) return stall_sample(rig, a);
    CHECK_EQUAL(std::string("STOP"), e.mode);
    CHECK_TRUE(e.reasons & protocol::kReasonHumanDataStale);
    CHECK_TRUE_TEXT(back.t_us != 0, "no RUN within 4 s of SIGCONT");
    Sample s;
    s.ms = static_cast<double>(e.t_us - a.t0_us) / 1000.0;
    s.allowance_ms = stall_allowance_ms(rig, a.t0_us, e.t_us);
    // A stall FAULT after the resume is the machine's and ends the resume figure (reported and
    // counted, the STOP itself is measured); anything else must be RUN, after the hold time.
    if (load_fault(back)) {
      std::printf(
          "tracking paused: a stall FAULT after SIGCONT (faults 0x%x), resume not measured\n",
          back.faults);
      return s;
    }
    CHECK_EQUAL_TEXT(std::string("RUN"), back.mode, "the pause latched a FAULT");
    const double resume = static_cast<double>(back.t_us - t1) / 1000.0;
    resume_worst = std::max(resume_worst, resume);
    resume_best = std::min(resume_best, resume);
    return s;
  };
  const RowResult res = run_row(rig, plan);
  row_line("tracking paused (SIGSTOP)", "SIGCONT -> RUN, no reset (>= hold 500)", resume_worst, 0,
           res.done, res.stalls + res.early_stalls);
  check_row("tracking paused (SIGSTOP)", "pause -> STOP (stale)", res, bound);
  CHECK_TRUE(resume_best >= 500.0);  // never back before the hold time on fresh data
}

// All four Kinects repeat their last frame with fresh capture times (a hung driver or bridge):
// track_humans' frozen-sensor rule refuses the repeats and reports the worker implausible, and
// safety_mcu stops on it (tracking lost) before the data could go stale. Bound: the rule's
// third repeat is captured within 3 + 1 frame periods of the freeze (the + 1 for a dropped
// frame), arrives a Kinect latency later, and safety_mcu decides in its next cycle.
TEST(HostFaults, FrozenKinectsMakeTheWorkerImplausibleAndStopWithinTheRepeatBound) {
  CellRig rig(far_robot());
  Tracking tracking(rig);
  const double bound = (kFrozenAfterFrames + 1) * kKinectPeriodMs + kKinectLatencyMaxMs + kCycleMs;
  RowPlan plan;
  plan.require_released = true;
  plan.settle_ms = 200;
  plan.inject = [&] { tracking.toggle_freeze(); };
  plan.clear = [&] {
    sleep_ms(100);
    tracking.toggle_freeze();  // live again; the worker stays implausible for frozen_hold_s
  };
  plan.judge = [&](const Attempt& a) {
    const ModeEvent& e = a.left_run;
    CHECK_TRUE_TEXT(e.t_us != 0, "safety_mcu stayed in RUN");
    const std::uint64_t frozen = tracking.freeze_on_after(a.t0_us);
    CHECK_TRUE_TEXT(frozen != 0, "sim_kinects logged no freeze");
    if (load_fault(e)) return stall_sample(rig, a, 1500);
    CHECK_EQUAL(std::string("STOP"), e.mode);
    if ((e.reasons & protocol::kReasonTrackingLost) == 0) {
      // The tracker stalled on the loaded machine before the third repeat reached safety_mcu:
      // the data went stale first and the watchdog stopped the robot, the required reaction to
      // that stall (CI, 2026-12-24). Checked: only the watchdog's causes, and kuka_sim braked.
      constexpr std::uint32_t kWatchdogOnly =
          protocol::kReasonHumanDataStale | protocol::kReasonHoldTime;
      CHECK_TRUE_TEXT((e.reasons & ~kWatchdogOnly) == 0,
                      ("STOP, neither for an implausible track nor for stale data: reasons " +
                       std::to_string(e.reasons))
                          .c_str());
      CHECK_TRUE_TEXT(rig.robot_stop_after(a.t0_us).t_us != 0,
                      "a watchdog STOP, but kuka_sim logged no stop");
      std::printf(
          "Kinects frozen: the data went stale before the repeats were refused (a stall)\n");
      Sample s;
      s.outcome = Outcome::kStall;
      s.pause_ms = 1500;
      return s;
    }
    // kuka_sim's own watchdog braked before the freeze (a stall of safety_mcu): checked a stall.
    if (robot_stop_at(rig.robot(), frozen) != "none") return stall_sample(rig, a, 1500);
    const RobotEvent r = rig.robot_stop_after(a.t0_us);
    CHECK_TRUE_TEXT(r.t_us != 0, "kuka_sim logged no stop");
    CHECK_TRUE_TEXT(r.stop == "stop2_ramping" || r.stop == "stop2_holding", r.stop.c_str());
    Sample s;
    s.ms = static_cast<double>(e.t_us - std::min(e.t_us, frozen)) / 1000.0;
    s.robot_ms = static_cast<double>(r.t_us - std::min(r.t_us, e.t_us)) / 1000.0;
    s.pause_ms = 1500;
    s.allowance_ms = stall_allowance_ms(rig, frozen, e.t_us);
    return s;
  };
  check_row("Kinects frozen", "freeze -> STOP (implausible)", run_row(rig, plan), bound,
            "STOP -> kuka_sim stop 2", kControllerCycleMs);
}
