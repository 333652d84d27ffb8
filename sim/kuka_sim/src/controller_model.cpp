#include "hybridcell/sim/controller_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hybridcell::sim {

using safety::StopState;

ControllerModel::ControllerModel(const safety::RobotModel& robot, const ControllerConfig& config)
    : robot_(robot), config_(config) {
  if (!(config_.cycle_s > 0.0) || config_.cycle_s > 0.1 || !(config_.accel_time_s > 0.0) ||
      !(config_.override_ramp_s > 0.0) || !(config_.heartbeat_timeout_s > config_.cycle_s)) {
    throw std::invalid_argument(
        "kuka_sim: cycle_s must be in (0, 0.1], accel_time_s > 0, override_ramp_s > 0, "
        "heartbeat_timeout_s > cycle_s");
  }
  if (robot_.joint_count < 1 || robot_.joint_count > safety::kMaxRobotJoints) {
    throw std::invalid_argument("kuka_sim: robot model has no joints");
  }
  std::string error;
  if (!load_braking_data(config_.braking_file, &braking_, &error)) {
    throw std::invalid_argument("kuka_sim: " + error);
  }
  if (braking_.axis_count < robot_.joint_count) {
    throw std::invalid_argument("kuka_sim: " + config_.braking_file + " has " +
                                std::to_string(braking_.axis_count) + " axes, the robot " +
                                std::to_string(robot_.joint_count));
  }
  if (!(config_.brake_wear > 0.0) || config_.brake_wear > 1.0) {
    throw std::invalid_argument("kuka_sim: brake wear must be in (0, 1]");
  }
  if (!(config_.slow_brake_factor >= 1.0) || !std::isfinite(config_.slow_brake_factor)) {
    throw std::invalid_argument("kuka_sim: the slow-brake factor must be >= 1");
  }
  for (std::size_t j = 0; j < robot_.joint_count; ++j) {
    const safety::JointModel& jm = robot_.joints[j];
    if (!config_.has_initial_q) {
      q_[j] = std::clamp(0.0, jm.min_rad, jm.max_rad);
      continue;
    }
    const double q = config_.initial_q_rad[j];
    if (!std::isfinite(q) || q < jm.min_rad || q > jm.max_rad) {
      throw std::invalid_argument("kuka_sim: initial posture of joint " + std::to_string(j + 1) +
                                  " is outside its limits");
    }
    q_[j] = q;
  }
  last_status_.joint_count = static_cast<std::uint8_t>(robot_.joint_count);
  last_status_.state = hw::JobState::kDone;
}

// A path-maintaining stop ends when the slowest axis can: the largest of the axes' times at
// their speed fractions. Worn brakes decelerate brake_wear x as hard, so they take 1 / wear as
// long. At least one cycle, so the ramp is never a jump.
double ControllerModel::braking_time_s(int category) const {
  double t = 0.0;
  for (std::size_t j = 0; j < robot_.joint_count; ++j) {
    t = std::max(t, axis_braking_time_s(braking_, category, j, 1.0));
  }
  return std::max(t / config_.brake_wear, config_.cycle_s);
}

double ControllerModel::path_braking_time_s(int category) const {
  double t = 0.0;
  for (std::size_t j = 0; j < robot_.joint_count; ++j) {
    const double p = std::abs(qd_[j]) / robot_.joints[j].max_speed_rad_s;
    t = std::max(t, axis_braking_time_s(braking_, category, j, p));
  }
  return std::max(t / config_.brake_wear, config_.cycle_s);
}

void ControllerModel::set_joints(const hw::JointArray& q) { q_ = q; }

void ControllerModel::on_command(const safety::StopCommand& cmd, double now_s) {
  if (!have_command_ || cmd.heartbeat != cmd_.heartbeat) last_heartbeat_change_s_ = now_s;
  have_command_ = true;
  bad_command_ = false;
  cmd_ = cmd;
  command_echo_ = cmd.heartbeat;
}

void ControllerModel::on_bad_command(double /*now_s*/) { bad_command_ = true; }

