// The cell as real processes for the fault-table tests: kuka_sim, safety_mcu (authenticated,
// shipped configuration with test ports) and optionally udp_impair between the host and
// safety_mcu, plus a host stand-in thread (tests/common/fake_host.hpp) that sends HumanSpheres
// (one person 6 m away) and a "hold still" RobotPlan at 30 Hz. Everything the tests measure
// comes from the processes' own logs, stamped with CLOCK_MONOTONIC µs on this one machine:
// safety_mcu's `event=mode ... t_us=`, kuka_sim's `event=stop_state ... mono_us=` and
// udp_impair's `--trace`.
//
// Test-only. A rig owns its processes and its work directory (/tmp/hc_rel.XXXXXX, kept when the
// test failed); the destructor ends the processes it started, by pid.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "hybridcell/protocol/clock.hpp"

namespace hybridcell::test {

// CLOCK_MONOTONIC µs: the clock of every log line the rig reads.
inline std::uint64_t mono_us() { return protocol::monotonic_us(); }

// The test's timing allowance on top of a rule's bound, for the OS scheduling the three
// processes on a shared 2-core machine: 2 safety cycles, times HC_TIMING_SLACK if set.
double scheduling_allowance_ms();

struct ModeEvent {
  std::uint64_t t_us = 0;
  std::string mode;  // RUN SLOW STOP FAULT
  std::uint32_t reasons = 0, faults = 0;
};

struct RobotEvent {  // kuka_sim stop-state change
  std::uint64_t t_us = 0;
  std::string stop;  // none stop2_ramping stop2_holding stop1_braking stop1_off stop0
  bool drives_on = true;
};

struct Delivery {  // one line of udp_impair's trace
  std::uint64_t t_us = 0;
  std::string kind;  // clean original reordered duplicate replay foreign
  bool corrupted = false, truncated = false;
  unsigned type = 0, seq = 0;
  std::uint64_t ts_us = 0;  // the frame's send timestamp (the host's CLOCK_MONOTONIC)
  std::size_t len = 0;
  std::size_t bit = 0;  // the bit a corruption flipped (udp_impair's trace), if corrupted
};

struct Toggle {
  std::uint64_t t_us = 0;
  bool on = false;
  std::uint64_t last_forward_us = 0;
};

struct RigOptions {
  bool proxy = true;                      // host -> udp_impair -> safety_mcu
  std::vector<std::string> impairment;    // udp_impair options for its fault windows
  bool host_thread = true;                // false: the test brings its own host
  std::vector<std::pair<std::string, std::string>> config;  // safety_mcu.conf overrides
};

// The robot side of the rig, beyond RigOptions (a separate struct: the suites brace-initialise
// RigOptions field by field). Defaults: as before.
struct RobotRigOptions {
  // The hardwired stop wired up (issue 19 §3): kuka_sim --x11-file <dir>/x11 and safety_mcu's
  // hardwired_stop_file = <dir>/x11. Off: neither (the fieldbus stop only).
  bool hardwired_stop = false;
  bool sim_trace = false;             // kuka_sim --trace <dir>/kuka_trace (complete after end_sim)
  std::vector<std::string> sim_args;  // more kuka_sim options (--initial-q ...)
};

class FakeHost;

class CellRig {
 public:
  explicit CellRig(const RigOptions& options, const RobotRigOptions& robot = {});
  ~CellRig();
  CellRig(const CellRig&) = delete;
  CellRig& operator=(const CellRig&) = delete;

  const std::string& dir() const { return dir_; }
  const std::string& key_path() const { return key_path_; }
  int mcu_port() const { return mcu_port_; }      // safety_mcu's UDP port
  int host_port() const { return host_port_; }    // where safety_mcu sends its status
  int motion_port() const { return motion_port_; }
  int modbus_port() const { return modbus_port_; }
  int proxy_port() const { return proxy_port_; }  // udp_impair's host-facing port
  pid_t mcu_pid() const { return mcu_; }

  void toggle_impairment() const;  // SIGUSR1 to udp_impair
  void local_reset() const;        // the operator's reset, then start, on the control socket

  // Brings the cell to RUN with the robot released: waits for safety_mcu's RUN line and
  // kuka_sim's release, pressing the local reset as an operator would when a FAULT is latched
  // or the controller dropped its drives on its own. False after `timeout_ms`.
  bool reach_run(int timeout_ms);
  // Waits for a mode line after `since_us` that satisfies `pred`; the event or t_us = 0.
  ModeEvent wait_mode(std::uint64_t since_us, const std::function<bool(const ModeEvent&)>& pred,
                      int timeout_ms) const;
  std::string mode_now() const;  // last logged mode ("" before the first)
  // kuka_sim's last logged stop state is "none" (released), waiting up to 300 ms for it.
  bool robot_released() const;
  // kuka_sim's first stop-state change away from "none" at or after `since_us`, waiting up to
  // 300 ms for it; t_us = 0 if none came.
  RobotEvent robot_stop_after(std::uint64_t since_us) const;

  std::vector<ModeEvent> modes() const;
  // Cycles that safety_mcu itself logged as overruns (woke or finished after the next deadline):
  // the machine, not the fault, delayed the loop there. CLOCK_MONOTONIC µs of the late wake.
  std::vector<std::uint64_t> overruns() const;
  // Cycles of kuka_sim that woke more than a controller cycle late (its "event=late" lines):
  // CLOCK_MONOTONIC µs of the late wake-up.
  std::vector<std::uint64_t> robot_late_cycles() const;
  std::vector<RobotEvent> robot() const;
  std::vector<Delivery> deliveries() const;
  std::vector<Toggle> toggles() const;
  std::string mcu_log() const;
  // Sends a kuka_sim fault request over the motion channel (kind as in docs/fieldbus.md).
  bool inject_robot_fault(const std::string& kind, std::uint32_t ms) const;
  // The host thread stops sending (true) or sends again (false): safety_mcu's data go stale.
  // No effect without the host thread.
  void pause_host(bool paused) const;
  // Ends kuka_sim now (SIGTERM, it closes its --trace file); safety_mcu then loses its link.
  void end_sim();

 private:
  std::string dir_, key_path_;
  int modbus_port_ = 0, motion_port_ = 0, mcu_port_ = 0, host_port_ = 0, proxy_port_ = 0;
  pid_t sim_ = -1, mcu_ = -1, proxy_ = -1;
  std::unique_ptr<FakeHost> host_;
};

// True when an overrun lies in [from_us, to_us].
bool overrun_within(const std::vector<std::uint64_t>& overruns, std::uint64_t from_us,
                    std::uint64_t to_us);

// First robot stop-state change away from "none" at or after `since_us`; t_us = 0 if none.
RobotEvent first_robot_stop(const std::vector<RobotEvent>& events, std::uint64_t since_us);
// kuka_sim's stop state at `t_us` (the last change at or before it), "" before the first.
std::string robot_stop_at(const std::vector<RobotEvent>& events, std::uint64_t t_us);
// The mode in force at `t_us` (the last event at or before it), "" before the first.
std::string mode_at(const std::vector<ModeEvent>& events, std::uint64_t t_us);

}  // namespace hybridcell::test
