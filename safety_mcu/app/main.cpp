// safety_mcu: the deterministic stop-go safety loop for the industrial PC.
//
//   safety_mcu --config FILE [--run-for SECONDS]
//   safety_mcu --check-config FILE     (also: --config FILE --check-config)
//
// --check-config validates the file and everything it names (config_check.hpp), prints the
// separation derivation and exits 0, or 2 naming the field, without opening anything.
// Loads and validates the configuration (exit 2 with a message naming the problem), loads the
// key, opens the socket and the robot link, then runs the fixed-period cycle on absolute
// deadlines until SIGINT/SIGTERM (or --run-for). Reset and start come only through the control
// socket (control_socket.hpp), from the configured user; signals such as SIGUSR1, which any
// process of the same user can send, are ignored.
// Logs structured `key=value` lines; prints the loop-timing JSON object as its last line.
#include <array>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "app_config.hpp"
#include "config_check.hpp"
#include "control_socket.hpp"
#include "hardwired_stop.hpp"
#include "hybridcell/protocol/key_file.hpp"
#include "link_factory.hpp"
#include "log_ring.hpp"
#include "loop_stats.hpp"
#include "realtime.hpp"
#include "safety_cycle.hpp"
#include "sd_notify.hpp"

using namespace hybridcell;
using namespace hybridcell::safety::app;

namespace {

constexpr std::uint64_t kLinkStartupTimeoutUs = 5'000'000;

std::atomic<bool> g_stop{false};

void on_signal(int /*sig*/) { g_stop.store(true); }

std::uint64_t clock_us(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000u +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

timespec to_timespec(std::uint64_t us) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(us / 1'000'000u);
  ts.tv_nsec = static_cast<long>((us % 1'000'000u) * 1000u);
  return ts;
}

const char* mode_name(protocol::SafetyMode m) {
  switch (m) {
    case protocol::SafetyMode::kRun:
      return "RUN";
    case protocol::SafetyMode::kSlow:
      return "SLOW";
    case protocol::SafetyMode::kStop:
      return "STOP";
    case protocol::SafetyMode::kFault:
      return "FAULT";
  }
  return "?";
}

int fail(const std::string& what) {
  std::fprintf(stderr, "safety_mcu: error: %s\n", what.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string config_path;
  double run_for = -1;
  bool check_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) {
      config_path = argv[++i];
    } else if (a == "--run-for" && i + 1 < argc) {
      char* end = nullptr;
      run_for = std::strtod(argv[++i], &end);
      if (*end != '\0' || !(run_for >= 0)) return fail("--run-for needs seconds >= 0");
    } else if (a == "--check-config") {
      check_only = true;
      if (i + 1 < argc && argv[i + 1][0] != '-') config_path = argv[++i];
    } else {
      return fail("unknown argument '" + a + "'; usage: safety_mcu --config FILE [--run-for S]");
    }
  }
  if (config_path.empty()) return fail("usage: safety_mcu --config FILE [--run-for S]");
  if (check_only) {
    const ConfigCheck check = check_config_file(config_path);
    std::fputs(check.report.c_str(), stdout);
    if (!check.ok()) return fail(check.error);
    std::printf("safety_mcu: config ok: %s\n", config_path.c_str());
    return 0;
  }

  AppConfig cfg;
  std::string error;
  if (!load_app_config(config_path, &cfg, &error)) return fail(error);
  SystemdNotifier systemd;  // Type=notify under systemd; inactive elsewhere
  if (!systemd.open(&error)) return fail(error);
  if (run_for >= 0) cfg.run_for_s = run_for;

  CycleIoConfig io;
  io.own_id = cfg.own_id;
  io.host_id = cfg.host_id;
  io.max_frame_age_us = cfg.max_frame_age_us;
  io.heartbeat_every_cycles = cfg.heartbeat_every_cycles;
  std::random_device rd;
  io.connection_id = (static_cast<std::uint64_t>(rd()) << 32) | rd();
  if (io.connection_id == 0) io.connection_id = 1;  // 0 means "none" in the echo field
  if (!cfg.key_file.empty()) {
    if (!protocol::load_key_file(cfg.key_file, &io.key, &error)) return fail(error);
  } else {
    std::fprintf(stderr, "safety_mcu: warning: unauthenticated channel (allow_unauthenticated)\n");
  }
  std::unique_ptr<hw::RobotLink> link = make_robot_link(cfg, &error);
  if (!link) return fail(error);

  ControlSocket control;
  if (!cfg.control_socket.empty() &&
      !control.open(cfg.control_socket, static_cast<std::uint32_t>(cfg.control_uid), &error)) {
    return fail(error);
  }
  if (!control.is_open()) {
    std::fprintf(stderr, "safety_mcu: warning: no control_socket: a FAULT cannot be reset\n");
  }

  HardwiredStop hardwired;
  if (!cfg.hardwired_stop_file.empty() && !hardwired.open(cfg.hardwired_stop_file, &error)) {
    return fail(error);
  }

