// sim_world as a process: bad options and config give a clear message and exit 2; without a
// display it still streams skeleton frames, serves scans and writes a truth log that parses.
#include <arpa/inet.h>
#include <sys/socket.h>
#include <sys/time.h>

#include <string>

#include "hybridcell/hw/skeleton_udp.hpp"
#include "hybridcell/verify/truth_log.hpp"
#include "process_util.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using test::slurp;

namespace {

const std::string kConfig = std::string(HC_SOURCE_DIR) + "/config/cell/jet_engine_sim.json";

int run_shell(const std::string& cmd, const std::string& out) {
  return test::wait_exit(test::spawn_to_file({"/bin/sh", "-c", cmd + " 2>&1"}, out));
}

std::string tmp(const std::string& name) { return "/tmp/hc_world_proc_" + std::to_string(::getpid()) + "_" + name; }

}  // namespace

TEST_GROUP(SimWorldProcess){};

TEST(SimWorldProcess, RefusesBadOptionsAndABadConfigWithAClearMessage) {
  const std::string base = std::string(HC_SIM_WORLD) + " --skeleton-to 127.0.0.1:9 --scan-port 0 --display-url ws://127.0.0.1:9/ws --truth " + tmp("t");
  const std::string out = tmp("out");
  LONGS_EQUAL(2, run_shell(base + " --config " + kConfig + " --scenario 7", out));
  CHECK(slurp(out).find("--scenario must be") != std::string::npos);
  LONGS_EQUAL(2, run_shell(base + " --config " + kConfig + " --display-url http://x", out));
  CHECK(slurp(out).find("--display-url") != std::string::npos);
  LONGS_EQUAL(2, run_shell(base + " --config " + kConfig + " --start-after 'FLUX CAPACITOR'", out));
  CHECK(slurp(out).find("no product part named") != std::string::npos);
  LONGS_EQUAL(2, run_shell(base + " --config /nonexistent.json", out));
  CHECK(slurp(out).find("cannot open") != std::string::npos);
  // A config whose control point 2 has a sensor looking at itself.
  std::string text = slurp(kConfig);
  const std::string dir = std::string(HC_SOURCE_DIR) + "/config/cell/";
  for (std::size_t at; (at = text.find("\"../")) != std::string::npos;) text.replace(at, 4, "\"" + dir + "../");
  text.replace(text.find("\"region_max_m\""), 14, "\"region_mux_m\"");
  const std::string bad = tmp("bad.json");
  { std::ofstream(bad) << text; }
  LONGS_EQUAL(2, run_shell(base + " --config " + bad, out));
  CHECK(slurp(out).find("control_points[0].region_max_m: missing") != std::string::npos);
  std::remove(bad.c_str());
  std::remove(out.c_str());
}

TEST(SimWorldProcess, StreamsSkeletonsServesScansAndWritesTruthWithoutADisplay) {
  hw::SkeletonUdpReceiver rx;
  CHECK(rx.open("127.0.0.1", 0) == hw::StreamStatus::kOk);
  const int scan_port = test::free_loopback_port(SOCK_STREAM);
  const int nobody = test::free_loopback_port(SOCK_STREAM);
  const std::string truth = tmp("truth"), log = tmp("log"), out = tmp("stdout");
  const pid_t pid = test::spawn_to_file({HC_SIM_WORLD, "--config", kConfig, "--scenario", "none", "--seed", "3",
                                         "--skeleton-to", "127.0.0.1:" + std::to_string(rx.local_port()), "--scan-port",
                                         std::to_string(scan_port), "--display-url",
                                         "ws://127.0.0.1:" + std::to_string(nobody) + "/ws", "--truth", truth, "--log", log,
                                         "--run-for", "12"},
                                        out);
  CHECK(pid > 0);
  int frames = 0;
  std::string reply;
  for (int i = 0; i < 1100 && (frames < 60 || reply.empty()); ++i) {  // up to 11 s
    hw::SkeletonFrame f;
    while (rx.poll(&f) == hw::StreamStatus::kOk) ++frames;
    if (reply.empty() && slurp(out).find("scan_port=") != std::string::npos) {
      const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
      timeval tv{10, 0};
      ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons(static_cast<std::uint16_t>(scan_port));
      ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
      if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
        const std::string req = "SCAN cp2 1\nSCAN cp4 1\n";
        (void)!::send(fd, req.data(), req.size(), MSG_NOSIGNAL);
        std::string got;
        char buf[65536];
        while (got.find("ERR ") == std::string::npos) {
          const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
          if (n <= 0) break;
          got.append(buf, static_cast<std::size_t>(n));
        }
        reply = got.empty() ? "(nothing)" : got;
      }
      ::close(fd);
    }
    test::sleep_ms(10);
  }
  LONGS_EQUAL(0, test::wait_exit(pid));
  CHECK_TRUE_TEXT(frames >= 60, std::to_string(frames).c_str());
  CHECK(reply.rfind("OK 1\nPCD ", 0) == 0);
  CHECK(reply.find("ERR unknown control point") != std::string::npos);
  verify::TruthLog t;
  std::string error;
  CHECK_TRUE_TEXT(verify::load_truth_log(truth, &t, &error), error.c_str());
  CHECK(t.samples.size() >= 4 * 25 * 8);  // four sensors at 30 Hz for most of 12 s
  const std::string events = slurp(log);
  CHECK(events.find("display_unreachable") != std::string::npos);
  CHECK(events.find("event=stop") != std::string::npos);
  for (const std::string& f : {truth, log, out}) std::remove(f.c_str());
}