hw::MotionStatus ControllerModel::submit(const hw::MotionJob& job) {
  hw::MotionStatus st = job_status();
  st.job_id = job.id;
  st.state = hw::JobState::kQueued;
  st.message.clear();
  if (job.type == hw::JobType::kAbort) {
    // A moving robot brakes along its path with the STOP 2 ramp before the job ends.
    if (job_active_) aborting_ = true;
    abort_message_ = "aborted by job " + std::to_string(job.id);
    for (const hw::MotionJob& q : queue_) {
      hw::MotionStatus a = st;
      a.job_id = q.id;
      a.state = hw::JobState::kAborted;
      events_.push_back(a);
    }
    queue_.clear();
    st.state = hw::JobState::kDone;
    return st;
  }
  std::string why;
  if (job.joint_count != robot_.joint_count) {
    why = "job has " + std::to_string(job.joint_count) + " joints, robot has " +
          std::to_string(robot_.joint_count);
  }
  for (std::size_t p = 0; why.empty() && p < job.points.size(); ++p) {
    for (std::size_t j = 0; j < robot_.joint_count; ++j) {
      const safety::JointModel& jm = robot_.joints[j];
      if (job.points[p].q[j] < jm.min_rad || job.points[p].q[j] > jm.max_rad) {
        why = "point " + std::to_string(p + 1) + " joint " + std::to_string(j + 1) +
              " outside the software limits";
        break;
      }
    }
  }
  if (!why.empty()) {
    st.state = hw::JobState::kRejected;
    st.message = why;
    return st;
  }
  queue_.push_back(job);
  return st;
}

double ControllerModel::segment_time(std::size_t seg) const {
  const hw::JointArray& a = seg == 0 ? seg_start_ : job_.points[seg - 1].q;
  const hw::Waypoint& b = job_.points[seg];
  double t = 0.0;
  for (std::size_t j = 0; j < robot_.joint_count; ++j) {
    t = std::max(t, std::abs(b.q[j] - a[j]) / (b.speed * robot_.joints[j].max_speed_rad_s));
  }
  return std::max(t, 1e-6);
}

void ControllerModel::finish_job(hw::JobState state, const std::string& msg) {
  job_active_ = false;
  aborting_ = false;
  lambda_ = 0.0;
  qd_.fill(0.0);
  if (state == hw::JobState::kDone && job_.type == hw::JobType::kPick) gripper_closed_ = true;
  if (state == hw::JobState::kDone && job_.type == hw::JobType::kPlace) gripper_closed_ = false;
  last_status_ = job_status();
  last_status_.job_id = job_.id;
  last_status_.state = state;
  last_status_.message = msg;
  events_.push_back(last_status_);
}

void ControllerModel::update_stop_state(double now_s) {
  const bool watchdog_expired =
      have_command_ && now_s - last_heartbeat_change_s_ > config_.heartbeat_timeout_s;
  if (watchdog_expired && !watchdog_tripped_) watchdog_tripped_ = true;
  const bool stop1 = bad_command_ || !have_command_ ? false : cmd_.safety_stop_1;
  const bool stop2_bit = cmd_.safety_stop_2 && fault_ != BehaviourFault::kIgnoreStop2;
  const bool want2 = !have_command_ || bad_command_ || stop2_bit;
  const bool reset_edge = have_command_ && cmd_.reset_request && !last_reset_;
  last_reset_ = have_command_ && cmd_.reset_request;

  if (safe_stop_open_) {
    if (stop_ != StopState::kStop0) {
      stop_ = StopState::kStop0;
      drives_on_ = false;
      // Drives off at once; the holding brakes stop the arm, no faster than a STOP 1 would.
      brake_rate_ = std::max(lambda_, 1e-3) / path_braking_time_s(1);
    }
    return;
  }
  if (!drives_on_) {
    // Drives come back only on an acknowledge with stop 1 released and the heartbeat alive.
    if (reset_edge && !stop1 && !watchdog_expired && !bad_command_) {
      watchdog_tripped_ = false;
      drives_on_ = true;
      stop_ = StopState::kStop2Holding;
    } else {
      return;
    }
  }
  // After the acknowledge above: a reset that cleared a watchdog trip must not brake again.
  const bool want1 = stop1 || watchdog_tripped_;
  if (want1) {
    if (stop_ != StopState::kStop1Braking) {
      stop_ = StopState::kStop1Braking;
      brake_rate_ = std::max(lambda_, 1e-3) / path_braking_time_s(1);
    }
    return;
  }
  if (want2) {
    if (stop_ == StopState::kNone || stop_ == StopState::kStop1Braking) {
      stop_ = StopState::kStop2Ramping;
      brake_rate_ = std::max(lambda_, 1e-3) / path_braking_time_s(2);
    }
    return;
  }
  stop_ = StopState::kNone;  // released: motion resumes under the normal ramp
}

