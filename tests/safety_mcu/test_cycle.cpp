// The process's cycle over real loopback UDP with the protocol library, and the proof that
// 10,000 cycles allocate nothing after start; the ring the cycle logs through (log_ring.hpp)
// neither allocates nor waits for a writer that is stuck.
#include <fcntl.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "alloc_counter.hpp"
#include "hybridcell/protocol/clock.hpp"
#include "hybridcell/protocol/frame.hpp"
#include "hybridcell/protocol/udp.hpp"
#include "log_ring.hpp"
#include "safety_cycle.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>
#include <CppUTest/TestMemoryAllocator.h>

#include "counting_test_allocator.hpp"

using namespace hybridcell;
using namespace hybridcell::safety;
using hybridcell::protocol::monotonic_us;

// The allocation proofs count twice: what goes through CppUTest's allocators
// (test::CountingTestAllocator) and every C-level allocation of every thread
// (test::CountAllocations), so that allocations bypassing CppUTest's new/delete overloads (libc,
// libsodium, libstdc++ internals) are seen too (tests/common/alloc_counter.hpp).
namespace {

protocol::Key test_key() {
  protocol::Key k;
  k.present = true;
  for (std::size_t i = 0; i < k.bytes.size(); ++i)
    k.bytes[i] = static_cast<std::uint8_t>(i * 7 + 1);
  return k;
}

// The planner_host side of the wire, sending what tracking would send.
struct HostPeer {
  protocol::UdpEndpoint udp;
  protocol::Key key = test_key();
  std::uint32_t seq = 0;
  std::uint64_t echo = 77;  // safety_mcu's connection id, as the host learns it
  std::vector<std::vector<std::uint8_t>>* recording = nullptr;  // every frame sent, when set
  std::array<std::uint8_t, protocol::kMaxFrameSize> buf{};
  protocol::Frame rx;

  void send(const protocol::Payload& p, std::uint64_t now) {
    protocol::FrameHeader h;
    h.source_id = 1;
    h.destination_id = 2;
    h.connection_id = 0xC0FFEE;
    h.echo_connection_id = echo;
    h.sequence = ++seq;
    h.timestamp_us = now;
    std::size_t n = 0;
    CHECK(protocol::encode(h, p, key, buf, &n) == protocol::DecodeStatus::kOk);
    CHECK(udp.send(std::span<const std::uint8_t>(buf.data(), n)) == protocol::UdpStatus::kOk);
    if (recording != nullptr) recording->emplace_back(buf.begin(), buf.begin() + static_cast<long>(n));
  }
  // Drains what safety_mcu sent; returns the newest SafetyStatus seen (mode kFault if none).
  protocol::SafetyStatus last_status() {
    protocol::SafetyStatus out;
    out.mode = protocol::SafetyMode::kFault;
    std::size_t n = 0;
    while (udp.receive(buf, &n) == protocol::UdpStatus::kOk) {
      if (protocol::decode(std::span<const std::uint8_t>(buf.data(), n), key, &rx) !=
          protocol::DecodeStatus::kOk) {
        continue;
      }
      if (const auto* s = std::get_if<protocol::SafetyStatus>(&rx.payload)) out = *s;
    }
    return out;
  }
};

struct Rig {
  RobotModel model = testing::load_shipped_robot();
  testing::FakeRobotLink link;
  protocol::UdpEndpoint mcu;
  HostPeer host;
  app::SafetyCycle* cycle = nullptr;
  protocol::HumanSpheres spheres;
  bool speed_scaling = false;  // mode = scaling for the next restart()

