// KukaSim's lifecycle, controller cycle, fault bookkeeping and state log. The bus servers
// live in modbus_server.cpp, can_port.cpp and motion_server.cpp.
#include "hybridcell/sim/kuka_sim.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <pthread.h>
#include <sched.h>

#include <cmath>
#include <cstring>
#include <utility>

namespace hybridcell::sim {
namespace {
constexpr std::pair<const char*, Fault> kFaultNames[] = {
    {"none", Fault::kNone},
    {"stall", Fault::kStall},
    {"slow", Fault::kSlow},
    {"wrong_crc", Fault::kWrongCrc},
    {"disconnect", Fault::kDisconnect},
    {"freeze", Fault::kFreeze},
    {"counter_jump", Fault::kCounterJump},
    {"bus_off", Fault::kBusOff},
    {"ignore_stop2", Fault::kIgnoreStop2},
    {"no_brake", Fault::kNoBrake},
    {"slow_brake", Fault::kSlowBrake},
    {"qd_zero", Fault::kQdZero},
    {"freeze_state", Fault::kFreezeState},
    {"ignore_override", Fault::kIgnoreOverride}};

// The controller-behaviour faults go to the model; kNone clears the model's too.
bool to_behaviour_fault(Fault f, BehaviourFault* out) {
  switch (f) {
    case Fault::kNone:
      *out = BehaviourFault::kNone;
      return true;
    case Fault::kIgnoreStop2:
      *out = BehaviourFault::kIgnoreStop2;
      return true;
    case Fault::kNoBrake:
      *out = BehaviourFault::kNoBrake;
      return true;
    case Fault::kSlowBrake:
      *out = BehaviourFault::kSlowBrake;
      return true;
    case Fault::kQdZero:
      *out = BehaviourFault::kQdZero;
      return true;
    case Fault::kFreezeState:
      *out = BehaviourFault::kFreezeState;
      return true;
    case Fault::kIgnoreOverride:
      *out = BehaviourFault::kIgnoreOverride;
      return true;
    default:
      return false;
  }
}

const char* stop_name(safety::StopState s) {
  switch (s) {
    case safety::StopState::kNone:
      return "none";
    case safety::StopState::kStop2Ramping:
      return "stop2_ramping";
    case safety::StopState::kStop2Holding:
      return "stop2_holding";
    case safety::StopState::kStop1Braking:
      return "stop1_braking";
    case safety::StopState::kStop1Off:
      return "stop1_off";
    case safety::StopState::kStop0:
      return "stop0";
  }
  return "?";
}
}  // namespace

bool parse_fault(const std::string& name, Fault* out) {
  for (const auto& [n, f] : kFaultNames) {
    if (name == n) {
      *out = f;
      return true;
    }
  }
  return false;
}

const char* to_string(Fault f) {
  for (const auto& [n, k] : kFaultNames) {
    if (k == f) return n;
  }
  return "?";
}

KukaSim::KukaSim(const KukaSimConfig& config, const safety::RobotModel& robot)
    : config_(config), model_(robot, config.controller) {}

KukaSim::~KukaSim() { stop(); }

bool KukaSim::start(std::string* error) {
  if (running_.load()) return true;
  if (config_.log_path.empty()) {
    log_ = stdout;
  } else if (config_.log_path != "-") {
    log_ = std::fopen(config_.log_path.c_str(), "a");
    if (log_ == nullptr) {
      *error = "kuka_sim: cannot open log file " + config_.log_path;
      return false;
    }
  }
  if (!config_.trace_path.empty()) {
    trace_ = std::fopen(config_.trace_path.c_str(), "w");
    if (trace_ == nullptr) {
      *error = "kuka_sim: cannot open trace file " + config_.trace_path;
      stop();
      return false;
    }
    std::setvbuf(trace_, nullptr, _IOFBF, 1 << 20);
    std::fprintf(trace_, "# kuka_sim trace: t = CLOCK_MONOTONIC s; q rad; qd rad/s\n");
  }
  start_time_ = Clock::now();
  if ((config_.modbus_port >= 0 && !start_modbus(error)) ||
      (!config_.can_interface.empty() && !start_can(error)) ||
      (config_.motion_port != -1 && !start_motion(error))) {
    stop();
    return false;
  }
  running_.store(true);
  threads_.emplace_back([this] { cycle_loop(); });
  if (mb_ctx_ != nullptr) threads_.emplace_back([this] { modbus_loop(); });
  if (can_fd_ >= 0) threads_.emplace_back([this] { can_loop(); });
  if (config_.rt_priority > 0) {
    sched_param p{};
    p.sched_priority = config_.rt_priority;
    for (std::thread& t : threads_) {
      const int rc = pthread_setschedparam(t.native_handle(), SCHED_FIFO, &p);
      if (rc != 0 && log_ != nullptr) {
        std::fprintf(log_, "kuka_sim event=rt_refused priority=%d reason=\"%s\"\n",
                     config_.rt_priority, std::strerror(rc));
      }
    }
  }
  if (motion_listen_ >= 0) threads_.emplace_back([this] { motion_loop(); });
  return true;
}

void KukaSim::inject(Fault fault, std::uint32_t ms) {
  if (BehaviourFault b{}; to_behaviour_fault(fault, &b)) {
    // The model's time base (start() sets it); before start() the model has not stepped.
    const double t =
        running_.load() ? std::chrono::duration<double>(Clock::now() - start_time_).count() : 0.0;
    std::lock_guard lock(model_mutex_);
    model_.set_behaviour_fault(b, t, ms / 1000.0);
    if (fault != Fault::kNone) return;
  }
  if (fault == Fault::kCounterJump) {
    counter_jumps_pending_.fetch_add(1);
    return;
  }
  if (fault == Fault::kBusOff) {
    bus_off_pending_.store(static_cast<int>(ms == 0 ? 1 : ms));
    return;
  }
  std::lock_guard lock(fault_mutex_);
  fault_.kind = fault;
  fault_.ms = ms;
  fault_.until = (ms == 0 || fault == Fault::kSlow) ? Clock::time_point::max()
                                                    : Clock::now() + std::chrono::milliseconds(ms);
  if (fault == Fault::kDisconnect) drop_modbus_clients_.store(true);
}

KukaSim::ActiveFault KukaSim::fault_now() const {
  std::lock_guard lock(fault_mutex_);
  if (fault_.kind != Fault::kNone && Clock::now() >= fault_.until) return ActiveFault{};
  return fault_;
}

void KukaSim::accept_command(const safety::StopCommand& cmd, bool valid) {
  const Clock::time_point now = Clock::now();
  const double t = std::chrono::duration<double>(now - start_time_).count();
  if (valid && observer_) observer_(cmd, now);
  std::lock_guard lock(model_mutex_);
  if (valid) {
    commands_.fetch_add(1);
    model_.on_command(cmd, t);
  } else {
    bad_commands_.fetch_add(1);
    model_.on_bad_command(t);
  }
}

hw::ControllerReport KukaSim::report() const {
  std::lock_guard lock(model_mutex_);
  return model_.report();
}

BehaviourFault KukaSim::behaviour_fault() const {
  std::lock_guard lock(model_mutex_);
  return model_.behaviour_fault();
}

hw::MotionStatus KukaSim::submit(const hw::MotionJob& job) {
  std::lock_guard lock(model_mutex_);
  return model_.submit(job);
}

void KukaSim::late_line(Clock::time_point now, Clock::duration late) {
  if (log_ == nullptr) return;
  const auto us = [](auto d) {
    return static_cast<long long>(std::chrono::duration_cast<std::chrono::microseconds>(d).count());
  };
  std::fprintf(log_, "kuka_sim event=late late_us=%lld mono_us=%lld\n", us(late),
               us(now.time_since_epoch()));
  std::fflush(log_);
}

void KukaSim::log_line(const hw::ControllerReport& r, const char* why) {
  if (log_ == nullptr) return;
  const Clock::time_point now = Clock::now();
  const double t = std::chrono::duration<double>(now - start_time_).count();
  // CLOCK_MONOTONIC µs (steady_clock on Linux), to line up with safety_mcu's log on one machine.
  const auto mono_us = static_cast<long long>(
      std::chrono::duration_cast<std::chrono::microseconds>(now.time_since_epoch()).count());
  std::fprintf(log_,
               "kuka_sim t=%.3f event=%s stop=%s drives=%s watchdog=%s hb=%u cmd_hb=%u "
               "override=%u program=%u mono_us=%lld q=",
               t, why, stop_name(r.robot.stop), (r.flags & hw::kFlagDrivesOn) ? "on" : "off",
               (r.flags & hw::kFlagWatchdogTripped) ? "tripped" : "ok",
               r.robot.controller_heartbeat, r.command_echo, r.robot.override_pct,
               static_cast<unsigned>(r.robot.program), mono_us);
  for (std::size_t j = 0; j < r.robot.joint_count; ++j) {
    std::fprintf(log_, j == 0 ? "%.4f" : ",%.4f", r.robot.q[j]);
  }
  std::fprintf(log_, "\n");
  std::fflush(log_);
}

void KukaSim::trace_line(const hw::ControllerReport& r, int requested, Clock::time_point now) {
  // steady_clock is CLOCK_MONOTONIC on Linux (libstdc++), the clock the truth log uses.
  const double t = std::chrono::duration<double>(now.time_since_epoch()).count();
  std::fprintf(trace_, "kuka t=%.6f requested=%d stop=%s drives=%s q=", t, requested,
               stop_name(r.robot.stop), (r.flags & hw::kFlagDrivesOn) ? "on" : "off");
  for (std::size_t j = 0; j < r.robot.joint_count; ++j) {
    std::fprintf(trace_, j == 0 ? "%.6f" : ",%.6f", r.robot.q[j]);
  }
  std::fputs(" qd=", trace_);
  for (std::size_t j = 0; j < r.robot.joint_count; ++j) {
    std::fprintf(trace_, j == 0 ? "%.5f" : ",%.5f", r.robot.qd[j]);
  }
  std::fputc('\n', trace_);
}

bool KukaSim::x11_input_open() const {
  if (config_.x11_file.empty()) return false;
  const int fd = ::open(config_.x11_file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;  // not there (yet): closed, see KukaSimConfig::x11_file
  char c = '1';
  const ssize_t n = ::pread(fd, &c, 1, 0);
  ::close(fd);
  return n == 1 && c == '0';
}

void KukaSim::cycle_loop() {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.controller.cycle_s));
  auto next = Clock::now();
  auto next_log = next;
  auto next_motion_status = next;
  const auto motion_status_period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.motion_status_period_s));
  while (running_.load()) {
    next += period;
    std::this_thread::sleep_until(next);
    const Clock::time_point now = Clock::now();
    // A cycle that woke more than a period late: the scheduler of the shared machine delayed
    // the simulated controller, which a real one's real-time cycle is not. Logged, so that
    // tests that time the controller's reactions see the delay (tests/reliability row_checks).
    if (now - next > period) late_line(now, now - next);
    if (now - next > 4 * period) next = now;  // overrun (suspended process): resynchronise
    const ActiveFault f = fault_now();
    hw::ControllerReport r;      // as published
    hw::ControllerReport truth;  // what the arm does: the trace and the log
    std::deque<hw::MotionStatus> events;
    int requested = 0;
    const bool x11_open = x11_input_open();
    {
      std::lock_guard lock(model_mutex_);
      model_.set_safe_stop_input(x11_open);
      model_.step(std::chrono::duration<double>(now - start_time_).count());
      r = model_.report();
      truth = model_.true_report();
      events = model_.take_events();
      requested = model_.requested_stop_category();
      if (now >= next_motion_status) {
        next_motion_status = now + motion_status_period;
        const hw::MotionStatus st = model_.job_status();
        if (st.state == hw::JobState::kRunning) events.push_back(st);
      }
    }
    if (trace_ != nullptr) trace_line(truth, requested, now);
    if (!events.empty()) {
      std::lock_guard lock(events_mutex_);
      pending_events_.insert(pending_events_.end(), events.begin(), events.end());
    }
    const bool stop_changed = r.robot.stop != logged_stop_;
    if (stop_changed || now >= next_log) {
      log_line(truth, stop_changed ? "stop_state" : "periodic");
      logged_stop_ = r.robot.stop;
      next_log = now + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(config_.log_period_s));
    }
    if (counter_jumps_pending_.exchange(0) > 0) {
      heartbeat_offset_ += 100;
      can_tx_counter_ = static_cast<std::uint8_t>(can_tx_counter_ + 50);
    }
    if (const int ms = bus_off_pending_.exchange(0); ms > 0 && can_fd_ >= 0) {
      send_can_error(kCanErrBusOff);
      can_restart_at_ = now + std::chrono::milliseconds(ms);
    }
    if (now >= can_restart_at_ && can_fd_ >= 0) {
      send_can_error(kCanErrRestarted);
      can_restart_at_ = Clock::time_point::max();
    }
    r.robot.controller_heartbeat =
        static_cast<std::uint16_t>(r.robot.controller_heartbeat + heartbeat_offset_);
    if (f.kind == Fault::kFreeze) {
      if (!frozen_valid_) frozen_ = r;
      frozen_valid_ = true;
      r = frozen_;
    } else {
      frozen_valid_ = false;
    }
    if (f.kind == Fault::kStall) continue;  // the controller stops publishing altogether
    const bool wrong_crc = f.kind == Fault::kWrongCrc;
    if (mapping_ != nullptr) publish_modbus(r, wrong_crc);
    if (can_fd_ >= 0) publish_can(r, wrong_crc);
  }
}

void KukaSim::stop() {
  running_.store(false);
  for (std::thread& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
  close_modbus();
  close_can();
  close_motion();
  if (log_ != nullptr && log_ != stdout) std::fclose(log_);
  log_ = nullptr;
  if (trace_ != nullptr) std::fclose(trace_);
  trace_ = nullptr;
}

}  // namespace hybridcell::sim
