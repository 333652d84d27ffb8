// The stop-go decision of one safety cycle: fail-safe rules, speed and separation monitoring,
// hold time, the FAULT latch and the reset/start sequence. Platform-free: time, robot state and
// link outcomes come in as arguments; the command goes out as a value. docs/safety.md lists
// every rule.
//
// Modes (protocol::SafetyMode): RUN (override 100), SLOW (tri-modal: a reduced override near the
// separation; speed scaling: the override of the largest safe speed fraction below 100 %,
// speed_scaling.hpp),
// STOP (stop category 2: safe operational stop, drives on), FAULT (stop category 1, latched).
// STOP causes: no human data yet, human data stale (captured longer ago than the watchdog,
// captured in the future of this clock, or none received for the watchdog), a lost or
// implausible track, a body that is no plausible human (body_plausibility.hpp), separation below
// the required value (speed scaling: that of the smallest speed fraction's scaled roll-out), the
// robot not slowing down to a lowered override (speed scaling, rate_bound.hpp), hold time not
// yet elapsed, start required after a reset.
// FAULT causes: robot link read/write failed, robot state absurd, a second rejected frame within
// the reject window, too many consecutive overruns, the controller stopped itself to
// drives-off, reported speeds that disagree with the motion, a commanded stop not obeyed
// (robot_checks.hpp; this one also sets StopCommand::hardwired_stop until the reset).
// A state is judged at its own time: the read time minus its age (robot_io.hpp). FAULT clears only
// on a rising reset edge while no FAULT cause is present; the robot then stays in STOP until a
// separate rising start edge (IEC 60204-1: a reset alone never starts motion), and still waits out
// the hold time.
//
// Two clocks (issue 18, defect 6): `now_us` is monotonic and drives every internal timer (hold
// time, watchdogs, windows, pulses); `protocol_now_us` is the protocol's common time base and
// is compared only with stamps that come in that base (capture times, plan start times). On one
// machine both are CLOCK_MONOTONIC; with time_base=realtime a clock step then changes data ages
// only, never a timer.
//
// Construction copies the model and config and allocates nothing afterwards; step() neither
// allocates, throws nor blocks; its cost is dominated by compute_separation. Not thread-safe.
#pragma once

#include <cstdint>
#include <limits>

#include "hybridcell/protocol/messages.hpp"
#include "hybridcell/safety/body_plausibility.hpp"
#include "hybridcell/safety/rate_bound.hpp"
#include "hybridcell/safety/robot_checks.hpp"
#include "hybridcell/safety/robot_io.hpp"
#include "hybridcell/safety/robot_model.hpp"
#include "hybridcell/safety/rollout.hpp"
#include "hybridcell/safety/separation.hpp"
#include "hybridcell/safety/speed_scaling.hpp"

