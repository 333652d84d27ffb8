// The host-side fault rows with the real host: planner_host in the whole simulated cell
// (scripts/demo_full_cell.sh: planner_host, safety_mcu, kuka_sim, sim_world).
// - Paused with SIGSTOP while safety_mcu commands RUN, resumed a second later: safety_mcu must
//   stop on the stale data within the watchdog plus a cycle, return to RUN by itself (no FAULT,
//   no reset) not before the hold time, and planner_host must finish the assembly afterwards
//   with the ground truth held.
// - Killed with SIGKILL while RUN: the same STOP, kuka_sim brakes, and the robot is never released
//   again while nothing sends fresh data.
// Times are safety_mcu's own `t_us` and kuka_sim's `mono_us` (CLOCK_MONOTONIC) against the
// signal's.
#include <dirent.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "cell_rig.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "process_util.hpp"
#include "row_checks.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::test;

namespace {

const std::string kDir = HC_BIN_DIR "/../reliability_cell_host";

std::vector<ModeEvent> modes_in(const std::string& path) {
  std::vector<ModeEvent> out;
  const std::string text = slurp(path);
  std::size_t at = 0;
  while ((at = text.find("event=mode mode=", at)) != std::string::npos) {
    const std::size_t end = text.find('\n', at);
    if (end == std::string::npos) break;  // a line still being written
    const std::string line = text.substr(at, end - at);
    ModeEvent e;
    char mode[8] = {};
    unsigned reasons = 0, faults = 0;
    unsigned long long t = 0;
    const std::size_t t_at = line.find(" t_us=");
    if (std::sscanf(line.c_str(), "event=mode mode=%7s reasons=0x%x faults=0x%x", mode, &reasons, &faults) == 3 &&
        t_at != std::string::npos && std::sscanf(line.c_str() + t_at, " t_us=%llu", &t) == 1) {
      e.mode = mode;
      e.reasons = reasons;
      e.faults = faults;
      e.t_us = t;
      out.push_back(e);
    }
    at = end;
  }
  return out;
}

// The first mode line at or after `since_us` that `pred` accepts, waiting up to `timeout_ms`.
template <typename Pred>
ModeEvent wait_for(const std::string& log, std::uint64_t since_us, Pred pred, int timeout_ms) {
  for (int waited = 0; waited <= timeout_ms; waited += 5) {
    for (const ModeEvent& e : modes_in(log)) {
      if (e.t_us >= since_us && pred(e)) return e;
    }
    sleep_ms(5);
  }
  return ModeEvent{};
}

// planner_host of this run: the process whose command line names the run's event log.
pid_t planner_host_pid(const std::string& dir) {
  DIR* proc = opendir("/proc");
  if (proc == nullptr) return -1;
  pid_t found = -1;
  while (const dirent* d = readdir(proc)) {
    const pid_t pid = static_cast<pid_t>(std::atoi(d->d_name));
    if (pid <= 0) continue;
    const std::string base = std::string("/proc/") + d->d_name;
    std::string cmd = slurp(base + "/cmdline");
    for (char& c : cmd) c = c == '\0' ? ' ' : c;
    if (slurp(base + "/comm") == "planner_host\n" && cmd.find(dir + "/cell.jsonl") != std::string::npos) found = pid;
  }
  closedir(proc);
  return found;
}

struct StopStateLine {
  std::uint64_t t_us = 0;
  std::string stop;
};

// kuka_sim's stop-state changes (`event=stop_state stop=... mono_us=...`).
std::vector<StopStateLine> robot_stops(const std::string& path) {
  std::vector<StopStateLine> out;
  const std::string text = slurp(path);
  std::size_t at = 0;
  while ((at = text.find("event=stop_state stop=", at)) != std::string::npos) {
    const std::size_t end = text.find('\n', at);
    if (end == std::string::npos) break;
    const std::string line = text.substr(at, end - at);
    char stop[24] = {};
    unsigned long long t = 0;
    const std::size_t t_at = line.find(" mono_us=");
    if (std::sscanf(line.c_str(), "event=stop_state stop=%23s", stop) == 1 && t_at != std::string::npos &&
        std::sscanf(line.c_str() + t_at, " mono_us=%llu", &t) == 1) {
      out.push_back({t, stop});
    }
    at = end;
  }
  return out;
}

// Starts the cell late in the assembly and waits until safety_mcu has held RUN for 0.2 s;
// returns planner_host's pid (-1 if either never came).
pid_t start_cell_in_run(pid_t* demo) {
  std::filesystem::remove_all(kDir);
  std::filesystem::create_directories(kDir);
  *demo = spawn_to_file({"/bin/bash", HC_SOURCE_DIR "/scripts/demo_full_cell.sh", "--build", HC_BIN_DIR "/..",
                         "--headless", "--scenario", "none", "--start-after", "SHELL", "--timeout", "400", "--work",
                         kDir},
                        kDir + ".out");
  if (*demo <= 0) return -1;
  const std::string log = kDir + "/safety_mcu.out";
  for (int tries = 0; tries < 600; ++tries) {
    const std::vector<ModeEvent> m = modes_in(log);
    if (!m.empty() && m.back().mode == "RUN" && mono_us() > m.back().t_us + 200'000) return planner_host_pid(kDir);
    sleep_ms(100);
  }
  return -1;
}

// Starts the cell, sends `sig` to planner_host once safety_mcu holds RUN, and returns safety_mcu's
// first mode line after the signal that is not RUN (t_us = 0 if none within 1.5 s).
ModeEvent signal_in_run(int sig, pid_t* demo, pid_t* host, std::uint64_t* t0) {
  *host = start_cell_in_run(demo);
  CHECK(*demo > 0);
  CHECK_TEXT(*host > 0, "the cell never held RUN for 0.2 s within 60 s (or no planner_host)");
  *t0 = mono_us();
  kill(*host, sig);
  return wait_for(kDir + "/safety_mcu.out", *t0, [](const ModeEvent& e) { return e.mode != "RUN"; }, 1500);
}

}  // namespace

TEST_GROUP(CellHostFaults){};

TEST(CellHostFaults, PausingPlannerHostStopsTheCellWhichResumesWithoutAResetAndFinishesTheAssembly) {
  pid_t demo = -1, host = -1;
  std::uint64_t t0 = 0;
  const std::string log = kDir + "/safety_mcu.out";
  const ModeEvent left = signal_in_run(SIGSTOP, &demo, &host, &t0);
  const long paused_ms = static_cast<long>((mono_us() - t0) / 1000);
  if (paused_ms < 1000) sleep_ms(1000 - paused_ms);
  const std::uint64_t t1 = mono_us();
  kill(host, SIGCONT);
  const ModeEvent back = wait_for(log, t1, [](const ModeEvent& e) { return e.mode == "RUN" || e.mode == "FAULT"; }, 30'000);

  const int rc = wait_exit(demo);
  const std::string result = slurp(kDir + "/result");
  const double stop_ms = left.t_us != 0 ? static_cast<double>(left.t_us - t0) / 1000.0 : -1;
  const double resume_ms = back.t_us != 0 ? static_cast<double>(back.t_us - t1) / 1000.0 : -1;
  std::printf("\nROW row=\"planner_host paused (SIGSTOP), whole cell\" measure=\"pause -> STOP (stale)\" ms=%.1f bound=%.1f\n"
              "ROW row=\"planner_host paused (SIGSTOP), whole cell\" measure=\"SIGCONT -> RUN, no reset (>= hold 500)\" ms=%.1f\n"
              "demo exit %d, %s",
              stop_ms, kWatchdogMs + kCycleMs, resume_ms, rc, result.c_str());

  CHECK_TEXT(left.t_us != 0, "safety_mcu stayed in RUN while planner_host was stopped");
  CHECK_EQUAL(std::string("STOP"), left.mode);
  CHECK_TRUE(left.reasons & hybridcell::protocol::kReasonHumanDataStale);
  CHECK_TRUE(stop_ms <= kWatchdogMs + kCycleMs + scheduling_allowance_ms());
  CHECK_TEXT(back.t_us != 0, "no RUN within 30 s of SIGCONT");
  if (load_fault(back)) {
    std::printf("the machine latched a FAULT after the resume (%s): the resume figure is void\n", back.mode.c_str());
  } else {
    CHECK_EQUAL_TEXT(std::string("RUN"), back.mode, "the pause latched a FAULT");
    CHECK_TRUE(resume_ms >= 500.0);  // fresh data must be clear for the hold time first
  }
  // planner_host carried on: the product is complete, the ground truth held, the replay matches.
  STRCMP_EQUAL("host=0 verify=0 replay=0\n", result.c_str());
  LONGS_EQUAL(0, rc);
}

TEST(CellHostFaults, KillingPlannerHostStopsTheCellAndTheRobotIsNeverReleasedAgain) {
  pid_t demo = -1, host = -1;
  std::uint64_t t0 = 0;
  const std::string log = kDir + "/safety_mcu.out";
  const ModeEvent left = signal_in_run(SIGKILL, &demo, &host, &t0);
  sleep_ms(1500);  // nothing sends: the robot must stay stopped
  const std::uint64_t t_end = mono_us();
  const int rc = wait_exit(demo);  // the demo ends when its planner_host is gone
  const std::vector<ModeEvent> modes = modes_in(log);
  const std::vector<StopStateLine> robot = robot_stops(kDir + "/kuka_sim.log");
  StopStateLine braked{};
  bool released_again = false, run_again = false;
  for (const StopStateLine& r : robot) {
    if (r.t_us < t0 || r.t_us > t_end) continue;
    if (braked.t_us == 0 && r.stop != "none") braked = r;
    if (braked.t_us != 0 && r.stop == "none") released_again = true;
  }
  for (const ModeEvent& e : modes) run_again = run_again || (e.t_us > left.t_us && e.t_us <= t_end && e.mode == "RUN");
  const std::string result = slurp(kDir + "/result");
  const double stop_ms = left.t_us != 0 ? static_cast<double>(left.t_us - t0) / 1000.0 : -1;
  const double robot_ms = braked.t_us != 0 && left.t_us != 0 ? (static_cast<double>(braked.t_us) - static_cast<double>(left.t_us)) / 1000.0 : -1;
  std::printf("\nROW row=\"planner_host killed (SIGKILL), whole cell\" measure=\"kill -> STOP (stale)\" ms=%.1f bound=%.1f\n"
              "ROW row=\"planner_host killed (SIGKILL), whole cell\" measure=\"STOP -> kuka_sim %s\" ms=%.1f bound=%.1f\n"
              "demo exit %d, %s",
              stop_ms, kWatchdogMs + kCycleMs, braked.stop.c_str(), robot_ms, kCycleMs + kControllerCycleMs, rc,
              result.c_str());

  CHECK_TEXT(left.t_us != 0, "safety_mcu stayed in RUN after planner_host was killed");
  CHECK_EQUAL(std::string("STOP"), left.mode);
  CHECK_TRUE(left.reasons & hybridcell::protocol::kReasonHumanDataStale);
  CHECK_TRUE(stop_ms <= kWatchdogMs + kCycleMs + scheduling_allowance_ms());
  CHECK_TEXT(braked.t_us != 0, "kuka_sim logged no stop after the kill");
  CHECK_TRUE(robot_ms <= kCycleMs + kControllerCycleMs + scheduling_allowance_ms());
  CHECK_FALSE_TEXT(released_again, "kuka_sim released the robot with nobody sending data");
  CHECK_FALSE_TEXT(run_again, "safety_mcu commanded RUN with nobody sending data");
  // The ground truth held up to the end; the assembly did not complete (planner_host is gone).
  STRCMP_CONTAINS("verify=0", result.c_str());
  CHECK(rc != 0);
}
