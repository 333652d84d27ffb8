// Fault table, host side: the real tracking chain (sim_kinects: four virtual Kinects watching
// the scripted worker -> track_humans -> authenticated HumanSpheres -> safety_mcu -> kuka_sim).
// The tracking process is killed (SIGKILL) or paused (SIGSTOP, later SIGCONT). The robot base is
// put 8 m away so the worker never stops it: every STOP here is the watchdog's.
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>

#include <algorithm>
#include <string>

#include "cell_rig.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "process_util.hpp"
#include "row_checks.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::test;
namespace protocol = hybridcell::protocol;

namespace {

constexpr int kRepeats = 3;

RigOptions far_robot() {
  return {false, {}, false, {{"robot_base.position_m", "8 8 0"}}};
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
                              "127.0.0.1:" + std::to_string(skel_port_)},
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

 private:
  const CellRig& rig_;
  int skel_port_ = 0, starts_ = 0;
  pid_t tracker_ = -1, kinects_ = -1;
};

bool not_run(const ModeEvent& e) { return e.mode != "RUN"; }

RobotEvent robot_stop_after(const CellRig& rig, std::uint64_t since_us) {
  for (int i = 0; i < 60; ++i) {
    const RobotEvent r = first_robot_stop(rig.robot(), since_us);
    if (r.t_us != 0) return r;
    sleep_ms(5);
  }
  return RobotEvent{};
}

}  // namespace

TEST_GROUP(HostFaults){};

TEST(HostFaults, KillingTheTrackingProcessStopsWithinTheWatchdogPlusOneCycle) {
  CellRig rig(far_robot());
  Tracking tracking(rig);
  const double bound = kWatchdogMs + kCycleMs;
  double worst = 0, robot_worst = 0;
  int done = 0, voided = 0;
  for (int attempt = 0; attempt < kRepeats + 3 && done < kRepeats; ++attempt) {
    CHECK_TRUE_TEXT(rig.reach_run(20000), "cell never reached RUN");
    CHECK_TRUE_TEXT(rig.robot_released(), "safety_mcu in RUN but kuka_sim not released");
    sleep_ms(200);
    if (rig.mode_now() != "RUN") {  // the machine stopped it first: start again
      ++voided;
      continue;
    }
    const std::uint64_t t0 = mono_us();
    tracking.kill_tracker();
    const ModeEvent e = rig.wait_mode(t0, not_run, 1500);
    CHECK_TRUE_TEXT(e.t_us != 0, "safety_mcu stayed in RUN");
    tracking.start_tracker();  // a restart: new session, adopted after 0.5 s of silence
    if (load_fault(e) || overrun_within(rig.overruns(), t0, e.t_us)) {
      ++voided;
      continue;
    }
    CHECK_EQUAL(std::string("STOP"), e.mode);
    CHECK_TRUE(e.reasons & protocol::kReasonHumanDataStale);
    const RobotEvent r = robot_stop_after(rig, t0);
    CHECK_TRUE_TEXT(r.t_us != 0, "kuka_sim logged no stop");
    CHECK_TRUE_TEXT(r.stop == "stop2_ramping" || r.stop == "stop2_holding", r.stop.c_str());
    worst = std::max(worst, static_cast<double>(e.t_us - t0) / 1000.0);
    robot_worst =
        std::max(robot_worst, static_cast<double>(r.t_us - std::min(r.t_us, e.t_us)) / 1000.0);
    ++done;
  }
  CHECK_EQUAL(kRepeats, done);
  row_line("tracking killed (SIGKILL)", "kill -> STOP (stale)", worst, bound, done, voided);
  row_line("tracking killed (SIGKILL)", "STOP -> kuka_sim stop 2", robot_worst, kControllerCycleMs,
           done, voided);
  CHECK_TRUE(worst <= bound + scheduling_allowance_ms());
  CHECK_TRUE(robot_worst <= kControllerCycleMs + scheduling_allowance_ms());
}

// SIGSTOP freezes the host mid-stream; after SIGCONT it sends again with fresh timestamps (what
// it had queued meanwhile is stale data, which the watchdog keeps out), so safety_mcu returns to
// RUN by itself after the hold time: a pause is a STOP, never a FAULT, and needs no reset.
TEST(HostFaults, PausingTheTrackingProcessStopsAndItResumesAfterTheHoldTimeWithoutAReset) {
  CellRig rig(far_robot());
  Tracking tracking(rig);
  const double bound = kWatchdogMs + kCycleMs;
  double worst = 0, resume_worst = 0, resume_best = 1e9;
  int done = 0, voided = 0;
  for (int attempt = 0; attempt < kRepeats + 3 && done < kRepeats; ++attempt) {
    CHECK_TRUE_TEXT(rig.reach_run(20000), "cell never reached RUN");
    sleep_ms(200);
    if (rig.mode_now() != "RUN") {  // the machine stopped it first: start again
      ++voided;
      continue;
    }
    const std::uint64_t t0 = mono_us();
    kill(tracking.tracker(), SIGSTOP);
    const ModeEvent e = rig.wait_mode(t0, not_run, 1500);
    sleep_ms(1000);
    const std::uint64_t t1 = mono_us();
    kill(tracking.tracker(), SIGCONT);
    const ModeEvent back =
        rig.wait_mode(t1, [](const ModeEvent& m) { return m.mode == "RUN" || m.mode == "FAULT"; },
                      4000);
    CHECK_TRUE_TEXT(e.t_us != 0, "safety_mcu stayed in RUN");
    if (load_fault(e) || load_fault(back) || overrun_within(rig.overruns(), t0, e.t_us)) {
      ++voided;
      continue;
    }
    CHECK_EQUAL(std::string("STOP"), e.mode);
    CHECK_TRUE(e.reasons & protocol::kReasonHumanDataStale);
    CHECK_TRUE_TEXT(back.t_us != 0, "no RUN within 4 s of SIGCONT");
    CHECK_EQUAL_TEXT(std::string("RUN"), back.mode, "the pause latched a FAULT");
    worst = std::max(worst, static_cast<double>(e.t_us - t0) / 1000.0);
    const double resume = static_cast<double>(back.t_us - t1) / 1000.0;
    resume_worst = std::max(resume_worst, resume);
    resume_best = std::min(resume_best, resume);
    ++done;
  }
  CHECK_EQUAL(kRepeats, done);
  row_line("tracking paused (SIGSTOP)", "pause -> STOP (stale)", worst, bound, done, voided);
  row_line("tracking paused (SIGSTOP)", "SIGCONT -> RUN, no reset (>= hold 500)", resume_worst,
           0, done, voided);
  CHECK_TRUE(worst <= bound + scheduling_allowance_ms());
  CHECK_TRUE(resume_best >= 500.0);  // never back before the hold time on fresh data
}
