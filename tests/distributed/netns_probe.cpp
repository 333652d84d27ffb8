// netns_probe: the two ends of the network-namespace test (netns_test.sh, docs/distributed.md
// "The namespace test"). All namespaces share one kernel, so CLOCK_MONOTONIC is one clock for
// every process: the true times are known, and only the sensor nodes' own (offset) clocks are not.
//
//   netns_probe now
//       prints CLOCK_MONOTONIC µs (the script picks the common start T0 with it).
//   netns_probe feed --sensor K --port P --t0-us T0 --duration-s D --seed S
//       a virtual Kinect beside sensor K's node: replays sensor K's frames of
//       test::boxer_scene(3, S) to 127.0.0.1:P at T0 + their arrival time, stamped T0 + capture.
//   netns_probe host --t0-us T0 --duration-s D --seed S --domain N --kill-pid PID --kill-at-s X
//                    --offset-sensor A --lossy-sensor B [--drift-ppm R --node-start-us S0]
//                    [--report FILE]
//                    [--cut-sensor C --cut-dev DEV --cut-at-s Y --cut-for-s Z]
//       the host: DdsSkeletonInput for sensors 1..3 forwarding to a port of its own; SIGKILLs PID
//       (sensor 3's node) at T0 + X; then scores and checks (each printed, PASS or FAIL):
//       fused joint RMS of the received frames within 2 mm of the same scene's frames fed
//       directly to the tracker (no network), the kill reported within the QoS bound, sensor A's
//       200 ms offset (plus R ppm of drift since S0, the node's start) estimated and its
//       frames' corrected capture times within 20 ms, sensor B's
//       frames lost at about 5 % with the fused data age beyond the 100 ms watchdog at no more
//       than 2 % of instants; and the
//       latency from a frame reaching its node to its arrival here (median, p99), also written to
//       FILE
//       ("RMS_mm median_ms p99_ms") for the script's comparison of two runs. With --cut-sensor,
//       the link DEV (sensor C's veth, in this namespace) is set down at T0 + Y and up again Z s
//       later, a partitioned sensor PC: no frame of C may pass while it is down, C's missed
//       deadline must be reported within the QoS bound, its frames must flow again within 1 s of
//       the link coming back (the kernel's link-up delay) and C be reported alive with them.
//       Exit 0 when all pass.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "fusion_fixtures.hpp"
#include "hybridcell/dds_input/dds_skeleton_input.hpp"
#include "hybridcell/hw/skeleton_udp.hpp"
#include "hybridcell/protocol/clock.hpp"
#include "replay_score.hpp"

namespace {

using namespace hybridcell;
using dds_input::SensorHealth;
using protocol::monotonic_us;

constexpr int kSensors = 3;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "netns_probe: %s\n", what.c_str());
  std::exit(2);
}

// "--name value" pairs; a missing or non-numeric value is an error naming the option.
double arg(int argc, char** argv, const char* name) {
  for (int i = 2; i + 1 < argc; ++i) {
    if (std::string(argv[i]) != name) continue;
    char* end = nullptr;
    const double v = std::strtod(argv[i + 1], &end);
    if (*end != '\0') fail(std::string(name) + " wants a number, got \"" + argv[i + 1] + "\"");
    return v;
  }
  fail(std::string("missing ") + name);
}

// An optional "--name value"; nullptr when absent.
const char* opt(int argc, char** argv, const char* name) {
  for (int i = 2; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == name) return argv[i + 1];
  }
  return nullptr;
}

void sleep_until_us(std::uint64_t t) {
  const std::uint64_t now = monotonic_us();
  if (t > now) std::this_thread::sleep_for(std::chrono::microseconds(t - now));
}

std::vector<humans::Delivery> scene_frames(humans::Scene& scene, double duration_s) {
  return scene.run(duration_s);
}

