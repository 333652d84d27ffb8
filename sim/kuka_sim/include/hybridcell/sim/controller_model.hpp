// The simulated KR C4's motion and safety behaviour, platform-free: time is an argument and
// nothing here touches a socket, so tests can run it faster than real time.
//
// Motion: jobs are joint-space polylines; the path parameter advances at the controller cycle
// with a path-speed factor lambda in [0, 1] (1 = the waypoint's speed at 100 % override).
// lambda follows override/100 with a ramp: up by 1 per accel_time_s, down by 1 per
// override_ramp_s (a lowered override, as a KR C4 ramps $OV_PRO), and slows down ahead of the
// last waypoint so the path ends at standstill.
//
// Safety (the KUKA stop categories, as the fieldbus bits map to them):
//   stop 2 requested  -> path-synchronous braking: lambda ramps linearly to 0, so every axis
//                        decelerates along the path and all stop together, at the time the
//                        slowest axis needs from its speed (kuka_sim's own braking data,
//                        braking_data.hpp, stretched by 1 / brake_wear); then holds
//                        (kStop2Holding, drives on); released -> motion resumes.
//   stop 1 requested  -> the same ramp with the STOP 1 data, then drives off (kStop1Off);
//                        leaving it needs stop 1 released and a reset edge (acknowledge).
//   heartbeat frozen  -> the controller's own watchdog: stop 1, latched until reset.
//   bad command block -> stop 2 (drives on): its bits are not trusted, so its stop 1 bit
//                        neither drops nor restores the drives and its reset is ignored. A
//                        bad block does not feed the heartbeat watchdog either, so bad blocks
//                        for longer than heartbeat_timeout_s end in stop 1 (latched).
// Before the first valid command the robot holds (kStop2Holding).
//
// Behaviour faults (issue 19 §3: to prove safety_mcu's stop-effect monitor branch by branch),
// one at a time, set with set_behaviour_fault(); the command echo and the heartbeat stay honest
// under every one of them. Braking faults act on the safety stops (stop 1, stop 2, the watchdog,
// a bad block); a job abort still ramps normally.
//   kIgnoreStop2  the stop 2 bit is ignored: the job goes on at the commanded override and the
//                 stop state reads kNone. Stop 1, the watchdog and a bad block still brake.
//   kNoBrake      a stop is acknowledged (kStop2Ramping / kStop1Braking) but lambda stays: the
//                 arm keeps its path speed, the drives stay on; only a job's last waypoint ends
//                 the motion (the job's own end-of-path ramp), then the stop completes.
//   kSlowBrake    the path-synchronous ramp runs slow_brake_factor x as long (default 3),
//                 still along the path; the stop states are the normal ones.
//   kQdZero       report() gives qd = 0 for every joint; q and the arm move normally.
//   kFreezeState  report() holds q and qd at their values when the fault was set; heartbeat,
//                 echo, stop state, program and flags stay live; the arm moves (and brakes
//                 when asked) as without the fault.
//   kIgnoreOverride  the commanded override is ignored: the job runs at 100 % whatever the
//                 override (and reports the commanded one); the safety stops still brake.
// true_report() is what the arm really does (kuka_sim's trace, the ground truth); it is report()
// whenever no reporting fault is active.
#pragma once

#include <array>

#include <cstdint>
#include <deque>
#include <string>

#include "hybridcell/hw/fieldbus_map.hpp"
#include "hybridcell/hw/motion_job.hpp"
#include "hybridcell/safety/robot_model.hpp"
#include "hybridcell/sim/braking_data.hpp"

namespace hybridcell::sim {

struct ControllerConfig {
  double cycle_s = 0.004;             // interpolation cycle
  double accel_time_s = 0.25;         // lambda ramp 0 -> 1 when starting or resuming
  // lambda ramp 1 -> 0 when the override is lowered (issue 21: safety_mcu's speed scaling
  // assumes at most its scaling_override_ramp_s).
  double override_ramp_s = 0.25;
  // Safety loop heartbeat unchanged this long -> stop 1. Two of safety_mcu's 4 ms cycles: the
  // reaction-time budget counts it (issue 19 §4, safety_mcu's controller_watchdog_s).
  double heartbeat_timeout_s = 0.008;
  // How the simulated robot brakes (kuka_sim's own file, never safety_mcu's stopping data) and
  // how worn its brakes are: (0, 1], deceleration x brake_wear, braking time / brake_wear.
  std::string braking_file = default_braking_file();
  double brake_wear = 1.0;
  safety::ControllerMode mode = safety::ControllerMode::kExt;
  // Posture at power-on (rad), the first joint_count entries; a real controller starts where
  // the arm was left, usually its home posture. Default: zero, clamped into the limits.
  bool has_initial_q = false;
  std::array<double, safety::kMaxRobotJoints> initial_q_rad{};
  // kSlowBrake: braking time x this, >= 1 (the fault request carries only a duration).
  double slow_brake_factor = 3.0;
};

enum class BehaviourFault : std::uint8_t {
  kNone,
  kIgnoreStop2,
  kNoBrake,
  kSlowBrake,
  kQdZero,
  kFreezeState,
  kIgnoreOverride
};

class ControllerModel {
 public:
  // The model must be finalized (parse_robot_model does that). Throws std::invalid_argument
  // on an unusable config (cycle <= 0, ...): configuration time only.
  ControllerModel(const safety::RobotModel& robot, const ControllerConfig& config);

