// kuka_sim's motion channel with clients that never read: the others keep their 20 ms
// position reports, and the stuck clients are dropped after the send timeout (issue 22 part 5).
// Before the fix every send to a stuck client retried for ~1 s in the loop serving everyone.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <thread>

#include "hybridcell/hw/modbus_link.hpp"
#include "hybridcell/hw/motion_client.hpp"
#include "sim_harness.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::test;

namespace {
// A connected client with a tiny receive window that never reads.
int stuck_client(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const int small = 1024;
  setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof(small));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  inet_pton(AF_INET, "127.0.0.1", &addr.sin_addr);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}
}  // namespace

TEST_GROUP(MotionSlowClient) {
  std::unique_ptr<sim::KukaSim> s;
  std::unique_ptr<hw::ModbusLink> link;
  std::atomic<bool> stop{false};
  std::thread safety_loop;

  void setup() override {
    sim::KukaSimConfig config;
    // Small kernel buffers so a client that never reads fills them within ~1 s of reports.
    config.motion_socket_buffer_bytes = 4096;
    // Not under test: a descheduled safety thread on a loaded machine must not stop the job.
    config.controller.heartbeat_timeout_s = 0.5;
    s = start_sim("", config);
    hw::ModbusLinkConfig c;
    c.port = static_cast<std::uint16_t>(s->modbus_port());
    link = std::make_unique<hw::ModbusLink>(c);
    CHECK(link->configure() == hw::LinkStatus::kOk);
    CHECK(link->activate() == hw::LinkStatus::kOk);
    safety_loop = std::thread([this] {  // plays safety_mcu: released, heartbeat alive
      std::uint16_t hb = 0;
      while (!stop.load()) {
        (void)link->write(now_us(), run_command(++hb));
        sleep_ms(4);
      }
    });
  }
  void teardown() override {
    stop.store(true);
    safety_loop.join();
    link.reset();
    s.reset();
  }
};

TEST(MotionSlowClient, ClientsThatNeverReadAreDroppedAndCostTheOthersNoReport) {
  const int stuck_a = stuck_client(s->motion_port());
  const int stuck_b = stuck_client(s->motion_port());
  CHECK(stuck_a >= 0 && stuck_b >= 0);
  hw::MotionClient client;
  CHECK(client.connect("127.0.0.1", static_cast<std::uint16_t>(s->motion_port()), 1000) ==
        hw::MotionStatusCode::kOk);
  hw::MotionJob job;  // A1 by 2.5 rad at 10 % of its maximum speed: ~4 s of motion
  job.id = 21;
  job.joint_count = 6;
  job.points.push_back(hw::Waypoint{{2.5, -0.5, 0.5, 0, 0.3, 0, 0}, 0.1});
  CHECK(client.send(job) == hw::MotionStatusCode::kOk);

  // Collect the running reports for 3.5 s: long enough for both stuck clients to fill their
  // buffers (~1 s) and be dropped (1 s send timeout).
  const std::uint64_t start = now_us();
  std::uint64_t last = 0, worst_gap = 0;
  int reports = 0;
  bool done = false;
  while (now_us() - start < 3'500'000 && !done) {
    hw::MotionStatus st;
    if (client.receive(2000, &st) != hw::MotionStatusCode::kOk) {  // a 2 s silence counts too
      worst_gap = std::max(worst_gap, now_us() - (last != 0 ? last : start));
      break;
    }
    if (st.job_id != job.id || st.state != hw::JobState::kRunning) {
      done = st.state == hw::JobState::kDone;
      continue;
    }
    const std::uint64_t t = now_us();
    if (last != 0) worst_gap = std::max(worst_gap, t - last);
    last = t;
    ++reports;
  }
  std::printf("\nslow-client test: %d running reports, longest gap %.1f ms, %llu stuck dropped\n",
              reports, static_cast<double>(worst_gap) / 1000.0,
              static_cast<unsigned long long>(s->slow_motion_clients_dropped()));
  CHECK_FALSE(done);          // the job was still running: the window saw reports, not the end
  CHECK_TRUE(reports >= 50);  // nominally 175 at 20 ms
  // The host falls back after 0.1 s without a report; a stuck client used to cost >= 1 s.
  CHECK_TRUE(static_cast<double>(worst_gap) < 400'000.0 * timing_slack());
  // Dropped once their queues stop draining for the 1 s send timeout (bounded wait for a
  // loaded machine; nominally both are gone within ~2.5 s of the first report).
  for (int i = 0; i < 100 && s->slow_motion_clients_dropped() < 2; ++i) sleep_ms(50);
  LONGS_EQUAL(2, s->slow_motion_clients_dropped());
  // The job goes on to its end and the reading client still gets it.
  hw::MotionStatus st;
  CHECK(client.wait_final(job.id, 10'000, &st) == hw::MotionStatusCode::kOk);
  CHECK(st.state == hw::JobState::kDone);
  ::close(stuck_a);
  ::close(stuck_b);
}