  protocol::UdpEndpoint udp;
  if (const auto st = udp.open(cfg.udp); st != protocol::UdpStatus::kOk) {
    return fail(std::string("cannot open UDP ") + cfg.udp.bind_address + ":" +
                std::to_string(cfg.udp.bind_port) + " (" + protocol::to_string(st) + ", errno " +
                std::strerror(udp.last_errno()) + ")");
  }
  if (const auto st = link->configure(); st != hw::LinkStatus::kOk) {
    return fail(std::string("robot link configure failed: ") + link_status_name(st));
  }
  if (const auto st = link->activate(); st != hw::LinkStatus::kOk) {
    return fail(std::string("robot link activate failed: ") + link_status_name(st));
  }

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  sigaction(SIGUSR1, &ignore, nullptr);  // was the reset input: now refused, and not fatal

  SafetyCycle cycle(cfg.robot, cfg.monitor, io, link.get(), &udp);
  auto stats = std::make_unique<LoopStats>();
  // The cycle's log lines go through the ring; its writer thread is created before SCHED_FIFO is
  // asked for, so it runs at normal priority and only it can block in write().
  auto log_ring = std::make_unique<LogRing>();
  LogWriter log_writer(log_ring.get(), stdout);
  if (!log_writer.started()) return fail("cannot start the log writer thread");
  const std::string notes = apply_realtime({cfg.lock_memory, cfg.rt_priority, cfg.cpu});
  if (!notes.empty()) std::fprintf(stderr, "safety_mcu: notice: %s", notes.c_str());
  // The link may connect in the background: wait, bounded, for its first good read, commanding
  // stop all the while, so a slow connect is a start-up delay and not a latched FAULT. The stop
  // is category 2 (drives stay on): a category 1 stop here would switch a healthy robot's
  // drives off at every start and need an operator reset for no fault at all. The heartbeat
  // counts, and this comes after all other set-up, right before the loop: the controller's
  // watchdog is two cycles (8 ms) and must not trip between these writes and the loop's.
  {
    safety::StopCommand startup_command;
    startup_command.safety_stop_1 = false;
    startup_command.safety_stop_2 = true;
    const std::uint64_t give_up = clock_us(CLOCK_MONOTONIC) + kLinkStartupTimeoutUs;
    safety::RobotState probe;
    hw::LinkStatus st = hw::LinkStatus::kDisconnected;
    while (clock_us(CLOCK_MONOTONIC) < give_up) {
      ++startup_command.heartbeat;
      (void)link->write(clock_us(CLOCK_MONOTONIC), startup_command);
      st = link->read(clock_us(CLOCK_MONOTONIC), &probe);
      if (st == hw::LinkStatus::kOk) break;
      timespec pause{0, static_cast<long>(cfg.cycle_period_us) * 1000L};
      nanosleep(&pause, nullptr);
    }
    if (st != hw::LinkStatus::kOk) {
      return fail(std::string("robot link gave no valid state within 5 s: ") +
                  link_status_name(st));
    }
    cycle.continue_heartbeat(startup_command.heartbeat);
  }

  // 5 s of a 30 Hz host with plans and heartbeats is a few hundred datagrams; the kernel's
  // receive buffer bounds them anyway.
  const std::uint32_t stale = cycle.discard_queued(4096);
  std::printf(
      "safety_mcu: event=start robot=\"%s\" cycle_us=%u fieldbus=%s udp=%s:%u time_base=%s "
      "discarded=%u control=%s\n",
      cfg.robot.name.c_str(), cfg.cycle_period_us,
      cfg.fieldbus == Fieldbus::kModbus ? "modbus" : "can", cfg.udp.bind_address.c_str(),
      udp.local_port(), cfg.time_base == TimeBase::kMonotonic ? "monotonic" : "realtime",
      stale, control.is_open() ? cfg.control_socket.c_str() : "none");
  std::fflush(stdout);
  systemd.ready();
  // WATCHDOG=1 at half systemd's period, from cycles that kept their deadline: a loop that
  // hangs or overruns for the whole period stops pinging and systemd restarts it (into STOP).
  const std::uint64_t ping_every =
      std::max<std::uint64_t>(1, systemd.watchdog_us() / 2 / cfg.cycle_period_us);
  std::uint64_t since_ping = 0;

