#include "hybridcell/safety/rate_bound.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hybridcell::safety {

OverrideRateBound::OverrideRateBound(double ramp_per_s, double brake_per_s, double delay_s)
    : ramp_per_s_(ramp_per_s),
      brake_per_s_(brake_per_s),
      delay_us_(static_cast<std::uint64_t>(std::llround(std::max(delay_s, 0.0) * 1e6))) {}

void OverrideRateBound::update(std::uint64_t now_us) {
  // The front is superseded once the next command has certainly taken effect.
  while (size_ >= 2 && q_[(head_ + 1) % kRateHistory].t_us + delay_us_ <= now_us) {
    head_ = (head_ + 1) % kRateHistory;
    --size_;
  }
  const double target = size_ > 0 ? q_[head_].value : 1.0;
  if (target >= bound_) {
    bound_ = target;  // a higher override may be in force at once
  } else if (have_update_) {
    // Falling towards a lower command only from when it is certainly in force, at the slope the
    // controller guarantees then: its override ramp, or the braking of a stop that may still be
    // in force (from its request until its release has taken effect).
    const std::uint64_t from = std::max(last_us_, q_[head_].t_us + delay_us_);
    const double dt = now_us > from ? static_cast<double>(now_us - from) * 1e-6 : 0.0;
    const bool braking = stop_active_ || (have_release_ && now_us <= release_us_ + delay_us_);
    const double slope = braking ? std::min(ramp_per_s_, brake_per_s_) : ramp_per_s_;
    bound_ = std::max(target, bound_ - slope * dt);
  }
  bound_ = std::clamp(bound_, 0.0, 1.0);
  have_update_ = true;
  last_us_ = now_us;
  recent_[recent_head_] = Recent{now_us, bound_};
  recent_head_ = (recent_head_ + 1) % kRateRecent;
  recent_count_ = std::min(recent_count_ + 1, kRateRecent);
}

void OverrideRateBound::commanded(std::uint64_t now_us, std::uint8_t override_pct, bool stop) {
  const double value = stop ? 0.0 : std::min(static_cast<double>(override_pct), 100.0) / 100.0;
  // The schedule: the command in force until now is superseded by this one once it takes
  // effect, so it falls at the ramp rate from now + delay on.
  if (!stop && stop_active_) {
    // A release: the stop braked more slowly than the override ramps, so the schedule starts
    // over from the bound itself (braking goes on until the release is in force).
    h1_ = bound_;
  } else {
    h1_ = std::max(schedule_raw(now_us), last_value_);
  }
  h1_us_ = now_us;
  last_value_ = value;
  have_command_ = true;
  if (stop) {
    stop_active_ = true;
  } else if (stop_active_) {
    stop_active_ = false;
    have_release_ = true;
    release_us_ = now_us;
  }
  // A later, higher command decides the maximum on its own from now on; one as high as the
  // latest adds nothing (that one was in force earlier).
  while (size_ > 0 && q_[(head_ + size_ - 1) % kRateHistory].value < value) --size_;
  if (size_ > 0 && q_[(head_ + size_ - 1) % kRateHistory].value == value) return;
  if (size_ == kRateHistory) {
    // Cannot happen with whole percents (strictly decreasing values); merge conservatively:
    // the front's value stays in force until the next one's time.
    q_[(head_ + 1) % kRateHistory].value = q_[head_].value;
    head_ = (head_ + 1) % kRateHistory;
    --size_;
  }
  q_[(head_ + size_) % kRateHistory] = Entry{now_us, value};
  ++size_;
}

double OverrideRateBound::schedule_raw(std::uint64_t now_us) const {
  const double age = now_us > h1_us_ ? static_cast<double>(now_us - h1_us_) * 1e-6 : 0.0;
  return h1_ - ramp_per_s_ * age;
}

double OverrideRateBound::schedule(std::uint64_t now_us) const {
  if (!have_command_) return 1.0;
  const bool braking = stop_active_ || (have_release_ && now_us <= release_us_ + delay_us_);
  if (braking) return bound_;
  // The last command stays in force until one written from now on takes effect.
  return std::min(std::max(schedule_raw(now_us), last_value_), 1.0);
}

double OverrideRateBound::since(std::uint64_t t_us) const {
  if (recent_count_ == 0) return 1.0;
  double out = 0;
  bool reaches_back = false;
  for (std::size_t i = 0; i < recent_count_; ++i) {
    const Recent& r = recent_[(recent_head_ + kRateRecent - 1 - i) % kRateRecent];
    out = std::max(out, r.bound);
    if (r.t_us <= t_us) {  // the bound in force at t_us: the last update at or before it
      reaches_back = true;
      break;
    }
  }
  return reaches_back ? out : 1.0;
}

double verified_rate(const RobotModel& model, const SpeedEnvelopeConfig& config, double rate) {
  double slowest = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < model.joint_count; ++j) {
    slowest = std::min(slowest, model.joints[j].max_speed_rad_s);
  }
  const double abs = slowest > 0 && std::isfinite(slowest) ? config.tolerance_rad_s / slowest : 1.0;
  return std::min(1.0, std::max(rate, 0.0) + config.tolerance_frac + abs);
}

bool speed_within_rate(const RobotModel& model, const SpeedEnvelopeConfig& config,
                       const RobotState& s, const Rollout& rollout, double rate) {
  if (!(rate < 1.0)) return true;  // nothing to verify at full speed
  const double allowed = verified_rate(model, config, rate);
  for (std::size_t j = 0; j < model.joint_count; ++j) {
    if (!(std::abs(s.qd[j]) <= allowed * model.joints[j].max_speed_rad_s)) return false;
  }
  return rollout.source != RolloutSource::kPlan || rollout.plan_rate_min <= allowed;
}

}  // namespace hybridcell::safety
