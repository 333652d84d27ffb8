// Trust no single robot signal, and prove that a commanded stop happened (issue 19 §2, §3).
//
// Speed cross-check: the reported joint speed qd is compared with the change of the reported
// position over the last kSpeedWindow states (each at its own time: read time minus the
// state's age, robot_io.hpp). The roll-out then uses, per joint, whichever of the two is larger
// in magnitude, so a controller reporting qd = 0 while the arm moves cannot shrink the swept
// volume; when they disagree beyond tolerance + max_accel x window for speed_mismatch_cycles
// cycles in a row, the check reports a fault.
//
// Stop effect: from the first cycle whose written command asked for a stop (category 1 or 2),
//   - the controller must echo a recent command: the low 8 bits of its command echo at most
//     max_echo_lag_cycles (plus the failed writes since the last good one) behind the last
//     command sent (checked in every cycle, stop or not), and it must not flag the command
//     block as bad;
//   - it must report a stop state (anything but kNone) within the reaction time + one cycle;
//   - every joint speed must stay inside the braking envelope until standstill: up to the
//     reaction time |qd| <= v0 + a t, then the path-synchronous ramp from the roll-out's braking
//     time (rollout.hpp) down to zero, plus envelope_tolerance_rad_s + envelope_tolerance_frac.
// Any of these failing is "stop not effective": the caller latches FAULT and drives the
// hardwired stop output (docs/safety.md "Stop-effect monitoring").
//
// Allocation-free, no exceptions; O(joints) per cycle. Not thread-safe. Time is an argument.
#pragma once

#include <array>
#include <cstdint>

#include "hybridcell/safety/robot_io.hpp"
#include "hybridcell/safety/robot_model.hpp"
#include "hybridcell/safety/rollout.hpp"

namespace hybridcell::safety {

inline constexpr std::size_t kSpeedWindow = 4;  // states kept for the finite difference

struct RobotCheckConfig {
  double speed_mismatch_rad_s = 0.15;       // on top of max_accel x window
  std::uint32_t speed_mismatch_cycles = 5;  // in a row => fault
  std::uint32_t max_echo_lag_cycles = 4;    // 16 ms at 4 ms: a KR C4 PLC samples every 12 ms
  double stop_ack_slack_s = 0.004;          // on top of the reaction time for the stop state
  double envelope_tolerance_rad_s = 0.05;
  double envelope_tolerance_frac = 0.10;
  double rest_speed_rad_s = 0.01;  // every joint slower: standstill, the stop is proven
};

enum class RobotCheckFault : std::uint8_t {
  kNone = 0,
  kSpeedMismatch,     // qd disagrees with the motion of q
  kEchoMissing,       // the controller does not echo our commands
  kCommandRejected,   // the controller flags the command block as bad
  kStopNotAcknowledged,  // no stop state within the reaction time
  kOutsideEnvelope,   // a joint faster than the braking envelope allows
};
const char* to_string(RobotCheckFault f);

class RobotChecks {
 public:
  RobotChecks(const RobotModel& model, const RolloutConfig& rollout,
              const RobotCheckConfig& config);

  // One cycle with a state read at `now_us` (monotonic). `written_stop`: the command written
  // last cycle asked for a stop; `written_ok`: that write succeeded; `written_heartbeat`: its
  // heartbeat. Returns the fault found this cycle (kNone: none), and fills `*judged` with the
  // state the roll-out must use (the larger of reported and observed speed per joint).
  RobotCheckFault update(const RobotState& s, std::uint64_t now_us, bool written_stop,
                         bool written_ok, std::uint16_t written_heartbeat, RobotState* judged);

  // Forget the history (after a link fault: the next state starts a new window).
  void restart();

  bool stop_monitored() const { return stopping_; }

 private:
  RobotCheckFault check_speed(const RobotState& s, std::uint64_t t_us, RobotState* judged);
  RobotCheckFault check_echo(const RobotState& s, bool written_ok, std::uint16_t hb);
  RobotCheckFault check_stop(const RobotState& judged, std::uint64_t now_us, bool written_stop);

  const RobotModel& model_;
  RolloutConfig rollout_;
  RobotCheckConfig config_;
  std::array<JointVector, kSpeedWindow> q_{};
  std::array<std::uint64_t, kSpeedWindow> t_{};
  std::size_t count_ = 0, head_ = 0;
  std::uint32_t mismatch_run_ = 0;
  bool have_written_ = false;
  std::uint32_t since_good_ = 0;  // cycles since the last write that succeeded
  bool stopping_ = false;
  std::uint64_t stop_from_us_ = 0;
  JointVector v_after_{};  // per joint, speed bound when braking begins
  double reaction_s_ = 0, braking_s_ = 0;
};

}  // namespace hybridcell::safety
