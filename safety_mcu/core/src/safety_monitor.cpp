#include "hybridcell/safety/safety_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hybridcell::safety {

using protocol::SafetyMode;

namespace {

bool controller_stopped_itself(StopState s) {
  return s == StopState::kStop1Braking || s == StopState::kStop1Off || s == StopState::kStop0;
}

std::uint64_t protocol_time(std::uint64_t now_us, std::uint64_t protocol_now_us) {
  return protocol_now_us == kSameClock ? now_us : protocol_now_us;
}

// `event_us` (monotonic, not after `now_us`) expressed in the protocol time base.
std::uint64_t to_protocol(std::uint64_t event_us, std::uint64_t now_us, std::uint64_t pnow) {
  const std::uint64_t ago = now_us > event_us ? now_us - event_us : 0;
  return pnow > ago ? pnow - ago : 0;
}

}  // namespace

SafetyMonitor::SafetyMonitor(const RobotModel& model, const MonitorConfig& config)
    : model_(model),
      config_(config),
      robot_checks_(model_, config_.rollout, config_.robot_checks),
      scaling_(model_, config_.scaling, config_.separation, config_.rollout,
               SpeedEnvelopeConfig{config_.robot_checks.envelope_tolerance_rad_s,
                                   config_.scaling.speed_tolerance},
               config_.speed_tolerance),
      fraction_(config_.scaling),
      rate_(1.0 / std::max(config_.scaling.override_ramp_s, 1e-3), scaling_.slowest_brake_per_s(),
            model_.reaction_time_s + config_.rollout.extra_reaction_s),
      start_required_(config.start_required_at_startup) {}

void SafetyMonitor::accept_spheres(const protocol::HumanSpheres& msg, std::uint64_t now_us,
                                   std::uint64_t protocol_now_us) {
  const std::uint64_t pnow = protocol_time(now_us, protocol_now_us);
  // A frame can be fresh by sequence yet carry an older capture (a slower sensor path): never
  // let it replace newer data, or stale positions would look current. Held data stamped in the
  // future is no reference: it would otherwise block every genuine frame until its stamp.
  const bool held_from_future = humans_.capture_time_us > pnow + config_.max_capture_future_us;
  if (have_humans_ && msg.capture_time_us < humans_.capture_time_us && !held_from_future) {
    ++counters_.stale_spheres_ignored;
    return;
  }
  const double received_s =
      have_humans_ ? static_cast<double>(now_us - humans_received_us_) * 1e-6 : 0.0;
  body_verdict_ = judge_bodies(msg, have_humans_ ? &humans_ : nullptr, received_s, config_.body);
  if (body_verdict_ != BodyVerdict::kPlausible) ++counters_.implausible_bodies;
  make_snapshot(msg, &humans_);
  have_humans_ = true;
  humans_received_us_ = now_us;
}

