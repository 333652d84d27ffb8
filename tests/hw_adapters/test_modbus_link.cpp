// ModbusLink's own failure modes: server down at start, disconnect mid-run, slow responses,
// Modbus exceptions, several clients, and configuration checks.
#include <arpa/inet.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <thread>

#include "alloc_counter.hpp"
#include "hybridcell/hw/modbus_link.hpp"
#include "sim_harness.hpp"

#include "process_util.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::test;
using hw::LinkStatus;

namespace {

int free_port() { return hybridcell::test::free_loopback_port(SOCK_STREAM); }

bool ok_within(hw::ModbusLink& link, int cycles, std::uint16_t* hb) {
  return cycle_until(
             link, cycles, [&](int) { return run_command(++*hb); },
             [](LinkStatus s, const safety::RobotState&) { return s == LinkStatus::kOk; }) >= 0;
}

// Configures and activates `link` and waits until it has exchanged a good read and write.
void bring_up(hw::ModbusLink& link, std::uint16_t* hb) {
  CHECK(link.configure() == LinkStatus::kOk);
  CHECK(link.activate() == LinkStatus::kOk);
  CHECK_TRUE(ok_within(link, 100, hb));
}

}  // namespace

TEST_GROUP(ModbusLink) {
  hw::ModbusLinkConfig config;
  std::uint16_t hb = 0;
};

TEST(ModbusLink, RejectsAResponseTimeoutThatDoesNotFitTheCycle) {
  config.response_timeout_us = 4000;
  hw::ModbusLink link(config);
  CHECK(link.configure() == LinkStatus::kConfigError);
  CHECK(link.state() == hw::LinkState::kUnconfigured);
}

TEST(ModbusLink, RejectsAHostThatIsNotAnIpv4Address) {
  config.host = "controller.local";
  hw::ModbusLink link(config);
  CHECK(link.configure() == LinkStatus::kConfigError);
}

TEST(ModbusLink, ReportsDisconnectedWhileTheServerIsDownThenConnectsWhenItComesUp) {
  sim::KukaSimConfig sc;
  const int port = free_port();
  config.port = static_cast<std::uint16_t>(port);
  hw::ModbusLink link(config);
  CHECK(link.configure() == LinkStatus::kOk);
  CHECK(link.activate() == LinkStatus::kOk);
  safety::RobotState st;
  for (int i = 0; i < 10; ++i) {
    CHECK(link.read(now_us(), &st) == LinkStatus::kDisconnected);
    CHECK(link.write(now_us(), run_command(++hb)) == LinkStatus::kDisconnected);
    sleep_ms(4);
  }
  sc.modbus_port = port;
  sc.motion_port = -1;
  sc.log_path.assign(1, '-');
  sim::KukaSim server(sc, load_robot());
  std::string error;
  CHECK_TRUE(server.start(&error));
  CHECK_TRUE(ok_within(link, 250, &hb));  // backoff is at most 1 s
}

TEST(ModbusLink, ReconnectsWithBackoffAfterADisconnectMidRun) {
  auto s = start_sim();
  config.port = static_cast<std::uint16_t>(s->modbus_port());
  hw::ModbusLink link(config);
  bring_up(link, &hb);
  s->inject(sim::Fault::kDisconnect, 100);
  CHECK(cycle_until(
            link, 100, [&](int) { return run_command(++hb); },
            [](LinkStatus st, const safety::RobotState&) {
              return st == LinkStatus::kDisconnected;
            }) >= 0);
  CHECK_TRUE(ok_within(link, 500, &hb));
  CHECK(link.counters().disconnects >= 1);
  CHECK(link.counters().reconnects >= 1);
}

TEST(ModbusLink, SlowResponseIsATimeoutThatReturnsWithinTheResponseTimeout) {
  auto s = start_sim();
  config.port = static_cast<std::uint16_t>(s->modbus_port());
  hw::ModbusLink link(config);
  bring_up(link, &hb);
  // The read must give up at the 1.5 ms response timeout plus 1.5 ms of scheduling slack,
  // inside the 4 ms cycle. HC_TIMING_SLACK (qemu VM, TSan) scales the scheduling slack and the
  // answer's delay alike, so the answer always comes after the bound: a link that waited for it
  // still fails (kOk, or too slow).
  const double slack = timing_slack();
  const double bound_us = static_cast<double>(config.response_timeout_us) + 1500.0 * slack;
  s->inject(sim::Fault::kSlow, static_cast<int>(5.0 * slack));  // 5 ms at slack 1
  safety::RobotState st;
  const std::uint64_t t0 = now_us();
  const LinkStatus r = link.read(t0, &st);
  const std::uint64_t took = now_us() - t0;
  CHECK(r == LinkStatus::kTimeout);
  CHECK_TRUE(static_cast<double>(took) < bound_us);  // 3 ms at slack 1
  CHECK(link.counters().timeouts >= 1);
  s->inject(sim::Fault::kNone, 0);
  CHECK_TRUE(ok_within(link, 500, &hb));
}