  Rig() {
    protocol::UdpConfig a;
    a.bind_port = 0;
    a.peer_port = 9;  // replaced below once the host's port is known
    CHECK(host.udp.open(a) == protocol::UdpStatus::kOk);
    protocol::UdpConfig m;
    m.peer_port = host.udp.local_port();
    CHECK(mcu.open(m) == protocol::UdpStatus::kOk);
    host.udp.close();
    a.bind_port = m.peer_port;
    a.peer_port = mcu.local_port();
    CHECK(host.udp.open(a) == protocol::UdpStatus::kOk);
    CHECK(link.configure() == hw::LinkStatus::kOk);
    CHECK(link.activate() == hw::LinkStatus::kOk);
    link.robot = testing::state_at(model, JointVector{});
    restart(77);
  }
  // A new safety_mcu process on the same sockets: a fresh cycle with connection id `id`.
  void restart(std::uint64_t id) {
    delete cycle;
    app::CycleIoConfig io;
    io.key = test_key();
    io.connection_id = id;
    MonitorConfig mc;
    mc.hold_time_us = 100'000;
    // These tests are about the cycle's I/O and run on the real clock of a shared machine; the
    // timing rules (overruns counted by length, the write-gap budget) are tested with injected
    // time in safety_monitor_test, so here they are switched off.
    mc.cycle_period_us = 0;
    mc.max_write_gap_us = 60'000'000;
    mc.speed_scaling = speed_scaling;
    cycle = new app::SafetyCycle(model, mc, io, &link, &mcu);
  }
  ~Rig() { delete cycle; }