  const clockid_t proto_clock =
      cfg.time_base == TimeBase::kMonotonic ? CLOCK_MONOTONIC : CLOCK_REALTIME;
  const std::uint64_t period = cfg.cycle_period_us;
  const std::uint64_t start = clock_us(CLOCK_MONOTONIC);
  const std::uint64_t end_at =
      cfg.run_for_s > 0 ? start + static_cast<std::uint64_t>(cfg.run_for_s * 1e6) : UINT64_MAX;
  const auto report_every = static_cast<std::uint64_t>(cfg.report_every_s * 1e6);
  std::uint64_t next = start + period;
  std::uint64_t next_report = start + report_every;
  bool overrun = false;
  protocol::SafetyMode last_mode = protocol::SafetyMode::kFault;
  std::uint32_t last_reasons = 0xFFFFFFFF;
  while (!g_stop.load() && next < end_at) {
    const timespec deadline = to_timespec(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
      if (g_stop.load()) break;
    }
    const std::uint64_t woke = clock_us(CLOCK_MONOTONIC);
    const std::uint64_t deadline_us = next;
    stats->lateness.add(woke > next ? woke - next : 0);
    const ControlCommands local = control.poll();
    const std::uint64_t now_mono = clock_us(CLOCK_MONOTONIC);
    const std::uint64_t now_proto =
        proto_clock == CLOCK_MONOTONIC ? safety::kSameClock : clock_us(proto_clock);
    const safety::CycleResult& r =
        cycle.run(now_mono, now_proto, overrun, local.reset, local.start);
    (void)hardwired.set(r.command.hardwired_stop);
    if (local.reset || local.start) {
      log_ring->printf("safety_mcu: event=control reset=%d start=%d t_us=%llu\n", local.reset ? 1 : 0,
                       local.start ? 1 : 0, static_cast<unsigned long long>(now_mono));
    }
    const std::uint64_t done = clock_us(CLOCK_MONOTONIC);
    stats->work.add(done - woke);
    ++stats->cycles;
    next += period;
    overrun = done > next;
    if (systemd.watchdog_us() != 0 && !overrun && ++since_ping >= ping_every) {
      systemd.watchdog();
      since_ping = 0;
    }
    if (overrun) {
      ++stats->overruns;
      while (next < done) next += period;  // skip the missed deadlines, keep the phase
      // After the work, like the mode lines: the cycle that ran late, for timing analysis.
      log_ring->printf("safety_mcu: event=overrun late_us=%llu work_us=%llu t_us=%llu\n",
                       static_cast<unsigned long long>(woke - std::min(woke, deadline_us)),
                       static_cast<unsigned long long>(done - woke),
                       static_cast<unsigned long long>(woke));
    }
    // Logging at the edge, on change only, after the cycle's work.
    if (r.mode != last_mode || r.reasons != last_reasons) {
      log_ring->printf(
          "safety_mcu: event=mode mode=%s reasons=0x%x faults=0x%x gap_m=%.3f "
          "required_m=%.3f rollout=%s plan=%s horizon_s=%.3f nearest=h%zu.s%zu.link%zu.interval%zu "
          "cycle=%llu t_us=%llu\n",
          mode_name(r.mode), r.reasons, r.fault_flags,
          r.separation_computed ? r.separation.min_gap_m : -1.0,
          r.separation_computed ? r.separation.required_m : -1.0,
          r.rollout_source == safety::RolloutSource::kPlan ? "plan" : "worst",
          safety::to_string(r.plan_verdict), r.horizon_s,
          r.separation.human, r.separation.sphere, r.separation.link, r.separation.interval,
          static_cast<unsigned long long>(cycle.monitor().counters().cycles),
          static_cast<unsigned long long>(woke));
      last_mode = r.mode;
      last_reasons = r.reasons;
    }
    if (done >= next_report) {
      next_report += report_every;
      const CycleIoCounters& c = cycle.io_counters();
      // Which checks the rejected frames failed, so a log tells corruption from delay or forgery.
      const auto& by = cycle.checker().counters().by_verdict;
      std::array<char, 256> why{};
      std::size_t used = 0;
      for (std::size_t v = 1; v < protocol::kVerdictCount && used < why.size(); ++v) {
        if (by[v] == 0) continue;
        const int n = std::snprintf(why.data() + used, why.size() - used, "%s%s:%u",
                                    used ? "," : "", protocol::to_string(static_cast<protocol::Verdict>(v)), by[v]);
        if (n > 0) used += static_cast<std::size_t>(n);
      }
      log_ring->printf(
          "safety_mcu: event=report cycles=%llu overruns=%llu lateness_p99_us=%llu "
          "lateness_max_us=%llu spheres=%u plans=%u rejected=%u ignored=%u link_read_fail=%u "
          "link_write_fail=%u link_tolerated=%u link_run_max=%u last_link_error=%s rejected_by=\"%s\" "
          "control_refused=%u implausible_bodies=%u\n",
          static_cast<unsigned long long>(stats->cycles),
          static_cast<unsigned long long>(stats->overruns),
          static_cast<unsigned long long>(stats->lateness.quantile(0.99)),
          static_cast<unsigned long long>(stats->lateness.max()), c.accepted_spheres,
          c.accepted_plans, c.rejected, c.ignored, c.link_read_failures, c.link_write_failures,
          cycle.monitor().counters().tolerated_link_errors,
          cycle.monitor().counters().longest_link_error_run, link_status_name(c.last_link_error),
          used ? why.data() : "none",
          control.counters().refused_user + control.counters().refused_command,
          cycle.monitor().counters().implausible_bodies);
    }
  }
  log_writer.stop();
  if (log_ring->write_failures() != 0) {
    std::fprintf(stderr, "safety_mcu: warning: %llu log lines could not be written\n",
                 static_cast<unsigned long long>(log_ring->write_failures()));
  }
  (void)link->deactivate();
  (void)link->finalize();
  std::printf("%s\n", stats->json().c_str());
  return 0;
}