void SafetyMonitor::accept_plan(const protocol::RobotPlan& plan, std::uint64_t now_us) {
  plan_.present = true;
  plan_received_us_ = now_us;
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
    // The command written last cycle: what the controller must echo and obey now.
    const bool written_stop = result_.command.safety_stop_1 || result_.command.safety_stop_2;
    const RobotCheckFault rf =
        robot_checks_.update(*in.robot, in.now_us, written_stop,
                           counters_.cycles > 1 && in.robot_write_ok,
                             heartbeat_, &checked_state_);
    if (rf == RobotCheckFault::kSpeedMismatch) {
      f |= protocol::kReasonSpeedMismatch;
    } else if (rf != RobotCheckFault::kNone) {
      f |= protocol::kReasonStopIneffective;
    }
    if (rf != RobotCheckFault::kNone) result_.robot_check = rf;
    have_good_state_ = true;
    good_state_ = checked_state_;
    // Measured when the controller's heartbeat last moved, not when it was read.
    good_state_us_ = in.now_us - std::min(in.now_us, in.robot->age_us);
  } else if ((f & (protocol::kReasonFieldbus | protocol::kReasonRobotState)) != 0) {
    have_good_state_ = false;  // a FAULT: after the reset only a fresh state counts
    robot_checks_.restart();
  }
  for (std::uint32_t i = 0; i < in.rejected_frames; ++i) {
    ++counters_.rejected_frames;
    if (have_reject_ && in.now_us - last_reject_us_ <= config_.reject_window_us) {
      f |= protocol::kReasonRejectedFrames;
    }
    have_reject_ = true;
    last_reject_us_ = in.now_us;
  }
  // A stall counts by its length: the cycles it swallowed, not as one overrun.
  const std::uint64_t step_gap = have_prev_step_ ? in.now_us - prev_step_us_ : 0;
  const std::uint64_t period = config_.cycle_period_us;
  const std::uint64_t missed =
      period > 0 && step_gap > period ? (step_gap - period / 2) / period : 0;
  if (in.overrun || missed > 0) {
    ++counters_.overruns;
    counters_.missed_cycles += static_cast<std::uint32_t>(missed);
    consecutive_overruns_ += static_cast<std::uint32_t>(std::max<std::uint64_t>(missed, 1));
  } else {
    consecutive_overruns_ = 0;
  }
  if (consecutive_overruns_ >= config_.max_consecutive_overruns) f |= protocol::kReasonOverrun;
  // The reaction-time budget: the previous cycle's write, when it succeeded, happened at the
  // previous step; a command older than the budget may be a RUN the roll-out no longer covers.
  if (!have_prev_step_) {
    last_good_write_us_ = in.now_us;
  } else if (in.robot_write_ok) {
    last_good_write_us_ = prev_step_us_;
  }
  const std::uint64_t write_gap = in.now_us - last_good_write_us_;
  counters_.longest_write_gap_us = std::max(counters_.longest_write_gap_us, write_gap);
  // A write that failed because the link did is that fault already, not a stall of the loop.
  if (write_gap > config_.max_write_gap_us && (f & protocol::kReasonFieldbus) == 0) {
    f |= protocol::kReasonOverrun;
  }
  have_prev_step_ = true;
  prev_step_us_ = in.now_us;
  return f;
}

std::uint32_t SafetyMonitor::human_data_causes(const CycleInputs& in, double* age_s) const {
  std::uint32_t s = 0;
  const std::uint64_t pnow = protocol_time(in.now_us, in.protocol_now_us);
  // The age is signed: a capture ahead of this clock is no "age 0" but data that cannot be
  // (issue 18, defect 1). The receive watchdog runs on the monotonic clock, so a step of the
  // protocol clock cannot keep held data alive either.
  const std::uint64_t cap = humans_.capture_time_us;
  const bool ahead = cap > pnow;
  const std::uint64_t magnitude = ahead ? cap - pnow : pnow - cap;
  if ((ahead && magnitude > config_.max_capture_future_us) ||
      (!ahead && magnitude > config_.human_watchdog_us) ||
      in.now_us - humans_received_us_ > config_.human_watchdog_us) {
    s |= protocol::kReasonHumanDataStale;
  }
  *age_s = ahead ? 0.0 : static_cast<double>(magnitude) * 1e-6;
  for (std::size_t h = 0; h < humans_.human_count; ++h) {
    if (humans_.state[h] == protocol::TrackingState::kLost ||
        humans_.state[h] == protocol::TrackingState::kImplausible) {
      s |= protocol::kReasonTrackingLost;
    }
  }
  if (body_verdict_ != BodyVerdict::kPlausible) s |= protocol::kReasonHumanImplausible;
  return s;
}