  // A command block decoded from the fieldbus at `now_s`.
  void on_command(const safety::StopCommand& cmd, double now_s);
  // A command block that failed its CRC or consistency check.
  void on_bad_command(double now_s);
  // The hardwired safe stop input (a KR C4's X11 safe input, wired to safety_mcu's separate
  // stop output): open => STOP 0, drives off at once and the arm stopped by its brakes, whatever
  // the fieldbus says and whatever behaviour fault is active; latched until the input is closed
  // again and a reset edge arrives.
  void set_safe_stop_input(bool open) { safe_stop_open_ = open; }

  // Queues a job; returns its initial status (kQueued, or kRejected with a reason).
  hw::MotionStatus submit(const hw::MotionJob& job);
  // Advances one cycle to `now_s` (dt = now_s - previous call, capped at 4 cycles).
  void step(double now_s);

  // Sets the behaviour fault at `now_s` for `duration_s` (<= 0: until replaced or cleared
  // with kNone); replaces any active one. It ends at the first step() at or after its end.
  void set_behaviour_fault(BehaviourFault fault, double now_s, double duration_s);
  BehaviourFault behaviour_fault() const { return fault_; }

  // The fieldbus state as the controller reports it (reporting faults applied).
  hw::ControllerReport report() const;
  // The state as it really is: what the arm does, whatever it reports.
  hw::ControllerReport true_report() const;
  // Status of the current (or last finished) job.
  hw::MotionStatus job_status() const;
  // Status updates produced since the last call (job state changes), oldest first.
  std::deque<hw::MotionStatus> take_events();

  const safety::RobotModel& robot() const { return robot_; }
  safety::StopState stop_state() const { return stop_; }
  bool drives_on() const { return drives_on_; }
  bool watchdog_tripped() const { return watchdog_tripped_; }
  double lambda() const { return lambda_; }
  // The stop category the controller is asked for as of the last step: 1 (stop 1 or the
  // watchdog), 2 (stop 2, no command yet, or a bad block), 0 (none). For kuka_sim's trace.
  int requested_stop_category() const;
  // Path-synchronous braking time (s) for stop category 1 or 2 with every axis at full speed,
  // and from the current joint speeds (what a stop requested now takes), wear included.
  double braking_time_s(int category) const;
  double path_braking_time_s(int category) const;
  void set_joints(const hw::JointArray& q);  // teleport (test setup only)

 private:
  void update_stop_state(double now_s);
  void advance(double dt, double lambda_before);
  void finish_job(hw::JobState state, const std::string& msg);
  double segment_time(std::size_t seg) const;

  safety::RobotModel robot_;
  ControllerConfig config_;
  BrakingData braking_;
  hw::JointArray q_{};
  hw::JointArray qd_{};
  double lambda_ = 0.0;
  double brake_rate_ = 0.0;  // lambda per second while braking
  safety::StopState stop_ = safety::StopState::kStop2Holding;
  bool drives_on_ = true;
  bool watchdog_tripped_ = false;
  bool have_command_ = false;
  bool bad_command_ = false;
  bool safe_stop_open_ = false;
  safety::StopCommand cmd_;
  bool last_reset_ = false;
  double last_heartbeat_change_s_ = 0.0;
  double last_step_s_ = -1.0;
  std::uint16_t heartbeat_ = 0;
  std::uint16_t command_echo_ = 0;
  BehaviourFault fault_ = BehaviourFault::kNone;
  bool fault_ends_ = false;
  double fault_until_s_ = 0.0;
  hw::JointArray frozen_q_{};
  hw::JointArray frozen_qd_{};

  std::deque<hw::MotionJob> queue_;
  bool job_active_ = false;
  bool aborting_ = false;
  std::string abort_message_;
  hw::MotionJob job_;
  hw::JointArray seg_start_{};
  std::size_t seg_ = 0;
  double s_ = 0.0;  // 0..1 along the current segment
  bool gripper_closed_ = false;
  hw::MotionStatus last_status_;
  std::deque<hw::MotionStatus> events_;
};

}  // namespace hybridcell::sim
