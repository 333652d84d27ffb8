#include "hybridcell/safety/safety_monitor.hpp"

#include <cmath>

namespace hybridcell::safety {

using protocol::SafetyMode;

namespace {

bool controller_stopped_itself(StopState s) {
  return s == StopState::kStop1Braking || s == StopState::kStop1Off || s == StopState::kStop0;
}

}  // namespace

SafetyMonitor::SafetyMonitor(const RobotModel& model, const MonitorConfig& config)
    : model_(model), config_(config) {}

void SafetyMonitor::accept_spheres(const protocol::HumanSpheres& msg, std::uint64_t /*now_us*/) {
  // A frame can be fresh by sequence yet carry an older capture (a slower sensor path): never
  // let it replace newer data, or stale positions would look current.
  if (have_humans_ && msg.capture_time_us < humans_.capture_time_us) {
    ++counters_.stale_spheres_ignored;
    return;
  }
  make_snapshot(msg, &humans_);
  have_humans_ = true;
}

void SafetyMonitor::accept_plan(const protocol::RobotPlan& plan, std::uint64_t now_us) {
  plan_.present = true;
  plan_.received_us = now_us;
  plan_.plan = plan;
}

bool SafetyMonitor::robot_state_plausible(const RobotState& s) const {
  if (s.joint_count != model_.joint_count) return false;
  for (std::size_t j = 0; j < model_.joint_count; ++j) {
    const JointModel& jm = model_.joints[j];
    if (!std::isfinite(s.q[j]) || !std::isfinite(s.qd[j])) return false;
    if (s.q[j] < jm.min_rad - config_.joint_limit_tolerance_rad ||
        s.q[j] > jm.max_rad + config_.joint_limit_tolerance_rad) {
      return false;
    }
    if (std::abs(s.qd[j]) > jm.max_speed_rad_s * config_.speed_tolerance) return false;
  }
  return true;
}

std::uint32_t SafetyMonitor::fault_causes(const CycleInputs& in) {
  std::uint32_t f = 0;
  link_error_now_ = false;
  const bool have_state = in.robot_read_ok && in.robot != nullptr;
  if (!have_state || !in.robot_write_ok) {
    ++counters_.link_errors;
    ++consecutive_link_errors_;
    if (consecutive_link_errors_ > counters_.longest_link_error_run) {
      counters_.longest_link_error_run = consecutive_link_errors_;
    }
    if (consecutive_link_errors_ >= config_.max_consecutive_link_errors) {
      f |= protocol::kReasonFieldbus;
    } else {
      link_error_now_ = true;
    }
  } else {
    consecutive_link_errors_ = 0;
  }
  // A state read in a cycle whose previous write failed is still a measurement: check it.
  if (have_state && !robot_state_plausible(*in.robot)) {
    ++counters_.absurd_robot_states;
    f |= protocol::kReasonRobotState;
  }
  if (have_state && (f & protocol::kReasonRobotState) == 0) {
    have_good_state_ = true;
    good_state_ = *in.robot;
    good_state_us_ = in.now_us;
  } else if ((f & (protocol::kReasonFieldbus | protocol::kReasonRobotState)) != 0) {
    have_good_state_ = false;  // a FAULT: after the reset only a fresh state counts
  }
  for (std::uint32_t i = 0; i < in.rejected_frames; ++i) {
    ++counters_.rejected_frames;
    if (have_reject_ && in.now_us - last_reject_us_ <= config_.reject_window_us) {
      f |= protocol::kReasonRejectedFrames;
    }
    have_reject_ = true;
    last_reject_us_ = in.now_us;
  }
  if (in.overrun) {
    ++counters_.overruns;
    ++consecutive_overruns_;
  } else {
    consecutive_overruns_ = 0;
  }
  if (consecutive_overruns_ >= config_.max_consecutive_overruns) f |= protocol::kReasonOverrun;
  return f;
}

std::uint32_t SafetyMonitor::stop_causes(const CycleInputs& in, const RobotState* robot,
                                         std::uint64_t robot_us, bool* slow) {
  std::uint32_t s = 0;
  *slow = false;
  result_.separation_computed = false;
  if (!have_humans_) return s | protocol::kReasonNoHumanData;
  const std::uint64_t cap = humans_.capture_time_us;
  const std::uint64_t age_us = in.now_us > cap ? in.now_us - cap : 0;
  if (age_us > config_.human_watchdog_us) s |= protocol::kReasonHumanDataStale;
  for (std::size_t h = 0; h < humans_.human_count; ++h) {
    if (humans_.state[h] == protocol::TrackingState::kLost ||
        humans_.state[h] == protocol::TrackingState::kImplausible) {
      s |= protocol::kReasonTrackingLost;
    }
  }
  if (robot == nullptr) return s;
  // A state measured earlier is rolled out from its own time, over a reaction time longer by
  // its age: the robot may have gone on moving under the last command since then.
  RolloutConfig rollout_config = config_.rollout;
  const std::uint64_t state_age_us = in.now_us > robot_us ? in.now_us - robot_us : 0;
  rollout_config.extra_reaction_s += static_cast<double>(state_age_us) * 1e-6;
  compute_rollout(model_, rollout_config, *robot, plan_, robot_us, &rollout_);
  compute_separation(model_, config_.separation, rollout_, humans_,
                     static_cast<double>(age_us) * 1e-6, &workspace_, &result_.separation);
  result_.separation_computed = true;
  result_.rollout_source = rollout_.source;
  result_.plan_verdict = rollout_.plan_verdict;
  result_.horizon_s = rollout_.horizon_s;
  const double gap = result_.separation.min_gap_m;
  const double req = result_.separation.required_m;
  // `!(gap >= req)` so that a NaN gap counts as a violation.
  if (!(gap >= req)) s |= protocol::kReasonSeparation;
  if (config_.tri_modal && !(gap >= req + config_.slow_margin_m)) *slow = true;
  return s;
}

const CycleResult& SafetyMonitor::step(const CycleInputs& in) {
  ++counters_.cycles;
  if (!started_) {
    started_ = true;
    last_stop_cause_us_ = in.now_us;  // the hold time runs from start-up too
    last_slow_cause_us_ = in.now_us;
  }
  const std::uint32_t faults_now = fault_causes(in);
  const bool robot_ok =
      (faults_now & (protocol::kReasonFieldbus | protocol::kReasonRobotState)) == 0;
  const RobotState* judged = nullptr;
  std::uint64_t judged_us = in.now_us;
  if (robot_ok && !link_error_now_) {
    judged = in.robot;
  } else if (robot_ok && have_good_state_) {
    ++counters_.tolerated_link_errors;
    judged = &good_state_;
    judged_us = good_state_us_;
  }
  bool slow = false;
  std::uint32_t stops_now = stop_causes(in, judged, judged_us, &slow);
  if (robot_ok && judged == nullptr) stops_now |= protocol::kReasonFieldbus;

  const bool reset_edge = in.reset_input && !last_reset_input_;
  last_reset_input_ = in.reset_input;
  result_.command.reset_request = false;
  // A local reset edge while no fault cause remains is forwarded to the controller even when
  // nothing is latched here: the controller may have dropped its drives on its own (its
  // heartbeat watchdog), and only an acknowledged reset brings them back.
  if (reset_edge && faults_now == 0) {
    if (result_.fault_flags != 0) {
      result_.fault_flags = 0;
      last_stop_cause_us_ = in.now_us;
      ++counters_.resets;
    }
    reset_pulse_ = true;
    reset_pulse_from_us_ = in.now_us;
    have_reset_ = true;
    last_reset_us_ = in.now_us;
  }
  // One pulse per edge, held for reset_pulse_us so the controller's sampling cannot miss it;
  // a fault cause ends it at once.
  if (reset_pulse_ &&
      (faults_now != 0 || in.now_us - reset_pulse_from_us_ >= config_.reset_pulse_us)) {
    reset_pulse_ = false;
  }
  result_.command.reset_request = reset_pulse_;
  result_.fault_flags |= faults_now;
  // Not a cause that blocks the reset (only the forwarded reset can bring the drives back), so
  // it is latched here rather than in fault_causes().
  if (result_.fault_flags == 0 && have_good_state_ && good_state_us_ == in.now_us &&
      controller_stopped_itself(good_state_.stop) &&
      !(have_reset_ && in.now_us - last_reset_us_ < config_.controller_ack_grace_us)) {
    result_.fault_flags |= protocol::kReasonControllerStopped;
  }

  if (stops_now != 0 || result_.fault_flags != 0) last_stop_cause_us_ = in.now_us;
  if (slow) last_slow_cause_us_ = in.now_us;
  const bool holding = in.now_us - last_stop_cause_us_ < config_.hold_time_us;
  const bool slow_hold =
      config_.tri_modal && in.now_us - last_slow_cause_us_ < config_.hold_time_us;

  StopCommand& cmd = result_.command;
  if (result_.fault_flags != 0) {
    result_.mode = SafetyMode::kFault;
    result_.reasons = result_.fault_flags | stops_now | protocol::kReasonResetRequired;
    cmd.safety_stop_1 = true;
    cmd.safety_stop_2 = true;
    cmd.override_pct = 0;
  } else if (stops_now != 0 || holding) {
    result_.mode = SafetyMode::kStop;
    result_.reasons = stops_now | (stops_now == 0 ? protocol::kReasonHoldTime : 0u);
    cmd.safety_stop_1 = false;
    cmd.safety_stop_2 = true;
    cmd.override_pct = 0;
  } else if (slow || slow_hold) {
    result_.mode = SafetyMode::kSlow;
    result_.reasons = protocol::kReasonSeparation;
    cmd.safety_stop_1 = false;
    cmd.safety_stop_2 = false;
    cmd.override_pct = config_.slow_override_pct;
  } else {
    result_.mode = SafetyMode::kRun;
    result_.reasons = protocol::kReasonNone;
    cmd.safety_stop_1 = false;
    cmd.safety_stop_2 = false;
    cmd.override_pct = 100;
  }
  cmd.heartbeat = ++heartbeat_;
  return result_;
}

}  // namespace hybridcell::safety