  // 30 HumanSpheres frames sent over the last second (at 30 Hz) and left in the socket, as a
  // host sends them while safety_mcu still waits for its robot link.
  void queue_a_second_of_old_frames() {
    const std::uint64_t sent = monotonic_us() - 1'000'000;
    for (int i = 0; i < 30; ++i) {
      host.send(protocol::Payload{testing::human_at(3.0, 0, sent + i * 33'000)}, sent + i * 33'000);
    }
  }

  const CycleResult& cycle_with_human(double x) {
    const std::uint64_t now = monotonic_us();
    spheres = testing::human_at(x, 0, now);
    host.send(protocol::Payload{spheres}, now);
    return cycle->run(monotonic_us(), false, false);
  }
};

}  // namespace

TEST_GROUP(SafetyCycle){};

TEST(SafetyCycle, RunsWithAFarHumanAndStopsForANearOneOverLoopback) {
  Rig rig;
  const CycleResult* r = nullptr;
  for (int i = 0; i < 60; ++i) {
    r = &rig.cycle_with_human(3.0);
    timespec ts{0, 2'000'000};
    nanosleep(&ts, nullptr);
  }
  CHECK(r->mode == protocol::SafetyMode::kRun);
  CHECK_FALSE(rig.link.last_command.safety_stop_2);
  CHECK(rig.host.last_status().mode == protocol::SafetyMode::kRun);
  r = &rig.cycle_with_human(1.2);
  CHECK(r->mode == protocol::SafetyMode::kStop);
  CHECK_TRUE(rig.link.last_command.safety_stop_2);
  const protocol::SafetyStatus st = rig.host.last_status();
  CHECK(st.mode == protocol::SafetyMode::kStop);
  CHECK(st.reasons & protocol::kReasonSeparation);
  CHECK_TRUE(st.min_separation_m < st.required_separation_m);
}

TEST(SafetyCycle, CountsACorruptDatagramAndFaultsOnTheSecond) {
  Rig rig;
  for (int i = 0; i < 5; ++i) rig.cycle_with_human(3.0);
  const std::array<std::uint8_t, 40> junk{0x48, 0x43, 1, 2};
  CHECK(rig.host.udp.send(junk) == protocol::UdpStatus::kOk);
  CHECK(rig.cycle_with_human(3.0).mode != protocol::SafetyMode::kFault);
  LONGS_EQUAL(1, rig.cycle->io_counters().rejected);
  CHECK(rig.host.udp.send(junk) == protocol::UdpStatus::kOk);
  const CycleResult& r = rig.cycle_with_human(3.0);
  CHECK(r.mode == protocol::SafetyMode::kFault);
  CHECK_TRUE(rig.link.last_command.safety_stop_1);
}

TEST(SafetyCycle, DropsRepeatedReplayedAndForgedFramesWithoutFaulting) {
  Rig rig;
  for (int i = 0; i < 5; ++i) rig.cycle_with_human(3.0);  // sequences 1..5 accepted
  std::array<std::uint8_t, protocol::kMaxFrameSize> buf{};
  for (const std::uint32_t seq : {5u, 3u, 6u}) {  // a duplicate, a replay, a forgery
    protocol::FrameHeader h;
    h.source_id = 1;
    h.destination_id = 2;
    h.connection_id = 0xC0FFEE;
    h.echo_connection_id = 77;
    h.sequence = seq;
    h.timestamp_us = monotonic_us();
    std::size_t n = 0;
    CHECK(protocol::encode(h, protocol::Payload{testing::human_at(0.5, 0, monotonic_us())},
                           rig.host.key, buf, &n) == protocol::DecodeStatus::kOk);
    if (seq == 6) buf[n - 1] ^= 1;  // in the tag: the CRC still holds, the HMAC does not
    CHECK(rig.host.udp.send(std::span<const std::uint8_t>(buf.data(), n)) ==
          protocol::UdpStatus::kOk);
  }
  CHECK(rig.cycle->run(monotonic_us(), false, false).mode != protocol::SafetyMode::kFault);
  LONGS_EQUAL(0, rig.cycle->io_counters().rejected);
  LONGS_EQUAL(3, rig.cycle->io_counters().ignored);
  LONGS_EQUAL(5, rig.cycle->io_counters().accepted_spheres);  // none of the three was taken
}

// Issue 18, defect 4. The monotonic clock starts again at every boot, so a stream recorded in
// an earlier boot is "fresh" again once the new boot's clock reaches its stamps.
TEST(SafetyCycle, AStreamRecordedBeforeARestartReplayedAfterItNeverChangesTheMode) {
  Rig rig;
  std::vector<std::vector<std::uint8_t>> recorded;
  rig.host.recording = &recorded;
  const std::uint64_t t0 = monotonic_us();
  for (int i = 0; i < 60; ++i) {
    const std::uint64_t t = t0 + static_cast<std::uint64_t>(i) * 4000;
    rig.host.send(protocol::Payload{testing::human_at(3.0, 0, t)}, t);
    rig.cycle->run(t, false, false);
  }
  CHECK(rig.cycle->run(t0 + 240'000, false, false).mode == protocol::SafetyMode::kRun);
  rig.host.recording = nullptr;
  rig.restart(78);  // a new boot: a new session id
  std::uint32_t changes = 0;
  for (std::size_t i = 0; i < recorded.size(); ++i) {
    CHECK(rig.host.udp.send(recorded[i]) == protocol::UdpStatus::kOk);
    const std::uint64_t t = t0 + static_cast<std::uint64_t>(i) * 4000;  // clocks line up
    const CycleResult& r = rig.cycle->run(t, false, false);
    if (r.mode != protocol::SafetyMode::kStop || !(r.reasons & protocol::kReasonNoHumanData)) {
      ++changes;
    }
  }
  LONGS_EQUAL(0, changes);
  LONGS_EQUAL(0, rig.cycle->io_counters().accepted_spheres);
  LONGS_EQUAL(0, rig.cycle->io_counters().rejected);  // refused, never held against the host
  LONGS_EQUAL(recorded.size(), rig.cycle->checker().counters().by_verdict[static_cast<std::size_t>(
                                   protocol::Verdict::kWrongSession)]);
}

TEST(SafetyCycle, TheStatusFramesAnnounceTheSessionAndEchoTheHosts) {
  Rig rig;
  rig.cycle_with_human(3.0);
  std::size_t n = 0;
  bool seen = false;
  while (rig.host.udp.receive(rig.host.buf, &n) == protocol::UdpStatus::kOk) {
    CHECK(protocol::decode(std::span<const std::uint8_t>(rig.host.buf.data(), n), rig.host.key,
                           &rig.host.rx) == protocol::DecodeStatus::kOk);
    LONGS_EQUAL(77, rig.host.rx.header.connection_id);
    CHECK(rig.host.rx.header.echo_connection_id == 0xC0FFEE);
    seen = true;
  }
  CHECK_TRUE(seen);
}

TEST(SafetyCycle, AcceptsAFrameThatArrivesWhileTheLinkReadIsSlow) {
  // The host stamps a frame while safety_mcu waits 20 ms on the bus (a slow answer or a
  // pre-emption): judged against the cycle's own time sample it would be "from the future".
  Rig rig;
  for (int i = 0; i < 5; ++i) rig.cycle_with_human(3.0);
  const std::uint64_t now = monotonic_us();
  rig.link.during_read = [&rig, now] {
    rig.host.send(protocol::Payload{testing::human_at(3.0, 0, now + 20'000)}, now + 20'000);
  };
  const std::uint32_t accepted = rig.cycle->io_counters().accepted_spheres;
  CHECK(rig.cycle->run(now, false, false).mode != protocol::SafetyMode::kFault);
  rig.link.during_read = nullptr;
  CHECK(rig.cycle->run(now + 20'500, false, false).mode != protocol::SafetyMode::kFault);
  LONGS_EQUAL(0, rig.cycle->io_counters().rejected);
  LONGS_EQUAL(accepted + 1, rig.cycle->io_counters().accepted_spheres);
}

TEST(SafetyCycle, DiscardsFramesQueuedBeforeTheLoopStartedInsteadOfFaultingOnThem) {
  // The host sent for a second while safety_mcu waited for its robot link: by the first cycle
  // every one of those frames is "too old", and judging them would latch FAULT at start-up.
  Rig rig;
  rig.queue_a_second_of_old_frames();
  LONGS_EQUAL(30, rig.cycle->discard_queued(4096));
  LONGS_EQUAL(30, rig.cycle->io_counters().discarded_at_start);
  for (int i = 0; i < 3; ++i) {
    CHECK(rig.cycle_with_human(3.0).mode != protocol::SafetyMode::kFault);
  }
  LONGS_EQUAL(0, rig.cycle->io_counters().rejected);
  LONGS_EQUAL(3, rig.cycle->io_counters().accepted_spheres);
}

TEST(SafetyCycle, FaultsOnStaleFramesThatWereNotDiscardedAtStart) {
  // The same queue judged by the first cycle: what discard_queued prevents.
  Rig rig;
  rig.queue_a_second_of_old_frames();
  CHECK(rig.cycle->run(monotonic_us(), false, false).mode == protocol::SafetyMode::kFault);
}

TEST(SafetyCycle, FaultsWhenTheRobotLinkTimesOut) {
  Rig rig;
  rig.cycle_with_human(3.0);
  rig.link.fail_reads_with = hw::LinkStatus::kTimeout;
  CHECK(rig.cycle_with_human(3.0).mode == protocol::SafetyMode::kFault);
  CHECK(rig.cycle->io_counters().last_link_error == hw::LinkStatus::kTimeout);
}

TEST(SafetyCycle, AllocatesNothingIn10000CyclesAfterStart) {
  Rig rig;
  // Warm-up: first frames, first connection, lazily initialised library state.
  for (int i = 0; i < 50; ++i) rig.cycle_with_human(2.0);
  protocol::RobotPlan plan;
  plan.joint_count = 6;
  plan.waypoint_count = 2;
  plan.waypoints[1].t_offset_us = 1'000'000;

  test::CountingTestAllocator news(getCurrentNewAllocator());
  test::CountingTestAllocator arrays(getCurrentNewArrayAllocator());
  test::CountingTestAllocator mallocs(getCurrentMallocAllocator());
  setCurrentNewAllocator(&news);
  setCurrentNewArrayAllocator(&arrays);
  setCurrentMallocAllocator(&mallocs);
  test::CountAllocations c_allocs(test::CountedThreads::kAll);
  int stops = 0;
  for (int i = 0; i < 10'000; ++i) {
    // Walk the human in and out so both decisions and the plan path are exercised.
    const double x = (i / 500) % 2 == 0 ? 3.0 : 1.3;
    if (i % 100 == 0) {
      plan.start_time_us = monotonic_us();
      rig.host.send(protocol::Payload{plan}, monotonic_us());
    }
    if (rig.cycle_with_human(x).mode == protocol::SafetyMode::kStop) ++stops;
    if (i % 64 == 0) (void)rig.host.last_status();
  }
  c_allocs.stop();
  setCurrentNewAllocatorToDefault();
  setCurrentNewArrayAllocatorToDefault();
  setCurrentMallocAllocatorToDefault();
  LONGS_EQUAL(0, news.count);
  LONGS_EQUAL(0, arrays.count);
  LONGS_EQUAL(0, mallocs.count);
  LONGS_EQUAL(0, c_allocs.count());
  CHECK_TRUE(stops > 1000);
  CHECK_TRUE(rig.cycle->io_counters().accepted_plans >= 100);
  CHECK_TRUE(rig.cycle->monitor().counters().cycles >= 10'000);
}

TEST(SafetyCycle, AllocatesNothingIn10000CyclesAfterStartInScalingMode) {
  Rig rig;
  rig.speed_scaling = true;
  rig.restart(78);
  rig.host.echo = 78;
  for (int i = 0; i < 50; ++i) rig.cycle_with_human(2.0);
  // A plan that starts to turn A1 from the robot's posture: the scaled roll-outs extend it.
  protocol::RobotPlan plan;
  plan.joint_count = 6;
  plan.waypoint_count = 2;
  plan.waypoints[1].t_offset_us = 1'000'000;
  plan.waypoints[1].q[0] = 1.5F;

  test::CountingTestAllocator news(getCurrentNewAllocator());
  test::CountingTestAllocator arrays(getCurrentNewArrayAllocator());
  test::CountingTestAllocator mallocs(getCurrentMallocAllocator());
  setCurrentNewAllocator(&news);
  setCurrentNewArrayAllocator(&arrays);
  setCurrentMallocAllocator(&mallocs);
  test::CountAllocations c_allocs(test::CountedThreads::kAll);
  int stops = 0, slows = 0;  // slows: cycles in which the speed-scaling search ran
  for (int i = 0; i < 10'000; ++i) {
    // The human steps in and out of the band where the robot is slowed (cycles run back to
    // back here, so each step is a jump: judged implausible once, then the hold time).
    const double x = 1.9 + 0.01 * static_cast<double>((i / 200) % 12);
    if (i % 50 == 0) {
      plan.start_time_us = monotonic_us();
      rig.host.send(protocol::Payload{plan}, monotonic_us());
    }
    const CycleResult& r = rig.cycle_with_human(x);
    if (r.mode == protocol::SafetyMode::kStop) ++stops;
    if (r.scaling.probes > 0) ++slows;  // the search ran
    if (i % 64 == 0) (void)rig.host.last_status();
  }
  c_allocs.stop();
  setCurrentNewAllocatorToDefault();
  setCurrentNewArrayAllocatorToDefault();
  setCurrentMallocAllocatorToDefault();
  LONGS_EQUAL(0, news.count);
  LONGS_EQUAL(0, arrays.count);
  LONGS_EQUAL(0, mallocs.count);
  LONGS_EQUAL(0, c_allocs.count());
  CHECK_TRUE(stops > 100);
  CHECK_TRUE(slows > 1000);
}

// The monitor alone in scaling mode with injected time: an arm turning A1 along a plan the
// host re-anchors every 48 ms, obeying the override with a 30 ms reaction and a 0.25 s ramp,
// and a person walking up to 1.2 m and back: the search bisects in many cycles.
TEST(SafetyCycle, TheSpeedScalingMonitorAllocatesNothingWhileItSlowsAnArm) {
  const RobotModel model = testing::load_shipped_robot();
  MonitorConfig config;
  config.speed_scaling = true;
  SafetyMonitor monitor(model, config);
  RobotState s = testing::state_at(model, JointVector{-2.0, -1.2, 1.4, 0, 0.6, 0});
  const double v = 0.6 * model.joints[0].max_speed_rad_s;
  protocol::RobotPlan plan;
  plan.joint_count = 6;
  plan.waypoint_count = 41;
  std::uint64_t now = 10'000'000;
  double rate = 0, target = 0, dir = 1;
  std::uint16_t heartbeat = 0;
  std::uint64_t changed_at = 0;
  const auto cycle = [&](int i) -> const CycleResult& {
    now += 4000;
    const double t = static_cast<double>(i) * 0.004;
    // The controller: the commanded override in force 30 ms after it changed, ramped at 4 / s.
    if (static_cast<double>(now - changed_at) * 1e-6 > 0.030) {
      rate = target > rate ? std::min(target, rate + 0.016) : std::max(target, rate - 0.016);
    }
    if ((s.q[0] > 2.0 && dir > 0) || (s.q[0] < -2.0 && dir < 0)) dir = -dir;
    s.qd[0] = dir * rate * v;
    s.q[0] += s.qd[0] * 0.004;
    s.command_echo = heartbeat;
    if (i % 12 == 0) {
      plan.start_time_us = now;
      for (std::size_t w = 0; w < 41; ++w) {
        const double tw = 0.05 * static_cast<double>(w);
        plan.waypoints[w].t_offset_us = static_cast<std::uint32_t>(std::llround(tw * 1e6));
        for (std::size_t j = 0; j < 6; ++j) {
          plan.waypoints[w].q[j] = static_cast<float>(s.q[j] + (j == 0 ? dir * v * tw : 0.0));
        }
      }
      monitor.accept_plan(plan, now);
    }
    const double y = 1.2 + 1.5 * std::abs(std::fmod(t, 6.0) - 3.0) / 3.0;  // 1 m/s
    monitor.accept_spheres(testing::human_at(0.0, y, now), now);
    CycleInputs in;
    in.now_us = now;
    in.robot_read_ok = true;
    in.robot = &s;
    const CycleResult& r = monitor.step(in);
    heartbeat = r.command.heartbeat;
    const double commanded = r.command.safety_stop_2 ? 0.0 : r.command.override_pct / 100.0;
    if (commanded != target) {
      target = commanded;
      changed_at = now;
    }
    s.stop = r.command.safety_stop_2
                 ? (std::abs(s.qd[0]) > 0.01 ? StopState::kStop2Ramping : StopState::kStop2Holding)
                 : StopState::kNone;
    return r;
  };
  for (int i = 0; i < 200; ++i) (void)cycle(i);  // warm-up
  test::CountingTestAllocator news(getCurrentNewAllocator());
  test::CountingTestAllocator arrays(getCurrentNewArrayAllocator());
  test::CountingTestAllocator mallocs(getCurrentMallocAllocator());
  setCurrentNewAllocator(&news);
  setCurrentNewArrayAllocator(&arrays);
  setCurrentMallocAllocator(&mallocs);
  test::CountAllocations c_allocs(test::CountedThreads::kAll);
  int bisected = 0, slow = 0, faults = 0;
  for (int i = 200; i < 10'200; ++i) {
    const CycleResult& r = cycle(i);
    if (r.scaling.probes > 2) ++bisected;
    if (r.mode == protocol::SafetyMode::kSlow) ++slow;
    if (r.mode == protocol::SafetyMode::kFault) ++faults;
  }
  c_allocs.stop();
  setCurrentNewAllocatorToDefault();
  setCurrentNewArrayAllocatorToDefault();
  setCurrentMallocAllocatorToDefault();
  LONGS_EQUAL(0, news.count);
  LONGS_EQUAL(0, arrays.count);
  LONGS_EQUAL(0, mallocs.count);
  LONGS_EQUAL(0, c_allocs.count());
  std::printf("\n[SafetyCycle] scaling monitor: %d SLOW cycles, %d bisected, of 10000\n", slow,
              bisected);
  LONGS_EQUAL(0, faults);
  CHECK_TRUE(bisected > 100);
  CHECK_TRUE(slow > 1000);
}

TEST(SafetyCycle, CountingAllocatorSeesAnAllocation) {
  // The instrument itself must be able to fail: a deliberate allocation is counted.
  test::CountingTestAllocator news(getCurrentNewAllocator());
  setCurrentNewAllocator(&news);
  test::CountAllocations c_allocs(test::CountedThreads::kAll);
  int* p = new int(3);
  void* q = std::malloc(16);
  c_allocs.stop();
  setCurrentNewAllocatorToDefault();
  delete p;
  std::free(q);
  CHECK_TRUE(news.count == 1);
  CHECK_TRUE(c_allocs.count() >= 1);
}

TEST_GROUP(LogRing){};

TEST(LogRing, LogsALineOfEachFormatWithoutAllocating) {
  safety::app::LogRing ring;
  test::CountingTestAllocator news(getCurrentNewAllocator());
  test::CountingTestAllocator mallocs(getCurrentMallocAllocator());
  setCurrentNewAllocator(&news);
  setCurrentMallocAllocator(&mallocs);
  test::CountAllocations c_allocs(test::CountedThreads::kAll);
  for (int i = 0; i < 100; ++i) {
    ring.printf("safety_mcu: event=mode mode=%s reasons=0x%x gap_m=%.3f cycle=%llu\n", "STOP", 0x41u, 0.25 + i,
                static_cast<unsigned long long>(i));
    ring.printf("safety_mcu: event=report rejected_by=\"%s\"\n", "none");
  }
  c_allocs.stop();
  setCurrentNewAllocatorToDefault();
  setCurrentMallocAllocatorToDefault();
  LONGS_EQUAL(0, news.count);
  LONGS_EQUAL(0, mallocs.count);
  LONGS_EQUAL(0, c_allocs.count());
  LONGS_EQUAL(0, static_cast<long>(ring.dropped()));
}

TEST(LogRing, WritesTheLinesInOrderAndCutsAnOverlongLineToAWholeLine) {
  safety::app::LogRing ring;
  std::FILE* out = std::tmpfile();
  CHECK(out != nullptr);
  ring.printf("first %d\n", 1);
  ring.printf("%s\n", std::string(2000, 'x').c_str());
  ring.printf("third\n");
  LONGS_EQUAL(3, static_cast<long>(ring.drain(out)));
  std::rewind(out);
  char line[1024];
  CHECK(std::fgets(line, sizeof line, out) != nullptr);
  STRCMP_EQUAL("first 1\n", line);
  CHECK(std::fgets(line, sizeof line, out) != nullptr);
  LONGS_EQUAL(safety::app::LogRing::kLineBytes - 1, static_cast<long>(std::strlen(line)));
  CHECK(line[std::strlen(line) - 1] == '\n');
  CHECK(std::fgets(line, sizeof line, out) != nullptr);
  STRCMP_EQUAL("third\n", line);
  std::fclose(out);
}

TEST(LogRing, AWriterStuckInWriteNeverStopsTheCycleAndTheGapIsReportedAfterwards) {
  // The log goes to a pipe nobody reads until the end: the writer thread blocks in write()
  // as it would on a throttled disk, and the producer must keep returning, dropping lines.
  int fds[2];
  CHECK(pipe(fds) == 0);
  std::FILE* out = fdopen(fds[1], "w");
  CHECK(out != nullptr);
  safety::app::LogRing ring;
  long accepted = 0;
  {
    safety::app::LogWriter writer(&ring, out, 1);
    const std::string filler(200, 'y');
    for (int i = 0; i < 20'000; ++i) {
      if (ring.printf("line %d %s\n", i, filler.c_str())) ++accepted;
      if (i % 1000 == 0) {
        const timespec pause{0, 2'000'000};  // the writer runs, fills the pipe and blocks
        nanosleep(&pause, nullptr);
      }
    }
    CHECK(ring.dropped() > 0);
    // Unblock the writer: drain the pipe from here until the writer has stopped.
    const int flags = fcntl(fds[0], F_GETFL);
    fcntl(fds[0], F_SETFL, flags | O_NONBLOCK);
    std::string got;
    std::thread reader([&] {
      char buf[65536];
      for (;;) {
        const ssize_t n = read(fds[0], buf, sizeof buf);
        if (n > 0) got.append(buf, static_cast<std::size_t>(n));
        else if (n == 0) break;
        else {
          const timespec p{0, 1'000'000};
          nanosleep(&p, nullptr);
        }
      }
    });
    writer.stop();
    std::fclose(out);  // EOF for the reader
    reader.join();
    close(fds[0]);
    // Every accepted line arrived, and the drop is named with its count.
    long lines = 0;
    for (char c : got) lines += c == '\n';
    const std::string notice = "safety_mcu: event=log_dropped lines=";
    CHECK_TEXT(got.find(notice) != std::string::npos, got.substr(got.size() > 300 ? got.size() - 300 : 0).c_str());
    long notices = 0;
    for (std::size_t at = got.find(notice); at != std::string::npos; at = got.find(notice, at + 1)) ++notices;
    LONGS_EQUAL(accepted + notices, lines);
    LONGS_EQUAL(20'000, accepted + static_cast<long>(ring.dropped()));
  }
}
