// The perception side on DDS (issue 25, docs/distributed.md): frames a sensor node publishes
// reach the tracker's entry point intact, bad samples are refused, and a sensor_node process
// that dies (SIGKILL) or freezes (SIGSTOP) is reported within the QoS bound while the people
// only it saw go lost. Real Cyclone DDS participants on a domain of this process's own
// (1 + pid % 100, printed), real sensor_node processes, real sockets.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "fusion_fixtures.hpp"
#include "hybridcell/dds_input/dds_skeleton_input.hpp"
#include "hybridcell/hw/skeleton_udp.hpp"
#include "hybridcell/protocol/clock.hpp"
#include "hybridcell/tracking/live_tracker.hpp"

// Last: CppUTest's leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

extern char** environ;

namespace {

using namespace hybridcell;
using dds_input::SensorHealth;
using protocol::monotonic_us;

std::uint32_t test_domain() {
  static const std::uint32_t d = [] {
    const auto id = static_cast<std::uint32_t>(1 + getpid() % 100);
    std::printf("\n  [dds domain %u]\n", id);
    return id;
  }();
  return d;
}

// Waits up to `timeout_s` for `done`, polling every 5 ms; true when it held.
template <class F>
bool wait_for(F done, double timeout_s) {
  const std::uint64_t until = monotonic_us() + static_cast<std::uint64_t>(timeout_s * 1e6);
  while (monotonic_us() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

// A free UDP port on loopback (bound then released).
std::uint16_t free_port() {
  hw::SkeletonUdpReceiver r;
  CHECK(r.open("127.0.0.1", 0) == hw::StreamStatus::kOk);
  return r.local_port();
}

// A sensor_node child process; SIGKILLed and reaped by the destructor if still running.
class Node {
 public:
  Node(std::uint16_t sensor, std::uint16_t listen_port, double offset_ms = 0,
       double drift_ppm = 0) {
    const std::string sensor_s = std::to_string(sensor),
                      listen = "127.0.0.1:" + std::to_string(listen_port),
                      domain = std::to_string(test_domain()), offset = std::to_string(offset_ms),
                      drift = std::to_string(drift_ppm);
    const char* argv[] = {HC_SENSOR_NODE, "--sensor",    sensor_s.c_str(), "--listen",
                          listen.c_str(), "--domain",    domain.c_str(),   "--offset-ms",
                          offset.c_str(), "--drift-ppm", drift.c_str(),    "--exit-with-parent",
                          nullptr};
    CHECK_EQUAL(
        0, posix_spawn(&pid_, HC_SENSOR_NODE, nullptr, nullptr, const_cast<char**>(argv), environ));
  }
  ~Node() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;
  // Never kill(-1, ...): that would signal every process this user may signal.
  void signal(int sig) {
    if (pid_ > 0) kill(pid_, sig);
  }
  void reap() {
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

// Records the health changes the input reports, with their times.
struct HealthLog {
  std::mutex m;
  std::vector<std::pair<SensorHealth, std::uint64_t>> events;
  dds_input::DdsSkeletonInput::HealthObserver observer() {
    return [this](std::uint16_t, SensorHealth h, std::uint64_t t) {
      std::lock_guard<std::mutex> lock(m);
      events.emplace_back(h, t);
    };
  }
  // Time of the first event `h` at or after `since_us`; 0 if none.
  std::uint64_t first(SensorHealth h, std::uint64_t since_us) {
    std::lock_guard<std::mutex> lock(m);
    for (const auto& [e, t] : events) {
      if (e == h && t >= since_us) return t;
    }
    return 0;
  }
};

// Boxer frames from sensor 1 (identity extrinsics) stamped on CLOCK_MONOTONIC, at 30 Hz.
class Feeder {
 public:
  explicit Feeder(std::uint16_t port) {
    CHECK(tx_.open("127.0.0.1", port) == hw::StreamStatus::kOk);
  }
  // One frame captured now.
  void send_one() {
    const double t = static_cast<double>(monotonic_us()) * 1e-6;
    const hw::SkeletonFrame f =
        test::frame_of(test::clip("Boxing_Toes.bvh")->frames[0], {0, 0, 2.5}, t, ++seq_);
    capture_us_.push_back(f.capture_time_us);
    (void)tx_.send(f);
  }
  void send_for(double seconds) {
    const std::uint64_t until = monotonic_us() + static_cast<std::uint64_t>(seconds * 1e6);
    while (monotonic_us() < until) {
      send_one();
      std::this_thread::sleep_for(std::chrono::milliseconds(33));
    }
  }
  // The true capture time of frame `seq` (1-based).
  [[nodiscard]] std::uint64_t capture_us(std::uint32_t seq) const {
    return capture_us_.at(seq - 1);
  }

 private:
  hw::SkeletonUdpSender tx_;
  std::uint32_t seq_ = 0;
  std::vector<std::uint64_t> capture_us_;
};

dds_input::DdsSkeletonInputConfig input_config(std::uint16_t forward_port,
                                               bool correct_clocks = true) {
  dds_input::DdsSkeletonInputConfig c;
  c.domain_id = test_domain();
  c.sensors = {1};
  c.forward_port = forward_port;
  c.correct_clocks = correct_clocks;
  return c;
}

// A sensor_node on a free port fed by a Feeder, and the host's input forwarding its frames to
// `forward_port` (a tracker's or a bare receiver's), health changes logged.
struct Rig {
  explicit Rig(std::uint16_t forward_port, bool correct_clocks = true, double offset_ms = 0,
               double drift_ppm = 0)
      : input(input_config(forward_port, correct_clocks), log.observer()),
        node_port(free_port()),
        node(1, node_port, offset_ms, drift_ppm),
        feed(node_port) {
    input.start();
  }
  HealthLog log;
  dds_input::DdsSkeletonInput input;
  std::uint16_t node_port;
  Node node;
  Feeder feed;
};

}  // namespace

TEST_GROUP(DdsSkeletonInput){};

// A writer of this process answers no clock requests: these two run with the correction off.
TEST(DdsSkeletonInput, a_published_frame_reaches_the_tracker_port_with_its_bodies_and_stamp) {
  hw::SkeletonUdpReceiver tracker_port;
  CHECK(tracker_port.open("127.0.0.1", 0) == hw::StreamStatus::kOk);
  dds_input::DdsSkeletonInput input(input_config(tracker_port.local_port(), false));
  input.start();

  const dds::Participant node(test_domain());
  const dds_entity_t topic = dds::create_skeleton_topic(node.handle(), 1);
  const dds_entity_t writer = dds::create_skeleton_writer(node.handle(), topic, dds::SkeletonQos{});
  const hw::SkeletonFrame sent =
      test::frame_of(test::clip("Boxing_Toes.bvh")->frames[15], {0, 0, 2}, 12.5, 7);
  hybridcell_msgs_msg_dds__Body_ bodies[hw::kMaxBodiesPerFrame];
  char frame_id[16];
  dds::SkeletonSample sample{};
  dds::to_sample(sent, 123'456'789, bodies, frame_id, &sample);
  STRCMP_EQUAL("kinect1", sample.header.frame_id);

  hw::SkeletonFrame got;
  // Best-effort: discovery takes a moment, so write until one arrives.
  CHECK(wait_for(
      [&] {
        (void)dds_write(writer, &sample);
        return tracker_port.poll(&got) == hw::StreamStatus::kOk;
      },
      10.0));
  CHECK_EQUAL(1, got.sensor_id);
  CHECK_EQUAL(7u, got.frame_seq);
  CHECK_EQUAL(123'456'789ULL, got.capture_time_us);
  CHECK_EQUAL(1, got.body_count);
  CHECK_EQUAL(sent.bodies[0].body_id, got.bodies[0].body_id);
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    for (std::size_t a = 0; a < 3; ++a) {
      DOUBLES_EQUAL(sent.bodies[0].joints[j].position_m[a], got.bodies[0].joints[j].position_m[a],
                    1e-9);
    }
    CHECK(sent.bodies[0].joints[j].state == got.bodies[0].joints[j].state);
  }
  CHECK(input.status()[0].health == SensorHealth::kAlive);
}

TEST(DdsSkeletonInput,
     a_sample_naming_another_sensor_a_bad_joint_state_or_a_nan_is_refused_and_not_forwarded) {
  hw::SkeletonUdpReceiver tracker_port;
  CHECK(tracker_port.open("127.0.0.1", 0) == hw::StreamStatus::kOk);
  dds_input::DdsSkeletonInput input(input_config(tracker_port.local_port(), false));
  input.start();
  const dds::Participant node(test_domain());
  const dds_entity_t writer = dds::create_skeleton_writer(
      node.handle(), dds::create_skeleton_topic(node.handle(), 1), dds::SkeletonQos{});
  hybridcell_msgs_msg_dds__Body_ bodies[hw::kMaxBodiesPerFrame];
  char frame_id[16];
  hw::SkeletonFrame wrong =
      test::frame_of(test::clip("Boxing_Toes.bvh")->frames[15], {0, 0, 2}, 1.0, 1);
  wrong.sensor_id = 2;  // on sensor 1's topic
  dds::SkeletonSample a{};
  dds::to_sample(wrong, 1, bodies, frame_id, &a);
  CHECK(wait_for(
      [&] {
        (void)dds_write(writer, &a);
        return input.status()[0].refused >= 2;
      },
      10.0));
  hybridcell_msgs_msg_dds__Body_ bad_bodies[hw::kMaxBodiesPerFrame];
  dds::SkeletonSample b{};
  dds::to_sample(test::frame_of(test::clip("Boxing_Toes.bvh")->frames[15], {0, 0, 2}, 1.0, 2), 1,
                 bad_bodies, frame_id, &b);
  bad_bodies[0].state[3] = 7;
  const std::uint64_t before = input.status()[0].refused;
  CHECK(wait_for(
      [&] {
        (void)dds_write(writer, &b);
        return input.status()[0].refused >= before + 2;
      },
      10.0));
  bad_bodies[0].state[3] = 2;
  bad_bodies[0].position[5].y = std::nan("");  // JSON could not even carry it to the tracker
  const std::uint64_t before_nan = input.status()[0].refused;
  CHECK(wait_for(
      [&] {
        (void)dds_write(writer, &b);
        return input.status()[0].refused >= before_nan + 2;
      },
      10.0));
  hw::SkeletonFrame got;
  CHECK(tracker_port.poll(&got) == hw::StreamStatus::kWouldBlock);
  CHECK_EQUAL(0u, input.status()[0].frames);
}

// The bound the docs state: deadline_s (lease for liveliness) + poll_period_s; the slack covers
// a loaded CI machine's scheduling and is still far below "never".
constexpr double kSlackS = 0.4;

TEST(DdsSkeletonInput,
     a_killed_sensor_node_is_reported_within_the_deadline_and_its_person_goes_lost) {
  tracking::LiveTrackerConfig tc;
  tc.listen_port = 0;
  std::mutex m;
  protocol::HumanSpheres latest;
  tracking::LiveTracker tracker(test::identity_calibration(), tc,
                                [&](const protocol::HumanSpheres& s, std::uint64_t) {
                                  std::lock_guard<std::mutex> lock(m);
                                  latest = s;
                                });
  tracker.start();
  Rig rig(tracker.local_port());
  const auto state = [&] {
    std::lock_guard<std::mutex> lock(m);
    return latest.human_count > 0 ? latest.humans[0].state : protocol::TrackingState::kLost;
  };
  CHECK(wait_for(
      [&] {
        rig.feed.send_for(0.1);
        return state() == protocol::TrackingState::kTracked;
      },
      15.0));
  CHECK(rig.input.status()[0].health == SensorHealth::kAlive);

  const std::uint64_t killed_us = monotonic_us();
  rig.node.signal(SIGKILL);
  rig.node.reap();
  const dds_input::DdsSkeletonInputConfig c = input_config(0);
  CHECK(
      wait_for([&] { return rig.log.first(SensorHealth::kDeadlineMissed, killed_us) != 0; }, 5.0));
  const double deadline_after_s =
      static_cast<double>(rig.log.first(SensorHealth::kDeadlineMissed, killed_us) - killed_us) *
      1e-6;
  CHECK(
      wait_for([&] { return rig.log.first(SensorHealth::kLivelinessLost, killed_us) != 0; }, 5.0));
  const double lost_after_s =
      static_cast<double>(rig.log.first(SensorHealth::kLivelinessLost, killed_us) - killed_us) *
      1e-6;
  CHECK(wait_for([&] { return state() == protocol::TrackingState::kLost; }, 3.0));
  const double spheres_lost_s = static_cast<double>(monotonic_us() - killed_us) * 1e-6;
  std::printf(
      "\n  [killed node: deadline missed after %.3f s (bound %.3f), liveliness lost after %.3f s "
      "(bound %.3f), spheres lost after %.3f s]\n",
      deadline_after_s, c.qos.deadline_s + c.poll_period_s, lost_after_s,
      c.qos.liveliness_lease_s + c.poll_period_s, spheres_lost_s);
  CHECK(deadline_after_s <= c.qos.deadline_s + c.poll_period_s + kSlackS);
  CHECK(lost_after_s <= c.qos.liveliness_lease_s + c.poll_period_s + kSlackS);
}

TEST(DdsSkeletonInput,
     a_frozen_sensor_node_misses_its_deadline_then_loses_liveliness_and_recovers_when_resumed) {
  hw::SkeletonUdpReceiver tracker_port;
  CHECK(tracker_port.open("127.0.0.1", 0) == hw::StreamStatus::kOk);
  Rig rig(tracker_port.local_port());
  CHECK(wait_for(
      [&] {
        rig.feed.send_for(0.1);
        return rig.input.status()[0].health == SensorHealth::kAlive;
      },
      15.0));

  const std::uint64_t frozen_us = monotonic_us();
  rig.node.signal(SIGSTOP);
  rig.feed.send_for(1.2);  // the stream goes on; the stopped node forwards none of it
  const dds_input::DdsSkeletonInputConfig c = input_config(0);
  const std::uint64_t missed = rig.log.first(SensorHealth::kDeadlineMissed, frozen_us);
  const std::uint64_t lost = rig.log.first(SensorHealth::kLivelinessLost, frozen_us);
  CHECK(missed != 0);
  CHECK(lost != 0);
  std::printf("\n  [frozen node: deadline missed after %.3f s, liveliness lost after %.3f s]\n",
              static_cast<double>(missed - frozen_us) * 1e-6,
              static_cast<double>(lost - frozen_us) * 1e-6);
  CHECK(static_cast<double>(missed - frozen_us) * 1e-6 <=
        c.qos.deadline_s + c.poll_period_s + kSlackS);
  CHECK(static_cast<double>(lost - frozen_us) * 1e-6 <=
        c.qos.liveliness_lease_s + c.poll_period_s + kSlackS);

  const std::uint64_t resumed_us = monotonic_us();
  rig.node.signal(SIGCONT);
  CHECK(wait_for(
      [&] {
        rig.feed.send_for(0.1);
        return rig.log.first(SensorHealth::kAlive, resumed_us) != 0;
      },
      10.0));
}

// Receives frames at the tracker port for `seconds` while feeding the node; returns the largest
// |forwarded capture time - true capture time| in µs over the frames after the first second, and
// into `latency_us` each such frame's path latency (feeder send -> tracker port: UDP into the
// node, the DDS hop, the forward datagram; capture time = send time here).
double worst_time_error_us(Feeder& feed, hw::SkeletonUdpReceiver& tracker_port, double seconds,
                           std::size_t* n, std::vector<double>* latency_us) {
  double worst = 0;
  *n = 0;
  const std::uint64_t skip_until = monotonic_us() + 1'000'000;
  const std::uint64_t until = monotonic_us() + static_cast<std::uint64_t>(seconds * 1e6);
  while (monotonic_us() < until) {
    feed.send_one();
    const std::uint64_t next = monotonic_us() + 33'000;  // 30 Hz; receive meanwhile
    hw::SkeletonFrame got;
    while (monotonic_us() < next) {
      if (tracker_port.poll(&got) != hw::StreamStatus::kOk) {
        std::this_thread::sleep_for(std::chrono::microseconds(100));
        continue;
      }
      if (monotonic_us() < skip_until) continue;
      latency_us->push_back(static_cast<double>(monotonic_us()) -
                            static_cast<double>(feed.capture_us(got.frame_seq)));
      const double e = std::fabs(static_cast<double>(got.capture_time_us) -
                                 static_cast<double>(feed.capture_us(got.frame_seq)));
      worst = std::max(worst, e);
      ++*n;
    }
  }
  return worst;
}

TEST(DdsSkeletonInput,
     a_node_200_ms_ahead_and_drifting_100_ppm_has_its_frames_corrected_to_within_2_ms) {
  hw::SkeletonUdpReceiver tracker_port;
  CHECK(tracker_port.open("127.0.0.1", 0) == hw::StreamStatus::kOk);
  Rig rig(tracker_port.local_port(), true, 200.0, 100.0);
  CHECK(wait_for(
      [&] {
        rig.feed.send_for(0.1);
        return rig.input.status()[0].frames > 0;
      },
      15.0));
  std::size_t n = 0;
  std::vector<double> latency;
  const double worst_us = worst_time_error_us(rig.feed, tracker_port, 3.0, &n, &latency);
  const dds_input::DdsSensorStatus st = rig.input.status()[0];
  std::sort(latency.begin(), latency.end());
  if (!latency.empty()) {
    std::printf(
        "\n  [path latency feeder -> node -> DDS -> input -> tracker port: median %.3f ms, p99 "
        "%.3f ms, n %zu]",
        latency[latency.size() / 2] * 1e-3, latency[latency.size() * 99 / 100] * 1e-3,
        latency.size());
  }
  std::printf(
      "\n  [offset 200 ms, drift 100 ppm: estimate %.3f ms, %.1f ppm over %zu exchanges (min delay "
      "%.3f ms); "
      "worst corrected capture-time error %.3f ms over %zu frames; clock_refused %llu]\n",
      st.clock.offset_us * 1e-3, st.clock.drift_ppm, st.clock.exchanges, st.clock.delay_us * 1e-3,
      worst_us * 1e-3, n, static_cast<unsigned long long>(st.clock_refused));
  CHECK(n > 30);
  CHECK(worst_us < 2000.0);
  DOUBLES_EQUAL(200.0, st.clock.offset_us * 1e-3, 2.0);
}

TEST(DdsSkeletonInput, without_the_correction_the_same_node_s_frames_arrive_200_ms_in_the_future) {
  hw::SkeletonUdpReceiver tracker_port;
  CHECK(tracker_port.open("127.0.0.1", 0) == hw::StreamStatus::kOk);
  Rig rig(tracker_port.local_port(), false, 200.0, 0.0);
  hw::SkeletonFrame got;
  CHECK(wait_for(
      [&] {
        rig.feed.send_for(0.05);
        return tracker_port.poll(&got) == hw::StreamStatus::kOk;
      },
      15.0));
  DOUBLES_EQUAL(200'000.0,
                static_cast<double>(got.capture_time_us) -
                    static_cast<double>(rig.feed.capture_us(got.frame_seq)),
                1000.0);
}

TEST_GROUP(ClockEstimator){};

TEST(ClockEstimator,
     an_offset_and_drift_are_recovered_from_exchanges_with_asymmetric_jittered_delays) {
  const unsigned seed = 2025;
  std::printf("\n  [seed %u]\n", seed);
  std::mt19937 rng(seed);
  // µs per leg, each leg drawn on its own (asymmetric); loopback DDS measured ~0.45 ms round trip.
  std::uniform_real_distribution<double> leg(100, 1500);
  dds_input::ClockEstimator est;
  const double offset0 = 200'000, drift_ppm = 50;
  const auto node_at = [&](double host_us) {
    return host_us + offset0 + drift_ppm * 1e-6 * host_us;
  };
  double t = 1e6;
  for (int k = 0; k < 40; ++k, t += 200'000) {
    const double t1 = t, t2h = t1 + leg(rng), t3h = t2h + 50, t4 = t3h + leg(rng);
    CHECK(est.add(static_cast<std::uint64_t>(t1), static_cast<std::uint64_t>(node_at(t2h)),
                  static_cast<std::uint64_t>(node_at(t3h)), static_cast<std::uint64_t>(t4)));
  }
  const dds_input::ClockEstimate e = est.estimate(static_cast<std::uint64_t>(t));
  CHECK(e.valid);
  const double truth_at_ref = offset0 + drift_ppm * 1e-6 * static_cast<double>(e.ref_us);
  std::printf("  [offset error %.1f us, drift %.1f ppm (true %.0f) over %zu kept exchanges]\n",
              e.offset_us - truth_at_ref, e.drift_ppm, drift_ppm, e.exchanges);
  DOUBLES_EQUAL(truth_at_ref, e.offset_us, 500.0);  // below half the kept exchanges' delay
  // A 3 s window fixes the drift only coarsely; what matters is the correction below, which
  // the drift moves by drift x (t - ref) <= 100 ppm x 0.2 s = 20 µs between exchanges.
  DOUBLES_EQUAL(drift_ppm, e.drift_ppm, 150.0);
  std::uint64_t host = 0;
  const double capture = t - 30'000;
  CHECK(est.to_host(static_cast<std::uint64_t>(node_at(capture)), static_cast<std::uint64_t>(t),
                    &host) == dds_input::ClockVerdict::kOk);
  DOUBLES_EQUAL(capture, static_cast<double>(host), 500.0);
}

TEST(ClockEstimator, a_stamp_whose_corrected_time_is_implausible_or_unestimated_is_refused) {
  dds_input::ClockEstimator est;
  std::uint64_t host = 0;
  CHECK(est.to_host(5'000'000, 5'000'000, &host) == dds_input::ClockVerdict::kNoEstimate);
  // Node 1 s ahead; exchange at host 10 s with 1 ms legs.
  CHECK(est.add(10'000'000, 11'001'000, 11'001'050, 10'002'050));
  CHECK(est.to_host(11'000'000, 10'010'000, &host) == dds_input::ClockVerdict::kOk);
  CHECK(est.to_host(11'200'000, 10'010'000, &host) == dds_input::ClockVerdict::kFromFuture);
  CHECK(est.to_host(8'000'000, 10'010'000, &host) == dds_input::ClockVerdict::kTooOld);
  CHECK(est.to_host(11'000'000, 20'000'000, &host) ==
        dds_input::ClockVerdict::kNoEstimate);  // stale
}

TEST(ClockEstimator, an_exchange_with_a_negative_or_too_long_round_trip_is_ignored) {
  dds_input::ClockEstimator est;
  CHECK_FALSE(est.add(10'000'000, 10'000'000, 10'200'000,
                      10'100'000));  // node took longer than the round trip
  CHECK_FALSE(est.add(10'000'000, 10'000'000, 10'000'100, 10'060'000));  // 60 ms > max_delay_s
  CHECK_FALSE(est.estimate(10'060'000).valid);
}