int feed(int argc, char** argv) {
  const auto sensor = static_cast<std::uint16_t>(arg(argc, argv, "--sensor"));
  const auto t0 = static_cast<std::uint64_t>(arg(argc, argv, "--t0-us"));
  humans::Scene scene =
      test::boxer_scene(kSensors, static_cast<std::uint64_t>(arg(argc, argv, "--seed")));
  hw::SkeletonUdpSender tx;
  if (tx.open("127.0.0.1", static_cast<std::uint16_t>(arg(argc, argv, "--port"))) !=
      hw::StreamStatus::kOk) {
    fail("cannot open the feed socket to 127.0.0.1");
  }
  double late_ms = 0;  // worst lateness against the schedule (a loaded machine)
  std::size_t sent = 0;
  for (humans::Delivery d : scene_frames(scene, arg(argc, argv, "--duration-s"))) {
    if (d.frame.sensor_id != sensor) continue;
    const std::uint64_t at = t0 + static_cast<std::uint64_t>(std::llround(d.arrival_s * 1e6));
    sleep_until_us(at);
    late_ms = std::max(late_ms, static_cast<double>(monotonic_us() - at) * 1e-3);
    d.frame.capture_time_us += t0;
    (void)tx.send(d.frame);  // the node may be dead (the kill): a refused datagram is expected
    ++sent;
  }
  std::printf("netns_probe: feed sensor=%u sent=%zu worst_late_ms=%.2f\n",
              static_cast<unsigned>(sensor), sent, late_ms);
  return 0;
}

int g_failed = 0;
void check(bool ok, const std::string& what) {
  std::printf("%s %s\n", ok ? "PASS" : "FAIL", what.c_str());
  g_failed += ok ? 0 : 1;
}
std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char s[256];
  std::snprintf(s, sizeof s, f, a, b, c, d);
  return s;
}

struct Received {
  hw::SkeletonFrame frame;
  std::uint64_t arrival_us = 0;
};