void ControllerModel::step(double now_s) {
  double dt = last_step_s_ < 0.0 ? config_.cycle_s : now_s - last_step_s_;
  dt = std::clamp(dt, 0.0, 4.0 * config_.cycle_s);
  last_step_s_ = now_s;
  ++heartbeat_;
  if (fault_ends_ && now_s >= fault_until_s_) {
    fault_ = BehaviourFault::kNone;
    fault_ends_ = false;
  }
  const double lambda_before = lambda_;
  update_stop_state(now_s);
  switch (stop_) {
    case StopState::kStop1Braking:
    case StopState::kStop2Ramping:
      if (fault_ == BehaviourFault::kSlowBrake) {
        lambda_ = std::max(0.0, lambda_ - brake_rate_ * dt / config_.slow_brake_factor);
      } else if (fault_ != BehaviourFault::kNoBrake) {
        lambda_ = std::max(0.0, lambda_ - brake_rate_ * dt);
      }
      if (lambda_ <= 0.0) {
        if (stop_ == StopState::kStop1Braking) {
          drives_on_ = false;
          stop_ = StopState::kStop1Off;
        } else {
          stop_ = StopState::kStop2Holding;
        }
      }
      break;
    case StopState::kNone: {
      if (aborting_) {
        lambda_ = std::max(0.0, lambda_ - dt / braking_time_s(2));
        if (lambda_ <= 0.0) finish_job(hw::JobState::kAborted, abort_message_);
        break;
      }
      const double ov = fault_ == BehaviourFault::kIgnoreOverride ? 1.0 : cmd_.override_pct / 100.0;
      const double target = job_active_ || !queue_.empty() ? ov : 0.0;
      lambda_ = lambda_ < target ? std::min(target, lambda_ + dt / config_.accel_time_s)
                                 : std::max(target, lambda_ - dt / config_.override_ramp_s);
      break;
    }
    case StopState::kStop0:
      // The brakes act on the arm itself: no behaviour fault of the controller's software.
      lambda_ = std::max(0.0, lambda_ - brake_rate_ * dt);
      if (lambda_ <= 0.0 && aborting_) finish_job(hw::JobState::kAborted, abort_message_);
      break;
    default:
      lambda_ = 0.0;
      if (aborting_) finish_job(hw::JobState::kAborted, abort_message_);
  }
  advance(dt, lambda_before);
}

void ControllerModel::advance(double dt, double lambda_before) {
  if (!job_active_ && !queue_.empty() && stop_ == StopState::kNone) {
    job_ = queue_.front();
    queue_.pop_front();
    job_active_ = true;
    seg_start_ = q_;
    seg_ = 0;
    s_ = 0.0;
    last_status_ = job_status();
    last_status_.job_id = job_.id;
    last_status_.state = hw::JobState::kRunning;
    events_.push_back(last_status_);
  }
  qd_.fill(0.0);
  if (!job_active_) return;
  const bool path_speed_kept = stop_ == StopState::kNone || fault_ == BehaviourFault::kNoBrake;
  if (seg_ + 1 == job_.points.size() && path_speed_kept && !aborting_) {
    // Ahead of the last waypoint, cap lambda so the ramp ends at the waypoint: the remaining
    // path time at lambda = 1 must cover a ramp of accel_time_s * lambda / 2.
    const double remaining = (1.0 - s_) * segment_time(seg_);
    lambda_ = std::min(lambda_, std::sqrt(2.0 * remaining / config_.accel_time_s) + 0.02);
  }
  // Path time at full speed to spend this cycle: lambda changes linearly over the cycle, so the
  // joints' speeds are continuous and their accelerations finite (the mean of the two ends;
  // lambda_ x dt would jump each cycle's speed at its start, an impulse no drive can give).
  double budget = 0.5 * (lambda_before + lambda_) * dt;
  // Each pass either spends the whole budget inside the segment or ends the segment, so there are
  // at most as many passes as segments. (Subtracting the spent part instead left round-off
  // residues that shrank into denormals where budget / t_seg is 0: a pass that made no progress
  // and never ended, with the model's lock held. It froze kuka_sim in two scenario runs.)
  for (std::size_t pass = 0; budget > 0.0 && job_active_ && pass <= job_.points.size(); ++pass) {
    const double t_seg = segment_time(seg_);
    const hw::JointArray& a = seg_ == 0 ? seg_start_ : job_.points[seg_ - 1].q;
    const hw::JointArray& b = job_.points[seg_].q;
    const double left = (1.0 - s_) * t_seg;  // path time to the segment's end
    if (budget < left) {
      s_ += budget / t_seg;
      budget = 0.0;
    } else {
      s_ = 1.0;
      budget -= left;
    }
    for (std::size_t j = 0; j < robot_.joint_count; ++j) {
      q_[j] = a[j] + (b[j] - a[j]) * s_;
      qd_[j] = (b[j] - a[j]) / t_seg * lambda_;
    }
    if (s_ >= 1.0 - 1e-12) {
      ++seg_;
      s_ = 0.0;
      if (seg_ >= job_.points.size()) finish_job(hw::JobState::kDone, "");
    }
  }
}

int ControllerModel::requested_stop_category() const {
  const bool stop1 = have_command_ && !bad_command_ && cmd_.safety_stop_1;
  if (stop1 || watchdog_tripped_) return 1;
  if (!have_command_ || bad_command_ || cmd_.safety_stop_2) return 2;
  return 0;
}

}  // namespace hybridcell::sim
