#include <signal.h>
#include <sys/wait.h>

#include <sstream>
#include <string>
#include <vector>

#include "process_util.hpp"
#include "impairment.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::sim;

namespace {

std::vector<std::uint8_t> datagram(std::uint8_t tag) { return std::vector<std::uint8_t>(40, tag); }

}  // namespace

TEST_GROUP(Impairment){};

TEST(Impairment, PassesEverythingUnchangedWhenNoImpairmentIsConfigured) {
  Impairment imp(ImpairmentConfig{});
  for (std::uint8_t i = 0; i < 50; ++i) {
    auto out = imp.process(datagram(i));
    LONGS_EQUAL(1, out.size());
    CHECK(out[0].bytes == datagram(i));
    CHECK_FALSE(out[0].foreign);
  }
  LONGS_EQUAL(50, imp.counters().out);
}

TEST(Impairment, DropsAboutTheConfiguredShare) {
  ImpairmentConfig c;
  c.drop = 0.3;
  c.seed = 11;
  Impairment imp(c);
  for (int i = 0; i < 10000; ++i) (void)imp.process(datagram(1));
  CHECK(imp.counters().dropped > 2800 && imp.counters().dropped < 3200);
}

TEST(Impairment, CorruptionFlipsExactlyOneBit) {
  ImpairmentConfig c;
  c.corrupt = 1.0;
  Impairment imp(c);
  const auto out = imp.process(datagram(0));
  int bits = 0;
  for (std::uint8_t b : out[0].bytes) bits += __builtin_popcount(b);
  LONGS_EQUAL(1, bits);
}

TEST(Impairment, ReorderingDeliversTheHeldDatagramAfterTheNextOne) {
  ImpairmentConfig c;
  c.reorder = 1.0;
  Impairment imp(c);
  LONGS_EQUAL(0, imp.process(datagram(1)).size());
  const auto out = imp.process(datagram(2));
  LONGS_EQUAL(2, out.size());
  LONGS_EQUAL(2, out[0].bytes[0]);
  LONGS_EQUAL(1, out[1].bytes[0]);
}

TEST(Impairment, TruncationShortensTheDatagram) {
  ImpairmentConfig c;
  c.truncate = 1.0;
  Impairment imp(c);
  const auto out = imp.process(datagram(3));
  CHECK(out[0].bytes.size() < 40 && !out[0].bytes.empty());
}

TEST(Impairment, SameSeedGivesTheSameImpairments) {
  ImpairmentConfig c;
  c.drop = c.duplicate = c.corrupt = c.replay = 0.2;
  c.seed = 5;
  Impairment a(c), b(c);
  for (std::uint8_t i = 0; i < 200; ++i) {
    const auto x = a.process(datagram(i));
    const auto y = b.process(datagram(i));
    LONGS_EQUAL(x.size(), y.size());
    for (std::size_t k = 0; k < x.size(); ++k) CHECK(x[k].bytes == y[k].bytes);
  }
}

// Real processes: protocol_sender -> udp_impair (every impairment at once) -> protocol_receiver.
namespace {

using hybridcell::test::free_udp_port;
using hybridcell::test::sleep_ms;
using hybridcell::test::slurp;

pid_t spawn(const std::vector<std::string>& args, const std::string& out) {
  return hybridcell::test::spawn_to_file(args, out);
}

std::uint16_t free_port() { return free_udp_port(); }

std::string bin(const char* n) { return std::string(HC_BIN_DIR) + "/" + n; }

}  // namespace

TEST_GROUP(ImpairedChannel){};

TEST(ImpairedChannel, ReceiverAcceptsOnlyGenuineFramesInStrictlyIncreasingOrder) {
  const std::string tag = std::to_string(getpid());
  const std::string rx_out = "/tmp/hc_imp_rx_" + tag, px_out = "/tmp/hc_imp_px_" + tag,
                    tx_out = "/tmp/hc_imp_tx_" + tag;
  const std::string rx_port = std::to_string(free_port());
  const std::string px_port = std::to_string(free_port());
  // Wall-clock bounds scaled by HC_TIMING_SLACK (TSan, qemu): the receiver's idle end, its
  // send-to-receive bound (50 ms at slack 1), the wait for the receiver and proxy to start and
  // the send period.
  // The counts below are not scaled: they check the channel, whatever the speed.
  const double slack = hybridcell::test::timing_slack();
  const auto scaled = [slack](double ms) { return std::to_string(static_cast<long>(ms * slack)); };
  const pid_t rx = spawn({bin("protocol_receiver"), "--bind-port", rx_port, "--idle-ms", scaled(1500),
                          "--max-age-ms", scaled(50)},
                         rx_out);
  const pid_t px = spawn({bin("udp_impair"), "--listen", px_port, "--forward", rx_port, "--drop", "0.1",
                          "--duplicate", "0.1", "--reorder", "0.1", "--corrupt", "0.1", "--truncate",
                          "0.05", "--replay", "0.1", "--foreign", "0.05", "--jitter-ms", "3",
                          "--seed", "42"},
                         px_out);
  sleep_ms(static_cast<long>(300 * slack));
  // The send period too: a sender several times slower sends its 1 ms frames in bursts, which
  // the proxy's 3 ms jitter turns into runs of reordered ("old sequence") frames.
  const pid_t tx = spawn({bin("protocol_sender"), "--peer-port", px_port, "--frames", "300",
                          "--period-ms", scaled(1)},
                         tx_out);
  int st = 0;
  waitpid(tx, &st, 0);
  waitpid(rx, &st, 0);
  kill(px, SIGTERM);
  waitpid(px, &st, 0);

  std::istringstream lines(slurp(rx_out));
  std::string line;
  long last = 0, accepted = 0, rejected = 0;
  while (std::getline(lines, line)) {
    if (line.rfind("recv seq=", 0) == 0) {
      const long seq = std::stol(line.substr(9));
      CHECK(seq > last);  // never a repeated, replayed or reordered frame
      last = seq;
      ++accepted;
    } else if (line.find("verdict=") != std::string::npos) {
      ++rejected;
    }
  }
  const std::string counters = slurp(px_out);
  const std::string rx_text = slurp(rx_out);
  const std::string why = "receiver: " + rx_text.substr(rx_text.rfind("summary") == std::string::npos
                                                            ? rx_text.size()
                                                            : rx_text.rfind("summary")) +
                          " proxy: " + counters;
  for (const auto& p : {rx_out, px_out, tx_out}) std::remove(p.c_str());
  CHECK_TEXT(accepted > 150, why.c_str());
  CHECK_TEXT(rejected > 20, why.c_str());
  STRCMP_CONTAINS("\"corrupted\":", counters.c_str());
}