namespace hybridcell::safety {

// CycleInputs::protocol_now_us and accept_spheres' `protocol_now_us` default: the protocol's
// time base is the monotonic clock itself.
inline constexpr std::uint64_t kSameClock = UINT64_MAX;

struct MonitorConfig {
  bool tri_modal = false;                      // false: the paper's bi-modal stop-go
  // Speed scaling (issue 21; config `mode = scaling`): RUN / SLOW at the largest safe speed
  // fraction / STOP. Takes precedence over tri_modal.
  bool speed_scaling = false;
  SpeedScalingConfig scaling;
  double slow_margin_m = 0.30;                 // SLOW while gap < required + this (tri-modal)
  std::uint8_t slow_override_pct = 30;         // override commanded in SLOW
  std::uint64_t hold_time_us = 500'000;        // clear this long before RUN resumes
  // While stopped, the separation counts as clear for the hold time only with a margin of
  // separation.human_speed_m_s x this: the distance a person covers while the data ages until
  // the next sphere frame. Without it, a resume decided on a fresh frame is undone a few cycles
  // later by the age term alone (S_h x age grows 6.4 mm per cycle), and a person standing at
  // the threshold makes stop-go chatter. Only the resume waits longer; no STOP comes later.
  // 0: no margin.
  std::uint64_t resume_age_margin_us = 0;
  std::uint64_t human_watchdog_us = 100'000;   // older human data => STOP
  // A capture time later than this cycle's protocol time by more than this is from the future
  // (a host clock glitch): STOP. Exclusive: exactly this far ahead is accepted.
  std::uint64_t max_capture_future_us = 1'000;
  // IEC 60204-1 asks for a deliberate start after a reset; this also asks for one after the
  // process started (a restarted safety_mcu then never resumes motion by itself).
  bool start_required_at_startup = false;
  std::uint64_t reject_window_us = 1'000'000;  // second rejected frame within => FAULT
  // Overruns are counted by their length (issue 19 §4): a step that comes k periods late counts
  // k missed cycles; this many in a row => FAULT.
  std::uint32_t max_consecutive_overruns = 3;
  std::uint64_t cycle_period_us = 4'000;  // the loop's period, to count missed cycles
  // The reaction-time budget: the command in force at the controller may be older than
  // T_r's safety_mcu share allows only if no good write happened for longer than this; then
  // FAULT (the configuration derives it: extra_reaction_s - one cycle, app_config.cpp).
  std::uint64_t max_write_gap_us = 8'000;
  // How long a forwarded reset request stays asserted: the controller samples its inputs at its
  // own cycle (4 ms in kuka_sim, 12 ms on a KR C4 PLC task), so a one-cycle pulse can fall
  // between two samples and the acknowledge is lost.
  std::uint64_t reset_pulse_us = 24'000;
  // The controller may stop itself to drives-off (its heartbeat watchdog, an emergency stop).
  // Read in a cycle that did not command stop 1, that is a latched FAULT: the robot stays off
  // until the operator's reset is forwarded. For this long after a reset the controller is
  // given time to acknowledge and bring its drives back before it counts again.
  std::uint64_t controller_ack_grace_us = 200'000;
  // Link read/write failures in a row that latch FAULT. 1 (default): the first one does, as
  // issue 3 asks. Larger values tolerate shorter runs, the way a safety fieldbus's watchdog
  // does: a cycle without a fresh robot state is judged from the last good state, rolled out
  // from the time it was measured with its age added to the reaction time, so the robot's
  // motion since then is inside the swept volume; without a good state yet it is STOP. A failed
  // write delays a command by up to N - 1 cycles: the configuration adds that to
  // rollout.extra_reaction_s (app_config.cpp), the caller must do the same.
  std::uint32_t max_consecutive_link_errors = 1;
  double joint_limit_tolerance_rad = 0.035;  // measured beyond the limits by more => absurd
  double speed_tolerance = 1.10;             // |qd| above max speed x this => absurd
  RolloutConfig rollout;
  SeparationConfig separation;
  BodyPlausibilityConfig body;
  RobotCheckConfig robot_checks;
  // The largest thing the gripper may carry, swept when no plan (with its own payload) is used.
  Payload max_payload;
};

struct CycleInputs {
  std::uint64_t now_us = 0;           // monotonic time of this cycle
  std::uint64_t protocol_now_us = kSameClock;  // the same instant in the protocol time base
  bool robot_read_ok = false;         // the link's read() returned kOk this cycle
  bool robot_write_ok = true;         // the previous cycle's write() returned kOk
  const RobotState* robot = nullptr;  // valid when robot_read_ok
  std::uint32_t rejected_frames = 0;  // frames the receiver checkers rejected since last cycle
  bool overrun = false;               // the previous cycle finished after its deadline
  bool reset_input = false;  // level of the local, authorised reset input (edge-detected here)
  bool start_input = false;  // level of the local, authorised start input (edge-detected here)
};

struct CycleResult {
  protocol::SafetyMode mode = protocol::SafetyMode::kStop;
  std::uint32_t reasons = protocol::kReasonStartup;  // SafetyReason bits holding it below RUN
  std::uint32_t fault_flags = 0;                     // latched FAULT causes
  StopCommand command;
  bool separation_computed = false;
  SeparationResult separation;
  RolloutSource rollout_source = RolloutSource::kWorstCase;
  PlanVerdict plan_verdict = PlanVerdict::kAbsent;
  double horizon_s = 0;
  RobotCheckFault robot_check = RobotCheckFault::kNone;  // the last robot-check fault found
  // Speed scaling only: this cycle's search (allowed_pct 0 when it did not run or found none).
  ScalingResult scaling;
};

// What the last cycle's speed-scaling search read (for benchmarks and tests; valid until the
// next step, only when CycleResult::scaling.probes > 0).
struct ScalingView {
  const SpeedScaling* scaling = nullptr;
  ScalingInput input;
  const RobotState* state = nullptr;
  const Rollout* rollout = nullptr;
  const SeparationResult* separation = nullptr;  // the stop roll-out's, before the search
  const SeparationPrefix* prefix = nullptr;
};

struct MonitorCounters {
  std::uint64_t cycles = 0;
  std::uint32_t overruns = 0;
  std::uint32_t missed_cycles = 0;       // cycles lost to overruns, counted by length
  std::uint64_t longest_write_gap_us = 0;  // most time seen between two good writes
  std::uint32_t rejected_frames = 0;
  std::uint32_t link_errors = 0;
  std::uint32_t tolerated_link_errors = 0;  // judged from the last good state, not FAULT
  std::uint32_t longest_link_error_run = 0;  // most failed cycles in a row seen
  std::uint32_t absurd_robot_states = 0;
  std::uint32_t stale_spheres_ignored = 0;  // accepted frames older than the data we hold
  std::uint32_t implausible_bodies = 0;     // accepted frames judged no plausible body
  std::uint32_t resets = 0;
  std::uint32_t starts = 0;  // start edges that released a required start
  std::uint64_t scaled_cycles = 0;      // speed scaling: cycles commanded below 100 %
  std::uint32_t speed_not_reduced = 0;  // speed scaling: cycles faster than the override allows
  std::uint64_t resume_deferred_cycles = 0;  // stopped cycles clear, but not by the resume margin
};

class SafetyMonitor {
 public:
  SafetyMonitor(const RobotModel& model, const MonitorConfig& config);

