// Benchmark of the safety cycle's computation on a named worst case:
//   KUKA KR 6 R900 sixx, 2 humans x 24 spheres around the arm, a 0.5 s roll-out horizon,
//   16 intervals, the host plan in use (swept hulls between samples; --worst-case-rollout for
//   the plan-less roll-out), the full SafetyMonitor::step (roll-out, kinematics, separation,
//   decision) per cycle.
//
//   bench_safety_cycle [--cycles N] [--worst-case-rollout] [--waypoints N] [--rt]
//                      [--mode bimodal|scaling] [--shift M] [--json]
//
// --mode scaling (issue 21): the speed-scaling monitor; each cycle also extends the plan's
// roll-out, keeps every prefix's gap and searches the speed fraction (at most 2 + 7 probes). The
// arm then follows the commanded override (30 ms reaction, 0.25 s ramp, never below 10 % so it
// keeps swinging in STOP). Adds the keys "slow_cycles", "mean_slow_pct", "probes_mean",
// "probes_max", "bisected_cycles", "speed_not_reduced", and "scaling_search_us" /
// "scaling_search_p99_us": the time of the most a search can cost (2 + 7 probes) on each
// cycle's inputs, timed apart from the cycle (the bench's bodies seldom stand where the search
// bisects).
//
// --waypoints: the plan's waypoint count, 2..64 (default 2; the host's windows have 64): the
// roll-out matches the state along every segment of the plan, so its cost grows with them.
//
// --rt runs the measured loop as safety_mcu does: SCHED_FIFO 80, locked memory, pinned to CPU 1
// (each where permitted); without it, other processes' time slices land in the figures.
//
// Reports median, p99, p99.99 and max compute time (µs) and the allocations counted during the
// measured cycles (global new/delete and the malloc family are interposed). With --json the
// last line is one JSON object.
#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "hybridcell/safety/safety_monitor.hpp"
#include "realtime.hpp"