TEST(ModbusLink, ALateAnswerAfterATimeoutIsDiscardedWithoutReconnecting) {
  auto s = start_sim();
  config.port = static_cast<std::uint16_t>(s->modbus_port());
  hw::ModbusLink link(config);
  bring_up(link, &hb);
  const std::uint32_t connects_before = link.counters().disconnects;
  // The answer comes 3 ms late, twice the 1.5 ms response timeout: the first read times out and
  // the second most likely reads the late answer (a transaction id mismatch). Beyond 4.5 ms the
  // next requests would queue behind the late one into three consecutive timeouts and the link
  // would rightly reconnect, so 3 ms is the middle of the window. A test thread descheduled for
  // more than 1.5 ms between its request and its wait (a loaded 2-core machine, TSan) reads the
  // answer in time, kOk, which says nothing about the link: that one outcome is tried again, up
  // to HC_TIMING_SLACK times (once at slack 1). Everything else is checked on the first try.
  const int tries = std::max(1, static_cast<int>(timing_slack()));
  safety::RobotState st;
  LinkStatus first = LinkStatus::kOk;
  for (int i = 0; i < tries && first == LinkStatus::kOk; ++i) {
    s->inject(sim::Fault::kSlow, static_cast<int>(2 * config.response_timeout_us / 1000));
    first = link.read(now_us(), &st);
    if (first == LinkStatus::kOk) s->inject(sim::Fault::kNone, 0);
  }
  CHECK(first == LinkStatus::kTimeout);
  s->inject(sim::Fault::kNone, 0);
  // The next request most likely reads the late answer first (a transaction id mismatch).
  const LinkStatus second = link.read(now_us(), &st);
  CHECK(second == LinkStatus::kTimeout || second == LinkStatus::kOk);
  CHECK_TRUE(ok_within(link, static_cast<int>(5 * timing_slack()), &hb));
  LONGS_EQUAL(connects_before, link.counters().disconnects);
  LONGS_EQUAL(0, link.counters().protocol_errors);
  CHECK(link.counters().late_answers >= 1);
}

TEST(ModbusLink, ModbusExceptionIsAProtocolError) {
  // A server whose map is too short for the state block answers ILLEGAL DATA ADDRESS.
  modbus_t* srv = modbus_new_tcp("127.0.0.1", 0);
  modbus_mapping_t* map = modbus_mapping_new(0, 0, 10, 10);
  int listen_fd = modbus_tcp_listen(srv, 1);
  sockaddr_in a{};
  socklen_t len = sizeof(a);
  getsockname(listen_fd, reinterpret_cast<sockaddr*>(&a), &len);
  std::atomic<bool> stop{false};
  std::thread server([&] {
    std::uint8_t q[MODBUS_TCP_MAX_ADU_LENGTH];
    while (!stop.load()) {  // accepts again after the link reconnects (late answers under load)
      pollfd p{listen_fd, POLLIN, 0};
      if (::poll(&p, 1, 50) != 1 || modbus_tcp_accept(srv, &listen_fd) < 0) continue;
      modbus_set_indication_timeout(srv, 0, 50000);
      while (!stop.load()) {
        const int rc = modbus_receive(srv, q);
        if (rc > 0) modbus_reply(srv, q, rc, map);
        if (rc < 0 && errno != ETIMEDOUT) break;
      }
      modbus_close(srv);
    }
  });
  config.port = ntohs(a.sin_port);
  hw::ModbusLink link(config);
  const bool up = link.configure() == LinkStatus::kOk && link.activate() == LinkStatus::kOk;
  safety::RobotState st;
  bool saw_exception = false;
  bool saw_ok = false;
  for (int i = 0; up && i < 250 && !saw_exception; ++i) {
    const LinkStatus r = link.read(now_us(), &st);
    saw_exception = r == LinkStatus::kProtocolError;
    saw_ok = saw_ok || r == LinkStatus::kOk;
    sleep_ms(4);
  }
  const std::uint32_t protocol_errors = link.counters().protocol_errors;
  (void)link.finalize();
  stop.store(true);
  server.join();
  ::close(listen_fd);
  modbus_free(srv);
  modbus_mapping_free(map);
  CHECK_TRUE(up);
  CHECK_TRUE(saw_exception);
  CHECK_FALSE(saw_ok);  // an exception answer is never taken for a state
  CHECK(protocol_errors >= 1);
}

TEST(ModbusLink, SeveralClientsReadTheSameControllerAtOnce) {
  auto s = start_sim();
  config.port = static_cast<std::uint16_t>(s->modbus_port());
  hw::ModbusLink a(config);
  hw::ModbusLink b(config);
  CHECK(a.configure() == LinkStatus::kOk && a.activate() == LinkStatus::kOk);
  CHECK(b.configure() == LinkStatus::kOk && b.activate() == LinkStatus::kOk);
  std::uint16_t hb_b = 0;
  CHECK_TRUE(ok_within(a, 100, &hb));
  CHECK_TRUE(ok_within(b, 100, &hb_b));
}

TEST(ModbusLink, ReadAndWriteAllocateNothingOnceConnected) {
  auto s = start_sim();
  config.port = static_cast<std::uint16_t>(s->modbus_port());
  hw::ModbusLink link(config);
  bring_up(link, &hb);
  safety::RobotState st;
  long allocations = 0;
  int ok = 0;
  {
    CountAllocations counting;
    for (int i = 0; i < 200; ++i) {
      ok += link.read(now_us(), &st) == LinkStatus::kOk ? 1 : 0;
      (void)link.write(now_us(), run_command(++hb));
      sleep_ms(1);  // nanosleep: no allocation
    }
    allocations = counting.count();
  }
  CHECK_TRUE(ok > 50);  // the success path was exercised (error paths are counted too)
  if (!kCountingAllocations) return;  // sanitizer build
  LONGS_EQUAL(0, allocations);
  // The counter itself sees an allocation of this thread.
  CountAllocations probe;
  void* volatile p = std::malloc(16);
  std::free(p);
  LONGS_EQUAL(1, probe.count());
}