  // Frames accepted by the receiver checkers; `now_us` is the monotonic acceptance time,
  // `protocol_now_us` the same instant in the protocol time base. A message whose capture is
  // older than the held one is ignored (a slower sensor path must not make old positions look
  // current), unless the held capture lies in the future of `protocol_now_us`: held data can
  // never block newer data because of its stamp.
  void accept_spheres(const protocol::HumanSpheres& msg, std::uint64_t now_us,
                      std::uint64_t protocol_now_us = kSameClock);
  void accept_plan(const protocol::RobotPlan& plan, std::uint64_t now_us);

  // One cycle's decision. The reference stays valid until the next call.
  const CycleResult& step(const CycleInputs& in);

  // Before the first step: the heartbeat the caller last sent the controller itself (start-up
  // writes), so the commands' heartbeats, and the echo check, continue from it.
  void continue_heartbeat(std::uint16_t last_sent) { heartbeat_ = last_sent; }

  const MonitorCounters& counters() const { return counters_; }
  ScalingView scaling_view() const;
  const MonitorConfig& config() const { return config_; }
  const RobotModel& model() const { return model_; }

 private:
  bool robot_state_plausible(const RobotState& s) const;
  std::uint32_t fault_causes(const CycleInputs& in);
  // `robot`: the state to judge the roll-out from (nullptr: none usable), measured at
  // `robot_us`; a state older than `in.now_us` lengthens the roll-out by its age.
  std::uint32_t stop_causes(const CycleInputs& in, const RobotState* robot, std::uint64_t robot_us,
                            bool* slow);
  std::uint32_t human_data_causes(const CycleInputs& in, double* age_s) const;
  void reset_and_start(const CycleInputs& in, std::uint32_t faults_now);

  RobotModel model_;
  MonitorConfig config_;
  HumanSnapshot humans_;
  bool have_humans_ = false;
  std::uint64_t humans_received_us_ = 0;  // monotonic
  BodyVerdict body_verdict_ = BodyVerdict::kPlausible;
  PlanInput plan_;
  std::uint64_t plan_received_us_ = 0;  // monotonic; plan_.received_us is set per cycle
  Rollout rollout_;
  Payload payload_;  // what this cycle sweeps with the tool
  SeparationWorkspace workspace_;
  CycleResult result_;
  MonitorCounters counters_;
  bool started_ = false;
  std::uint64_t last_stop_cause_us_ = 0;
  std::uint64_t last_slow_cause_us_ = 0;
  bool have_reject_ = false;
  std::uint64_t last_reject_us_ = 0;
  std::uint32_t consecutive_overruns_ = 0;
  bool have_prev_step_ = false;
  std::uint64_t prev_step_us_ = 0;
  std::uint64_t last_good_write_us_ = 0;
  std::uint32_t consecutive_link_errors_ = 0;
  bool link_error_now_ = false;  // this cycle's link failed but is below the FAULT count
  bool have_good_state_ = false;  // last plausible state read, for tolerated link errors
  RobotState good_state_{};
  RobotState checked_state_{};  // this cycle's state with the cross-checked speeds
  RobotChecks robot_checks_;
  SpeedScaling scaling_;
  FractionCommand fraction_;
  OverrideRateBound rate_;
  SeparationPrefix prefix_;
  ScalingInput scaling_input_;  // the last search's input
  const RobotState* scaling_state_ = nullptr;
  SeparationResult stop_separation_;  // the stop roll-out's result the last search read
  // This cycle's gap - required of the comparison that decides whether the robot may move at
  // all (bi-modal: the separation; scaling: the slowest fraction's); -inf when not computed.
  double resume_clearance_m_ = -std::numeric_limits<double>::infinity();
  std::uint64_t good_state_us_ = 0;
  bool last_reset_input_ = false;
  bool reset_pulse_ = false;
  std::uint64_t reset_pulse_from_us_ = 0;
  bool have_reset_ = false;
  std::uint64_t last_reset_us_ = 0;
  bool last_start_input_ = false;
  bool start_required_ = false;
  std::uint16_t heartbeat_ = 0;
};

}  // namespace hybridcell::safety