std::uint32_t SafetyMonitor::stop_causes(const CycleInputs& in, const RobotState* robot,
                                         std::uint64_t robot_us, bool* slow) {
  std::uint32_t s = 0;
  *slow = false;
  result_.separation_computed = false;
  resume_clearance_m_ = -std::numeric_limits<double>::infinity();
  if (!have_humans_) return s | protocol::kReasonNoHumanData;
  double age_s = 0;
  s |= human_data_causes(in, &age_s);
  if (robot == nullptr) return s;
  // A state measured earlier is rolled out from its own time, over a reaction time longer by
  // its age: the robot may have gone on moving under the last command since then.
  RolloutConfig rollout_config = config_.rollout;
  const std::uint64_t state_age_us = in.now_us > robot_us ? in.now_us - robot_us : 0;
  rollout_config.extra_reaction_s += static_cast<double>(state_age_us) * 1e-6;
  // The roll-out compares the plan's stamps (protocol time base) with the state's time, and the
  // plan's age with its reception: both go into the protocol base here, the age measured on
  // the monotonic clock.
  const std::uint64_t pnow = protocol_time(in.now_us, in.protocol_now_us);
  plan_.received_us = to_protocol(plan_received_us_, in.now_us, pnow);
  compute_rollout(model_, rollout_config, *robot, plan_, to_protocol(robot_us, in.now_us, pnow),
                  &rollout_);
  // The held part: as the plan declares it while the plan is used, else the largest one.
  if (rollout_.source == RolloutSource::kPlan) {
    payload_.count = std::min<std::size_t>(plan_.plan.payload_count, protocol::kMaxPayloadCapsules);
    payload_.capsules = plan_.plan.payload;
  } else {
    payload_ = config_.max_payload;
  }
  const bool scaling = config_.speed_scaling;
  ScalingInput si;
  SpeedEnvelopeConfig env;
  env.tolerance_rad_s = config_.robot_checks.envelope_tolerance_rad_s;
  env.tolerance_frac = config_.scaling.speed_tolerance;
  // The rate bound in force since the oldest state the judged speed looked at (its finite
  // difference spans up to kSpeedWindow cycles): the verified speed and the scaled roll-outs
  // use the same one.
  const std::uint64_t window_us = kSpeedWindow * config_.cycle_period_us;
  const double rate = rate_.since(robot_us > window_us ? robot_us - window_us : 0);
  if (scaling) {
    si.reaction_s = model_.reaction_time_s + rollout_config.extra_reaction_s;
    si.rate_bound = verified_rate(model_, env, rate);
    si.rate_schedule = verified_rate(model_, env, rate_.schedule(in.now_us));
    si.stop_horizon_s = rollout_.horizon_s;
    si.data_age_s = age_s;
    si.reported_uncertainty_m = humans_.reported_uncertainty_m;
    if (rollout_.source == RolloutSource::kPlan) scaling_.path_speed(plan_.plan, rollout_, &si);
    for (std::size_t c = 0; c < payload_.count && c < protocol::kMaxPayloadCapsules; ++c) {
      const protocol::PayloadCapsule& pc = payload_.capsules[c];
      si.payload_reach_m =
          std::max({si.payload_reach_m, Eigen::Vector3d(pc.a[0], pc.a[1], pc.a[2]).norm(),
                    Eigen::Vector3d(pc.b[0], pc.b[1], pc.b[2]).norm()});
    }
    // A scaled plan roll-out is a prefix of the plan's path: extend the stop roll-out as far as
    // lambda_min and lambda = 1 need, in steps as long as the stop roll-out's.
    const double to_us = scaling_.plan_extension_to_us(si, rollout_);
    if (rollout_.source == RolloutSource::kPlan && to_us > rollout_.plan_to_us) {
      const double span = rollout_.plan_to_us - rollout_.plan_from_us;
      const double steps = std::ceil(static_cast<double>(rollout_.stop_interval_count) *
                                     (to_us - rollout_.plan_to_us) / std::max(span, 1.0));
      const auto count = static_cast<std::size_t>(
          std::clamp(steps, 1.0, static_cast<double>(kMaxRolloutIntervals)));
      (void)extend_plan_rollout(model_, rollout_config, plan_, to_us, count, &rollout_);
    }
    prefix_.floor_m = scaling_.least_required_m(si);
  }
  compute_separation(model_, config_.separation, rollout_, humans_, age_s, payload_, &workspace_,
                     &result_.separation, scaling ? &prefix_ : nullptr);
  result_.separation_computed = true;
  result_.rollout_source = rollout_.source;
  result_.plan_verdict = rollout_.plan_verdict;
  result_.horizon_s = rollout_.horizon_s;
  const double gap = result_.separation.min_gap_m;
  const double req = result_.separation.required_m;
  if (!scaling) {
    // `!(gap >= req)` so that a NaN gap counts as a violation.
    if (!(gap >= req)) s |= protocol::kReasonSeparation;
    if (gap >= req) resume_clearance_m_ = gap - req;
    if (config_.tri_modal && !(gap >= req + config_.slow_margin_m)) *slow = true;
    return s;
  }
  // The largest lambda whose scaled roll-out keeps the separation; none down to lambda_min:
  // STOP. The status then shows the decisive comparison (the allowed lambda's, or
  // lambda_min's), not the stop roll-out's.
  scaling_.search(si, *robot, rollout_, result_.separation, prefix_, &result_.scaling);
  scaling_input_ = si;
  scaling_state_ = robot;
  stop_separation_ = result_.separation;
  if (result_.scaling.allowed_pct == 0) s |= protocol::kReasonSeparation;
  if (result_.scaling.allowed_pct != 0) resume_clearance_m_ = result_.scaling.floor_clearance_m;
  result_.separation.min_gap_m = result_.scaling.gap_m;
  result_.separation.required_m = result_.scaling.required_m;
  // Verified speed: the scaled roll-outs hold only while the robot keeps to the override. It
  // is checked while stopping too (the bound then falls no faster than the slowest brake), so
  // a robot that has not slowed keeps the STOP; the stop-effect monitor judges the braking.
  if (!speed_within_rate(model_, env, *robot, rollout_, rate)) {
    s |= protocol::kReasonSpeedNotReduced;
    ++counters_.speed_not_reduced;
  }
  return s;
}

