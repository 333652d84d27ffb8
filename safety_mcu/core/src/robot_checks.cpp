#include "hybridcell/safety/robot_checks.hpp"

#include <algorithm>
#include <cmath>

namespace hybridcell::safety {

const char* to_string(RobotCheckFault f) {
  switch (f) {
    case RobotCheckFault::kNone: return "none";
    case RobotCheckFault::kSpeedMismatch: return "speed mismatch";
    case RobotCheckFault::kEchoMissing: return "command echo missing";
    case RobotCheckFault::kCommandRejected: return "command rejected";
    case RobotCheckFault::kStopNotAcknowledged: return "stop not acknowledged";
    case RobotCheckFault::kOutsideEnvelope: return "outside the braking envelope";
  }
  return "?";
}

RobotChecks::RobotChecks(const RobotModel& model, const RolloutConfig& rollout,
                         const RobotCheckConfig& config)
    : model_(model), rollout_(rollout), config_(config) {}

void RobotChecks::restart() {
  count_ = 0;
  head_ = 0;
  mismatch_run_ = 0;
}

RobotCheckFault RobotChecks::update(const RobotState& s, std::uint64_t now_us, bool written_stop,
                                    bool written_ok, std::uint16_t written_heartbeat,
                                    RobotState* judged) {
  *judged = s;
  const std::uint64_t t_us = now_us > s.age_us ? now_us - s.age_us : 0;
  const RobotCheckFault speed = check_speed(s, t_us, judged);
  const RobotCheckFault echo = check_echo(s, written_ok, written_heartbeat);
  const RobotCheckFault stop = check_stop(*judged, now_us, written_stop && written_ok);
  if (speed != RobotCheckFault::kNone) return speed;
  if (echo != RobotCheckFault::kNone) return echo;
  return stop;
}

RobotCheckFault RobotChecks::check_speed(const RobotState& s, std::uint64_t t_us,
                                         RobotState* judged) {
  // The oldest state of the window is the reference; one stamped at the same time as the newest
  // (a controller that did not update) adds nothing and is replaced.
  const std::size_t oldest = count_ < kSpeedWindow ? 0 : head_;
  const bool have_reference = count_ > 0 && t_us > t_[oldest];
  bool mismatch = false;
  if (have_reference) {
    const double dt = static_cast<double>(t_us - t_[oldest]) * 1e-6;
    for (std::size_t j = 0; j < model_.joint_count; ++j) {
      const double observed = (s.q[j] - q_[oldest][j]) / dt;
      const double reported = s.qd[j];
      // A finite difference averages over the window: the speed may change by a x dt within it.
      const double allowed = config_.speed_mismatch_rad_s + model_.joints[j].max_accel_rad_s2 * dt;
      if (!(std::abs(std::abs(observed) - std::abs(reported)) <= allowed)) mismatch = true;
      if (std::abs(observed) > std::abs(reported)) judged->qd[j] = observed;
    }
  }
  if (count_ == 0 || t_us > t_[(head_ + kSpeedWindow - 1) % kSpeedWindow]) {
    q_[head_] = s.q;
    t_[head_] = t_us;
    head_ = (head_ + 1) % kSpeedWindow;
    count_ = std::min(count_ + 1, kSpeedWindow);
  }
  mismatch_run_ = mismatch ? mismatch_run_ + 1 : 0;
  return mismatch_run_ >= config_.speed_mismatch_cycles ? RobotCheckFault::kSpeedMismatch
                                                        : RobotCheckFault::kNone;
}

RobotCheckFault RobotChecks::check_echo(const RobotState& s, bool written_ok, std::uint16_t hb) {
  if (s.command_error) return RobotCheckFault::kCommandRejected;
  if (!written_ok && !have_written_) return RobotCheckFault::kNone;  // nothing written yet
  have_written_ = true;
  // A failed write may still have reached the controller, or not: the echo may lag the latest
  // command by the failed cycles more.
  since_good_ = written_ok ? 0 : since_good_ + 1;
  // Low 8 bits: all the CAN map carries. Heartbeats count one per cycle.
  const auto lag =
      static_cast<std::uint8_t>(static_cast<std::uint8_t>(hb) - static_cast<std::uint8_t>(s.command_echo));
  return lag > config_.max_echo_lag_cycles + since_good_ ? RobotCheckFault::kEchoMissing
                                                        : RobotCheckFault::kNone;
}

RobotCheckFault RobotChecks::check_stop(const RobotState& judged, std::uint64_t now_us,
                                        bool stop_written) {
  if (!stop_written) {
    stopping_ = false;  // released (or not yet written): nothing to prove
    return RobotCheckFault::kNone;
  }
  if (!stopping_) {
    // The envelope starts from the state the stop found: the same bound the roll-out used.
    stopping_ = true;
    stop_from_us_ = now_us;
    reaction_s_ = model_.reaction_time_s + rollout_.extra_reaction_s;
    braking_s_ = std::max(stopping_horizon_s(model_, rollout_, judged) - reaction_s_, 1e-3);
    for (std::size_t j = 0; j < model_.joint_count; ++j) {
      const JointModel& jm = model_.joints[j];
      const double v0 = std::abs(judged.qd[j]);
      v_after_[j] = std::min(v0 + jm.max_accel_rad_s2 * reaction_s_, std::max(jm.max_speed_rad_s, v0));
    }
  }
  const double t = static_cast<double>(now_us - stop_from_us_) * 1e-6;
  bool at_rest = true;
  for (std::size_t j = 0; j < model_.joint_count; ++j) {
    if (std::abs(judged.qd[j]) > config_.rest_speed_rad_s) at_rest = false;
  }
  if (judged.stop == StopState::kNone && !at_rest &&
      t > model_.reaction_time_s + config_.stop_ack_slack_s) {
    return RobotCheckFault::kStopNotAcknowledged;
  }
  for (std::size_t j = 0; j < model_.joint_count; ++j) {
    const double ramp =
        t <= reaction_s_ ? 1.0 : std::max(0.0, 1.0 - (t - reaction_s_) / braking_s_);
    const double bound = v_after_[j] * ramp + config_.envelope_tolerance_rad_s +
                         config_.envelope_tolerance_frac * v_after_[j];
    if (!(std::abs(judged.qd[j]) <= bound)) return RobotCheckFault::kOutsideEnvelope;
  }
  return RobotCheckFault::kNone;
}

}  // namespace hybridcell::safety
