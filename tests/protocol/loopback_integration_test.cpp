// Two real processes, protocol_sender and protocol_receiver, over UDP on loopback: the receiver
// must accept every good frame and reject each injected bad frame with the right reason.
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "process_util.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using hybridcell::test::free_udp_port;
using hybridcell::test::slurp;
using hybridcell::test::wait_exit;

std::string bin(const char* name) { return std::string(HC_BIN_DIR) + "/" + name; }

pid_t spawn(const std::vector<std::string>& args, const std::string& out_path) {
  return hybridcell::test::spawn_to_file(args, out_path);
}

using hybridcell::test::timing_slack;

// Wall-clock bounds, scaled by HC_TIMING_SLACK (TSan, qemu). The receiver's send-to-receive bound
// is 50 ms times the slack but at most 500 ms, so the sender's frame delayed by 1 s stays "too old".
long scaled_ms(double ms) { return static_cast<long>(ms * timing_slack()); }
std::string max_age_ms() { return std::to_string(std::min(scaled_ms(50), 500L)); }

bool wait_for(const std::string& path, const std::string& text) {
  for (long i = 0; i < scaled_ms(300); ++i) {
    if (slurp(path).find(text) != std::string::npos) return true;
    hybridcell::test::sleep_ms(10);
  }
  return false;
}

std::string run_exchange(const std::string& key_path, int expect) {
  const std::string tag = std::to_string(getpid()) + (key_path.empty() ? "_crc" : "_mac");
  const std::string rx_out = "/tmp/hc_rx_" + tag + ".txt";
  const std::string tx_out = "/tmp/hc_tx_" + tag + ".txt";
  const std::string port = std::to_string(free_udp_port());
  std::vector<std::string> rx = {bin("protocol_receiver"), "--bind-port", port, "--expect",
                                 std::to_string(expect), "--idle-ms", std::to_string(scaled_ms(3000)),
                                 "--max-age-ms", max_age_ms()};
  std::vector<std::string> tx = {bin("protocol_sender"), "--peer-port", port, "--frames", "20",
                                 "--period-ms", "2", "--inject"};
  if (!key_path.empty()) {
    rx.insert(rx.end(), {"--key", key_path});
    tx.insert(tx.end(), {"--key", key_path});
  }
  const pid_t r = spawn(rx, rx_out);
  CHECK(r > 0);
  CHECK_TRUE(wait_for(rx_out, "listening"));
  const pid_t t = spawn(tx, tx_out);
  CHECK(t > 0);
  LONGS_EQUAL(0, wait_exit(t));
  LONGS_EQUAL(0, wait_exit(r));
  const std::string out = slurp(rx_out);
  std::remove(rx_out.c_str());
  std::remove(tx_out.c_str());
  return out;
}

}  // namespace

TEST_GROUP(LoopbackExchange){};

TEST(LoopbackExchange, ReceiverAcceptsGoodFramesAndNamesEveryInjectedFault) {
  const std::string out = run_exchange("", 33);
  STRCMP_CONTAINS("\"accept\":21,", out.c_str());
  STRCMP_CONTAINS("\"corrupt\":2,", out.c_str());
  STRCMP_CONTAINS("\"wrong version\":1,", out.c_str());
  STRCMP_CONTAINS("\"wrong connection\":1,", out.c_str());
  STRCMP_CONTAINS("\"forged\":1,", out.c_str());
  STRCMP_CONTAINS("\"repeated\":1,", out.c_str());
  STRCMP_CONTAINS("\"old sequence\":1,", out.c_str());
  STRCMP_CONTAINS("\"too old\":1,", out.c_str());
  STRCMP_CONTAINS("\"from the future\":1,", out.c_str());
  STRCMP_CONTAINS("\"out of range\":2,", out.c_str());
  STRCMP_CONTAINS("\"sequence jump\":1,", out.c_str());
}

TEST(LoopbackExchange, AuthenticatedChannelRejectsAFrameSignedWithAnotherKey) {
  const std::string key = "/tmp/hc_key_" + std::to_string(getpid());
  std::ofstream(key) << "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff\n";
  chmod(key.c_str(), 0600);
  const std::string out = run_exchange(key, 34);
  std::remove(key.c_str());
  STRCMP_CONTAINS("HMAC-SHA256", out.c_str());
  STRCMP_CONTAINS("\"accept\":21,", out.c_str());
  STRCMP_CONTAINS("\"forged\":2,", out.c_str());
  STRCMP_CONTAINS("\"corrupt\":2,", out.c_str());
}