// glibc's own allocator entry points (reserved names by definition): the counting overrides
// below forward to them. The tests' counter (tests/common/alloc_counter.hpp) does the same; this
// executable is not a test and builds without tests/, so it keeps its own.
// NOLINTBEGIN(bugprone-reserved-identifier,cert-dcl37-c,cert-dcl51-cpp,readability-identifier-naming)
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
// NOLINTEND(bugprone-reserved-identifier,cert-dcl37-c,cert-dcl51-cpp,readability-identifier-naming)
namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocs{0};
void count() {
  if (g_armed.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace
extern "C" void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t a, std::size_t b) {
  count();
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* operator new(std::size_t n) {
  count();
  if (void* p = __libc_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace hybridcell;
using namespace hybridcell::safety;

namespace {

std::uint64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000u +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

// Two humans standing at the arm's side within reach of the roll-out, each 24 spheres; `shift_m`
// moves them away along y (--shift): where their gap is just above the required separation the
// search cannot stop at the first violation and culls least, the longest path.
protocol::HumanSpheres scene(std::mt19937& rng, std::uint64_t capture_us, double shift_m) {
  std::uniform_real_distribution<double> u(-1, 1);
  protocol::HumanSpheres hs;
  hs.capture_time_us = capture_us;
  hs.human_count = 2;
  for (std::size_t h = 0; h < 2; ++h) {
    const double side = h == 0 ? 1.0 : -1.0;
    const double cx = 0.6 + 0.4 * u(rng), cy = side * (0.9 + shift_m) + 0.2 * u(rng);
    protocol::Human& hm = hs.humans[h];
    hm.state = protocol::TrackingState::kTracked;
    hm.sphere_count = 24;
    for (std::size_t i = 0; i < 24; ++i) {
      hm.spheres[i] = protocol::Sphere{
          static_cast<float>(cx + 0.2 * u(rng)), static_cast<float>(cy + 0.2 * u(rng)),
          static_cast<float>(0.1 + 0.075 * static_cast<double>(i)), 0.1F, 255};
    }
  }
  return hs;
}

// Steal time of all CPUs (jiffies) from /proc/stat: time the hypervisor ran something else
// while this guest's vCPU was runnable. It explains a max that no code path can produce.
long long steal_jiffies() {
  std::FILE* f = std::fopen("/proc/stat", "r");
  if (f == nullptr) return -1;
  long long v[8] = {};
  // The kernel writes this line; a malformed one gives n != 8 and -1 below.
  // NOLINTNEXTLINE(cert-err34-c)
  const int n = std::fscanf(f, "cpu %lld %lld %lld %lld %lld %lld %lld %lld", &v[0], &v[1], &v[2],
                            &v[3], &v[4], &v[5], &v[6], &v[7]);
  (void)std::fclose(f);  // read-only: nothing to lose
  return n == 8 ? v[7] : -1;
}

double quantile(const std::vector<std::uint32_t>& sorted_ns, double q) {
  const auto i = static_cast<std::size_t>(q * static_cast<double>(sorted_ns.size() - 1));
  return static_cast<double>(sorted_ns[i]) * 1e-3;
}

}  // namespace

int main(int argc, char** argv) {
  long cycles = 1'000'000;
  bool json = false, worst = false, rt = false;
  long waypoints = 2;
  double shift_m = 0;
  bool scaling = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--cycles") == 0 && i + 1 < argc) {
      cycles = std::strtol(argv[++i], nullptr, 10);
    } else if (std::strcmp(argv[i], "--json") == 0) {
      json = true;
    } else if (std::strcmp(argv[i], "--worst-case-rollout") == 0) {
      worst = true;
    } else if (std::strcmp(argv[i], "--waypoints") == 0 && i + 1 < argc) {
      waypoints = std::strtol(argv[++i], nullptr, 10);
      if (waypoints < 2 || waypoints > static_cast<long>(protocol::kMaxWaypoints)) {
        std::fprintf(stderr, "bench_safety_cycle: --waypoints must be 2..%zu\n", protocol::kMaxWaypoints);
        return 2;
      }
    } else if (std::strcmp(argv[i], "--rt") == 0) {
      rt = true;
    } else if (std::strcmp(argv[i], "--mode") == 0 && i + 1 < argc) {
      const std::string mode = argv[++i];
      if (mode != "bimodal" && mode != "scaling") {
        std::fprintf(stderr, "bench_safety_cycle: --mode must be bimodal or scaling\n");
        return 2;
      }
      scaling = mode == "scaling";
    } else if (std::strcmp(argv[i], "--shift") == 0 && i + 1 < argc) {
      shift_m = std::strtod(argv[++i], nullptr);
      if (!(shift_m >= 0 && shift_m <= 5)) {
        std::fprintf(stderr, "bench_safety_cycle: --shift must be 0..5 m\n");
        return 2;
      }
    } else {
      std::fprintf(
          stderr,
          "usage: bench_safety_cycle [--cycles N] [--worst-case-rollout] [--waypoints N] [--rt] "
          "[--mode bimodal|scaling] [--shift M] [--json]\n");
      return 2;
    }
  }
  if (cycles < 1) cycles = 1;
  RobotModel model;
  std::string error;
  const std::string robot = std::string(HC_SOURCE_DIR) + "/config/robots/kr6r900sixx.robot";
  if (!load_robot_model(robot, &model, &error)) {
    std::fprintf(stderr, "bench_safety_cycle: %s\n", error.c_str());
    return 2;
  }
  MonitorConfig cfg;
  cfg.rollout.min_horizon_s = 0.5;
  cfg.hold_time_us = 0;
  // The bench's arm keeps swinging while STOP is commanded: the stop-effect checks run every
  // cycle (their cost is measured) but their tolerances are opened so the monitor stays out of
  // a latched FAULT, as a controller that obeys would keep it.
  cfg.robot_checks.stop_ack_slack_s = 1e6;
  cfg.robot_checks.envelope_tolerance_rad_s = 1e6;
  // The 64 scenes rotate every cycle, so their bodies "jump": judged (the cost is in), not held
  // against them.
  cfg.body.max_speed_m_s = 1e6;
  cfg.speed_scaling = scaling;
  SafetyMonitor monitor(model, cfg);

  // The arm swings A1 at 2 rad/s with the elbow bent, following a plan (unless
  // --worst-case-rollout).
  RobotState s;
  s.joint_count = 6;
  s.q = {0.0, -1.2, 1.4, 0.0, 0.6, 0.0};
  s.qd = {2.0, 0.5, -0.5, 0.0, 0.0, 0.0};
  protocol::RobotPlan plan;
  plan.joint_count = 6;
  // A straight joint-space line through the state, from 1 s before to 1 s after now.
  plan.waypoint_count = static_cast<std::uint8_t>(waypoints);
  for (long w = 0; w < waypoints; ++w) {
    plan.waypoints[static_cast<std::size_t>(w)].t_offset_us =
        static_cast<std::uint32_t>(2'000'000 * w / (waypoints - 1));
  }
  std::mt19937 rng(99);
  constexpr int kScenes = 64;
  std::vector<protocol::HumanSpheres> scenes;
  scenes.reserve(kScenes);
  for (int i = 0; i < kScenes; ++i) scenes.push_back(scene(rng, 0, shift_m));

  std::vector<std::uint32_t> ns(static_cast<std::size_t>(cycles));
  if (rt) {
    const std::string notes = safety::app::apply_realtime({true, 80, 1});
    if (!notes.empty()) std::fprintf(stderr, "bench_safety_cycle: notice: %s", notes.c_str());
  }
  std::uint64_t t_us = 1'000'000;
  int runs = 0, stops = 0, faults = 0, plan_cycles = 0;
  long slows = 0, slow_pct_sum = 0, probes_sum = 0, bisected = 0, search_parity = 0;
  std::vector<std::uint32_t> search_ns;
  search_ns.reserve(scaling ? static_cast<std::size_t>(cycles) : 0);
  int probes_max = 0;
  // Scaling: the arm's path rate follows the commanded override (30 ms, then 4 / s).
  const std::array<double, 6> base_qd = {2.0, 0.5, -0.5, 0.0, 0.0, 0.0};
  double rate = 1.0, target = 1.0;
  std::uint64_t target_since = 0;
  const long long steal0 = steal_jiffies();
  g_allocs.store(0);
  g_armed.store(true);
  for (long c = 0; c < cycles; ++c) {
    t_us += 4000;
    protocol::HumanSpheres& hs = scenes[static_cast<std::size_t>(c % kScenes)];
    hs.capture_time_us = t_us;
    plan.start_time_us = t_us - 1'000'000;
    for (long w = 0; w < waypoints; ++w) {
      const double u = -1.0 + 2.0 * static_cast<double>(w) / static_cast<double>(waypoints - 1);
      for (std::size_t j = 0; j < 6; ++j) {
        // Scaling: the plan is timed at 100 % (the arm runs it at the override's rate).
        const double v = scaling ? (s.qd[0] < 0 ? -base_qd[j] : base_qd[j]) : s.qd[j];
        plan.waypoints[static_cast<std::size_t>(w)].q[j] = static_cast<float>(s.q[j] + v * u);
      }
    }
    CycleInputs in;
    in.now_us = t_us;
    in.robot_read_ok = true;
    in.robot = &s;
    const std::uint64_t t0 = now_ns();
    monitor.accept_spheres(hs, t_us);
    if (!worst) monitor.accept_plan(plan, t_us);
    const CycleResult& r = monitor.step(in);
    const std::uint64_t t1 = now_ns();
    ns[static_cast<std::size_t>(c)] = static_cast<std::uint32_t>(t1 - t0);
    // The arm really moves (the speed cross-check compares qd with the motion of q) and swings
    // back every second; the controller echoes every command (the stop-effect check).
    s.command_echo = r.command.heartbeat;
    for (std::size_t j = 0; j < 6; ++j) s.q[j] += s.qd[j] * 0.004;
    if ((c + 1) % 250 == 0) {
      for (std::size_t j = 0; j < 6; ++j) s.qd[j] = -s.qd[j];
    }
    if (scaling) {
      const double commanded = r.command.safety_stop_2 ? 0.1 : r.command.override_pct / 100.0;
      if (commanded != target) {
        target = commanded;
        target_since = t_us;
      }
      if (t_us - target_since > 30'000) {
        rate = target > rate ? target : std::max(target, rate - 4.0 * 0.004);
      }
      const double sign = s.qd[0] < 0 ? -1.0 : 1.0;
      for (std::size_t j = 0; j < 6; ++j) s.qd[j] = sign * base_qd[j] * rate;
      if (r.mode == protocol::SafetyMode::kSlow) {
        ++slows;
        slow_pct_sum += r.command.override_pct;
      }
      probes_sum += r.scaling.probes;
      // The search's most: 1 + 1 + kScalingMaxIterations probes on this cycle's inputs.
      if (r.scaling.probes > 0) {
        const ScalingView view = monitor.scaling_view();
        const std::uint64_t s0 = now_ns();
        std::uint8_t pct = 100;
        bool pass = false;
        for (std::size_t k = 0; k < 2 + kScalingMaxIterations; ++k) {
          const ScaledCheck ch = view.scaling->check(pct, view.input, *view.state, *view.rollout,
                                                     *view.separation, *view.prefix);
          pass = pass != ch.pass;  // keep the result alive
          pct = static_cast<std::uint8_t>(k == 0 ? view.scaling->min_pct() : 10 + (k * 37) % 90);
        }
        search_ns.push_back(static_cast<std::uint32_t>(now_ns() - s0));
        if (pass) ++search_parity;
      }
      probes_max = std::max<int>(probes_max, r.scaling.probes);
      if (r.scaling.probes > 2) ++bisected;
    }
    if (r.mode == protocol::SafetyMode::kRun) ++runs;
    if (r.mode == protocol::SafetyMode::kStop) ++stops;
    if (r.mode == protocol::SafetyMode::kFault) ++faults;
    if (r.rollout_source == RolloutSource::kPlan) ++plan_cycles;
    // A SCHED_FIFO task that never sleeps is throttled by the kernel (sched_rt_runtime_us,
    // 950 ms per second), which would show up as a 50 ms "cycle". The real loop sleeps every
    // 4 ms; pause 2 ms every 200 cycles (~3 ms of work) outside the timed region.
    if (rt && c % 200 == 199) {
      timespec pause{0, 2'000'000};
      nanosleep(&pause, nullptr);
    }
  }
  g_armed.store(false);
  const long allocations = g_allocs.load();
  const long long steal = steal_jiffies() - steal0;
  // Interference-free worst case: each of the kScenes inputs recurs every kScenes cycles, so
  // the smallest time seen for a scene is its compute time without preemption; the largest of
  // those is the worst case of the code itself on this machine.
  std::vector<std::uint32_t> scene_min(kScenes, UINT32_MAX);
  for (long c = 0; c < cycles; ++c) {
    std::uint32_t& m = scene_min[static_cast<std::size_t>(c % kScenes)];
    m = std::min(m, ns[static_cast<std::size_t>(c)]);
  }
  const double scene_max_us =
      static_cast<double>(*std::max_element(scene_min.begin(), scene_min.end())) * 1e-3;
  std::vector<std::uint32_t> sorted = ns;
  std::sort(sorted.begin(), sorted.end());
  double mean = 0;
  for (std::uint32_t v : ns) mean += static_cast<double>(v);
  mean = mean / static_cast<double>(ns.size()) * 1e-3;
  const double median = quantile(sorted, 0.5), p99 = quantile(sorted, 0.99);
  const double p9999 = quantile(sorted, 0.9999);
  const double max = static_cast<double>(sorted.back()) * 1e-3;
  std::printf(
      "bench_safety_cycle: KR 6 R900 sixx, 2 humans x 24 spheres, horizon 0.5 s, %zu "
      "intervals, %s roll-out (%d of %ld cycles, %ld plan waypoints)%s\n",
      cfg.rollout.intervals, worst ? "worst-case" : "plan", plan_cycles, cycles, waypoints,
      rt ? ", SCHED_FIFO" : "");
  std::printf(
      "cycles %ld  mean %.2f us  median %.2f us  p99 %.2f us  p99.99 %.2f us  max %.2f us"
      "  allocations %ld  (RUN %d, STOP %d)\n",
      cycles, mean, median, p99, p9999, max, allocations, runs, stops);
  std::printf(
      "interference-free worst case (max over %d scenes of their fastest run) %.2f us; "
      "CPU steal during the run %lld jiffies\n",
      kScenes, scene_max_us, steal);
  const double probes_mean = static_cast<double>(probes_sum) / static_cast<double>(cycles);
  const double mean_slow =
      slows > 0 ? static_cast<double>(slow_pct_sum) / static_cast<double>(slows) : 0;
  std::sort(search_ns.begin(), search_ns.end());
  const double search_median = search_ns.empty() ? 0 : quantile(search_ns, 0.5);
  const double search_p99 = search_ns.empty() ? 0 : quantile(search_ns, 0.99);
  if (scaling) {
    std::printf(
        "speed scaling: SLOW %ld cycles (mean override %.1f %%), probes mean %.2f max %d, "
        "bisected %ld cycles, speed not reduced %u; a full search (%zu probes) median %.2f us, "
        "p99 %.2f us (%ld)\n",
        slows, mean_slow, probes_mean, probes_max, bisected, monitor.counters().speed_not_reduced,
        2 + kScalingMaxIterations, search_median, search_p99, search_parity);
  }
  if (json) {
    std::printf(
        "{\"cycles\": %ld, \"rollout\": \"%s\", \"intervals\": %zu, \"horizon_s\": 0.5, "
        "\"spheres\": 48, \"mean_us\": %.3f, \"median_us\": %.3f, \"p99_us\": %.3f, "
        "\"p9999_us\": %.3f, \"max_us\": %.3f, \"allocations\": %ld, \"run_cycles\": %d, "
        "\"stop_cycles\": %d, \"fault_cycles\": %d, \"plan_cycles\": %d, \"shift_m\": %.2f, "
        "\"rt\": %s, \"scene_worst_us\": %.3f, \"steal_jiffies\": %lld, \"mode\": \"%s\", "
        "\"slow_cycles\": %ld, \"mean_slow_pct\": %.1f, \"probes_mean\": %.3f, "
        "\"probes_max\": %d, \"bisected_cycles\": %ld, \"speed_not_reduced\": %u, "
        "\"scaling_search_us\": %.3f, \"scaling_search_p99_us\": %.3f}\n",
        cycles, worst ? "worst_case" : "plan", cfg.rollout.intervals, mean, median, p99, p9999, max,
        allocations, runs, stops, faults, plan_cycles, shift_m, rt ? "true" : "false", scene_max_us,
        steal, scaling ? "scaling" : "bimodal", slows, mean_slow, probes_mean, probes_max, bisected,
        monitor.counters().speed_not_reduced, search_median, search_p99);
  }
  return allocations == 0 ? 0 : 1;
}