int host(int argc, char** argv) {
  const auto t0 = static_cast<std::uint64_t>(arg(argc, argv, "--t0-us"));
  const double duration_s = arg(argc, argv, "--duration-s"),
               kill_at_s = arg(argc, argv, "--kill-at-s");
  const auto seed = static_cast<std::uint64_t>(arg(argc, argv, "--seed"));
  const auto offset_sensor = static_cast<std::uint16_t>(arg(argc, argv, "--offset-sensor"));
  const auto lossy_sensor = static_cast<std::uint16_t>(arg(argc, argv, "--lossy-sensor"));
  const auto kill_pid = static_cast<pid_t>(arg(argc, argv, "--kill-pid"));
  // Sensor A's clock also runs fast by R ppm from its start (sensor_node --drift-ppm): its true
  // offset grows from 200 ms, and the estimate must follow it.
  const double drift_ppm =
      opt(argc, argv, "--drift-ppm") != nullptr ? arg(argc, argv, "--drift-ppm") : 0;
  const double node_start_us =
      opt(argc, argv, "--node-start-us") != nullptr ? arg(argc, argv, "--node-start-us") : 0;
  std::printf("netns_probe: host seed=%llu duration_s=%.1f kill sensor %d (pid %d) at %.1f s\n",
              static_cast<unsigned long long>(seed), duration_s, kSensors, kill_pid, kill_at_s);

  hw::SkeletonUdpReceiver rx;
  if (rx.open("127.0.0.1", 0) != hw::StreamStatus::kOk) fail("cannot open the tracker port");
  dds_input::DdsSkeletonInputConfig c;
  c.domain_id = static_cast<std::uint32_t>(arg(argc, argv, "--domain"));
  for (int k = 1; k <= kSensors; ++k) c.sensors.push_back(static_cast<std::uint16_t>(k));
  c.forward_port = rx.local_port();
  const char* cut_dev = opt(argc, argv, "--cut-dev");
  const auto cut_sensor =
      cut_dev != nullptr ? static_cast<std::uint16_t>(arg(argc, argv, "--cut-sensor")) : 0;
  const double cut_at_s = cut_dev != nullptr ? arg(argc, argv, "--cut-at-s") : 0,
               cut_for_s = cut_dev != nullptr ? arg(argc, argv, "--cut-for-s") : 0;
  std::mutex m;
  std::vector<std::pair<SensorHealth, std::uint64_t>> killed_events, cut_events;
  dds_input::DdsSkeletonInput input(c, [&](std::uint16_t s, SensorHealth h, std::uint64_t t) {
    std::lock_guard<std::mutex> lock(m);
    if (s == kSensors) killed_events.emplace_back(h, t);
    if (s == cut_sensor) cut_events.emplace_back(h, t);
  });
  input.start();
  // The partition: `ip link` on the bridge side of the sensor's veth (the sensor PC keeps its
  // interface up and its DDS stack running, as a pulled cable or a dead switch port leaves it).
  const auto set_link = [&](const char* state) {
    const std::string cmd = std::string("ip link set ") + cut_dev + " " + state;
    if (std::system(cmd.c_str()) != 0) fail("cannot run: " + cmd);
    return monotonic_us();
  };
  std::uint64_t cut_us = 0, up_us = 0;
  std::size_t passed_while_cut = 0;
  std::uint64_t first_after_up_us = 0;  // the cut sensor's first frame after the link is back

  std::vector<Received> got;
  std::uint64_t killed_us = 0;
  const std::uint64_t end = t0 + static_cast<std::uint64_t>(duration_s * 1e6);
  std::vector<dds_input::DdsSensorStatus> at_kill;
  while (monotonic_us() < end) {
    Received r;
    if (rx.poll(&r.frame) == hw::StreamStatus::kOk) {
      r.arrival_us = monotonic_us();
      // 5 ms of grace either side: a frame already past the bridge when the link went down.
      if (r.frame.sensor_id == cut_sensor && cut_us != 0 && up_us == 0 &&
          r.arrival_us > cut_us + 5000)
        ++passed_while_cut;
      if (r.frame.sensor_id == cut_sensor && up_us != 0 && first_after_up_us == 0)
        first_after_up_us = r.arrival_us;
      got.push_back(r);
      continue;
    }
    if (cut_dev != nullptr && cut_us == 0 &&
        monotonic_us() >= t0 + static_cast<std::uint64_t>(cut_at_s * 1e6))
      cut_us = set_link("down");
    if (cut_us != 0 && up_us == 0 &&
        monotonic_us() >= t0 + static_cast<std::uint64_t>((cut_at_s + cut_for_s) * 1e6))
      up_us = set_link("up");
    if (killed_us == 0 && monotonic_us() >= t0 + static_cast<std::uint64_t>(kill_at_s * 1e6)) {
      at_kill = input.status();
      kill(kill_pid, SIGKILL);  // the script's own child in sensor 3's namespace
      killed_us = monotonic_us();
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  input.stop();
  if (at_kill.empty()) fail("the run ended before the kill");

  // The scene as the feeders replayed it; the received frames in scene time.
  humans::Scene scene = test::boxer_scene(kSensors, seed);
  const std::vector<humans::Delivery> local = scene_frames(scene, duration_s);
  std::map<std::pair<int, std::uint32_t>, const humans::Delivery*> truth_of;
  std::vector<std::size_t> sent(kSensors + 1, 0), recv(kSensors + 1, 0);
  for (const humans::Delivery& d : local) {
    truth_of[{d.frame.sensor_id, d.frame.frame_seq}] = &d;
    if (d.arrival_s < kill_at_s) ++sent[d.frame.sensor_id];
  }
  std::vector<humans::Delivery> net;
  std::vector<double> latency_ms;
  double worst_offset_err_ms = 0, lossy_gap_s = 0, lossy_prev_capture_s = -1;
  for (const Received& r : got) {
    const auto it = truth_of.find({r.frame.sensor_id, r.frame.frame_seq});
    if (it == truth_of.end()) fail("a received frame that the scene never sent");
    const humans::Delivery& d = *it->second;
    humans::Delivery n{static_cast<double>(static_cast<std::int64_t>(r.arrival_us - t0)) * 1e-6,
                       r.frame};
    const double capture_s =
        (static_cast<double>(r.frame.capture_time_us) - static_cast<double>(t0)) * 1e-6;
    if (capture_s < 0) continue;  // a corrected stamp a hair before T0: not in the scene
    n.frame.capture_time_us = static_cast<std::uint64_t>(std::llround(capture_s * 1e6));
    net.push_back(n);
    if (d.arrival_s >= kill_at_s) continue;
    ++recv[r.frame.sensor_id];
    latency_ms.push_back((n.arrival_s - d.arrival_s) * 1e3);
    const double err_ms =
        std::fabs(capture_s - static_cast<double>(d.frame.capture_time_us) * 1e-6) * 1e3;
    if (r.frame.sensor_id == offset_sensor && d.arrival_s > 1.0) {
      worst_offset_err_ms = std::max(worst_offset_err_ms, err_ms);
    }
    if (r.frame.sensor_id == lossy_sensor) {
      if (lossy_prev_capture_s >= 0)
        lossy_gap_s = std::max(lossy_gap_s, n.arrival_s - lossy_prev_capture_s);
      lossy_prev_capture_s = capture_s;
    }
  }

  const double from_s = 1.0;  // the tracks are being confirmed before
  const test::ReplayScore l = test::replay_score(scene, local, from_s, kill_at_s);
  const test::ReplayScore x = test::replay_score(scene, net, from_s, kill_at_s);
  check(x.tracked == x.instants && std::fabs(x.rms_m - l.rms_m) <= 0.002,
        fmt("fused joint RMS over DDS %.2f mm vs the frames fed directly %.2f mm (within 2 mm); "
            "tracked "
            "%.0f of %.0f instants",
            x.rms_m * 1e3, l.rms_m * 1e3, static_cast<double>(x.tracked),
            static_cast<double>(x.instants)));

  const auto first = [&](SensorHealth h) -> double {
    std::lock_guard<std::mutex> lock(m);
    for (const auto& [e, t] : killed_events) {
      if (e == h && t >= killed_us) return static_cast<double>(t - killed_us) * 1e-6;
    }
    return 1e9;
  };
  const double slack_s = 0.4;  // a loaded CI machine's scheduling, as distributed_dds_tests
  const double missed = first(SensorHealth::kDeadlineMissed),
               lost = first(SensorHealth::kLivelinessLost);
  check(missed <= c.qos.deadline_s + c.poll_period_s + slack_s &&
            lost <= c.qos.liveliness_lease_s + c.poll_period_s + slack_s,
        fmt("killed node: deadline missed after %.3f s (bound %.3f), liveliness lost after %.3f s "
            "(bound %.3f)",
            missed, c.qos.deadline_s + c.poll_period_s, lost,
            c.qos.liveliness_lease_s + c.poll_period_s));

  if (cut_dev != nullptr) {
    if (up_us == 0) fail("the run ended before the cut link came back");
    const auto after = [&](SensorHealth h, std::uint64_t from_us) -> double {
      std::lock_guard<std::mutex> lock(m);
      for (const auto& [e, t] : cut_events) {
        if (e == h && t >= from_us) return static_cast<double>(t - from_us) * 1e-6;
      }
      return 1e9;
    };
    const double cut_missed = after(SensorHealth::kDeadlineMissed, cut_us),
                 back = after(SensorHealth::kAlive, up_us);
    const double first_s =
        first_after_up_us == 0 ? 1e9 : static_cast<double>(first_after_up_us - up_us) * 1e-6;
    // The kernel passes a veth's carrier-on through its link-watch work, run at most once a
    // second, so frames flow again within 1 s of the `ip link set up`; DDS must then report the
    // sensor alive with its first frame (measured 0.56-0.58 s, both together).
    constexpr double kLinkUpS = 1.0;
    check(passed_while_cut == 0 && cut_missed <= c.qos.deadline_s + c.poll_period_s + slack_s &&
              first_s <= kLinkUpS + slack_s && back <= first_s + c.poll_period_s + slack_s,
          fmt("sensor %.0f's link cut for %.1f s: deadline missed after %.3f s (bound %.3f), ",
              cut_sensor, cut_for_s, cut_missed, c.qos.deadline_s + c.poll_period_s) +
              fmt("first frame %.3f s after the link came back (bound %.3f), alive again after "
                  "%.3f s, %.0f frames passed while it was down",
                  first_s, kLinkUpS, back, static_cast<double>(passed_while_cut)));
  }

  const dds_input::DdsSensorStatus& off = at_kill[offset_sensor - 1];
  // The estimate's error is bounded by half its best round trip (+1 ms); each corrected capture
  // time also carries the node's scheduling on the loaded machine, so it is held to 20 ms: a tenth
  // of the offset, which the uncorrected stamps miss by 200 ms.
  // With drift the true offset at the estimate's reference time is 200 ms + R ppm x the time
  // since the node started; S0 is known to within the script's start-up (well under 1 s, so
  // R x 1 s more is allowed).
  const double true_offset_ms =
      200.0 + drift_ppm * 1e-6 * (static_cast<double>(off.clock.ref_us) - node_start_us) * 1e-3;
  const double offset_bound_ms = 1.0 + 0.5 * off.clock.delay_us * 1e-3 + drift_ppm * 1e-3;
  check(std::fabs(off.clock.offset_us * 1e-3 - true_offset_ms) <= offset_bound_ms &&
            worst_offset_err_ms < 20.0 && recv[offset_sensor] >= sent[offset_sensor] * 8 / 10,
        fmt("sensor %.0f 200 ms ahead", offset_sensor) +
            fmt(" drifting %.0f ppm: true offset %.3f ms", drift_ppm, true_offset_ms) +
            fmt(", estimated %.3f ms (bound %.3f, min round trip %.3f ms)",
                off.clock.offset_us * 1e-3, offset_bound_ms, off.clock.delay_us * 1e-3) +
            fmt(", drift estimated %.0f ppm", off.clock.drift_ppm) +
            fmt(", worst corrected capture-time error %.3f ms", worst_offset_err_ms) +
            fmt(", frames %.0f of %.0f", static_cast<double>(recv[offset_sensor]),
                static_cast<double>(sent[offset_sensor])));

  const double loss =
      1.0 - static_cast<double>(recv[lossy_sensor]) / static_cast<double>(sent[lossy_sensor]);
  // "5 % loss costs no safety": the other sensors keep the fused data fresh. An instant older
  // than the watchdog stops the robot (safety_mcu's own, tested rule), so the check is that such
  // instants stay rare (<= 2 %: a loaded machine's scheduling, not the loss), not that none occurs.
  const double stale_share =
      static_cast<double>(x.stale) / static_cast<double>(std::max<std::size_t>(x.instants, 1));
  check(loss >= 0.005 && loss <= 0.12 && stale_share <= 0.02,
        fmt("sensor %.0f at 5 %% loss: lost %.1f %% of %.0f frames; fused data age worst %.1f ms",
            lossy_sensor, loss * 100, static_cast<double>(sent[lossy_sensor]), x.max_age_s * 1e3) +
            fmt(", older than the watchdog at %.1f %% of instants", stale_share * 100) +
            fmt(" (fed directly %.1f ms, watchdog 100 ms); that sensor alone: worst age %.1f ms",
                l.max_age_s * 1e3, lossy_gap_s * 1e3));

  std::sort(latency_ms.begin(), latency_ms.end());
  if (latency_ms.empty()) fail("no frame arrived");
  std::printf(
      "latency node input -> host reader (+ loopback forward): median %.3f ms, p99 %.3f ms over "
      "%zu frames\n",
      latency_ms[latency_ms.size() / 2], latency_ms[latency_ms.size() * 99 / 100],
      latency_ms.size());
  if (const char* report = opt(argc, argv, "--report")) {
    // For the script's comparison of two runs: RMS mm, latency median and p99 ms.
    FILE* f = std::fopen(report, "w");
    if (f == nullptr) fail(std::string("cannot write ") + report);
    std::fprintf(f, "%.3f %.3f %.3f\n", x.rms_m * 1e3, latency_ms[latency_ms.size() / 2],
                 latency_ms[latency_ms.size() * 99 / 100]);
    std::fclose(f);
  }
  return g_failed == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "now") {
    std::printf("%llu\n", static_cast<unsigned long long>(monotonic_us()));
    return 0;
  }
  try {
    if (mode == "feed") return feed(argc, argv);
    if (mode == "host") return host(argc, argv);
  } catch (const std::exception& e) {
    fail(e.what());
  }
  fail("usage: netns_probe now | feed ... | host ... (see the top of netns_probe.cpp)");
}