ScalingView SafetyMonitor::scaling_view() const {
  ScalingView v;
  v.scaling = &scaling_;
  v.input = scaling_input_;
  v.state = scaling_state_;
  v.rollout = &rollout_;
  v.separation = &stop_separation_;
  v.prefix = &prefix_;
  return v;
}

void SafetyMonitor::reset_and_start(const CycleInputs& in, std::uint32_t faults_now) {
  const bool reset_edge = in.reset_input && !last_reset_input_;
  last_reset_input_ = in.reset_input;
  const bool start_edge = in.start_input && !last_start_input_;
  last_start_input_ = in.start_input;
  // The start is judged before this cycle's reset: a start in the same cycle as the reset (or
  // before it, while FAULT is latched) is not the separate action IEC 60204-1 asks for.
  if (start_edge && start_required_ && result_.fault_flags == 0 && faults_now == 0) {
    start_required_ = false;
    ++counters_.starts;
  }
  result_.command.reset_request = false;
  // A local reset edge while no fault cause remains is forwarded to the controller even when
  // nothing is latched here: the controller may have dropped its drives on its own (its
  // heartbeat watchdog), and only an acknowledged reset brings them back. Either way motion
  // then needs a start.
  if (reset_edge && faults_now == 0) {
    if (result_.fault_flags != 0) {
      result_.fault_flags = 0;
      last_stop_cause_us_ = in.now_us;
      ++counters_.resets;
    }
    start_required_ = true;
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
}

const CycleResult& SafetyMonitor::step(const CycleInputs& in) {
  ++counters_.cycles;
  const bool was_stopped = result_.mode == SafetyMode::kStop;  // the previous cycle's mode
  if (!started_) {
    started_ = true;
    last_stop_cause_us_ = in.now_us;  // the hold time runs from start-up too
    last_slow_cause_us_ = in.now_us;
  }
  const std::uint32_t faults_now = fault_causes(in);
  result_.scaling = ScalingResult{};
  if (config_.speed_scaling) rate_.update(in.now_us);
  const bool robot_ok =
      (faults_now & (protocol::kReasonFieldbus | protocol::kReasonRobotState)) == 0;
  const RobotState* judged = nullptr;
  std::uint64_t judged_us = in.now_us;
  if (robot_ok && !link_error_now_) {
    judged = &good_state_;  // this cycle's state, speeds cross-checked, at its own time
    judged_us = good_state_us_;
  } else if (robot_ok && have_good_state_) {
    ++counters_.tolerated_link_errors;
    judged = &good_state_;
    judged_us = good_state_us_;
  }
  bool slow = false;
  std::uint32_t stops_now = stop_causes(in, judged, judged_us, &slow);
  if (robot_ok && judged == nullptr) stops_now |= protocol::kReasonFieldbus;

  reset_and_start(in, faults_now);
  result_.fault_flags |= faults_now;
  // Not a cause that blocks the reset (only the forwarded reset can bring the drives back), so
  // it is latched here rather than in fault_causes().
  if (result_.fault_flags == 0 && have_good_state_ && !link_error_now_ && robot_ok &&
      controller_stopped_itself(good_state_.stop) &&
      !(have_reset_ && in.now_us - last_reset_us_ < config_.controller_ack_grace_us)) {
    result_.fault_flags |= protocol::kReasonControllerStopped;
  }

  if (start_required_) stops_now |= protocol::kReasonStartRequired;
  if (stops_now != 0 || result_.fault_flags != 0) {
    last_stop_cause_us_ = in.now_us;
  } else if (was_stopped && config_.resume_age_margin_us > 0 &&
             !(resume_clearance_m_ >= config_.separation.human_speed_m_s *
                                          static_cast<double>(config_.resume_age_margin_us) *
                                          1e-6)) {
    // Clear, but not by the margin: the hold time starts over (MonitorConfig).
    last_stop_cause_us_ = in.now_us;
    ++counters_.resume_deferred_cycles;
  }
  if (slow) last_slow_cause_us_ = in.now_us;
  const bool holding = in.now_us - last_stop_cause_us_ < config_.hold_time_us;
  const bool slow_hold =
      config_.tri_modal && in.now_us - last_slow_cause_us_ < config_.hold_time_us;

  StopCommand& cmd = result_.command;
  // Once the controller's stop or its speed signals are proven wrong, the fieldbus alone is not
  // trusted to stop it (a frozen state hides whether it brakes).
  cmd.hardwired_stop =
      (result_.fault_flags & (protocol::kReasonStopIneffective | protocol::kReasonSpeedMismatch)) != 0;
  const bool stopping = result_.fault_flags != 0 || stops_now != 0 || holding;
  const std::uint8_t scaled_pct =
      config_.speed_scaling
          ? fraction_.update(stopping ? std::uint8_t{0} : result_.scaling.allowed_pct, in.now_us)
          : std::uint8_t{100};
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
  } else if (config_.speed_scaling && scaled_pct < 100) {
    // Running at the largest safe speed fraction: SLOW, held there by the human's nearness.
    result_.mode = SafetyMode::kSlow;
    result_.reasons = protocol::kReasonSeparation;
    cmd.safety_stop_1 = false;
    cmd.safety_stop_2 = false;
    cmd.override_pct = scaled_pct;
    ++counters_.scaled_cycles;
  } else if (!config_.speed_scaling && (slow || slow_hold)) {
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
  if (config_.speed_scaling) {
    rate_.commanded(in.now_us, cmd.override_pct, cmd.safety_stop_1 || cmd.safety_stop_2);
  }
  return result_;
}

}  // namespace hybridcell::safety
