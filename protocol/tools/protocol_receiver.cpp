// Demo and test peer standing in for safety_mcu: receives frames over UDP, runs each through the
// ReceiverChecker and prints the verdict; ends after --expect datagrams or --idle-ms without one,
// with a JSON summary line. With --peer-port it also announces its connection id (a Heartbeat
// every 20 ms) and binds the session: only frames echoing that id are taken. `--help` for usage.
//
// --max-age-ms: the checker's send-to-receive bound (default 50 ms, CheckerConfig's); the tests
// scale it by HC_TIMING_SLACK where the processes run several times slower (TSan, qemu).
#include <time.h>

#include <cstdio>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include "demo_common.hpp"
#include "hybridcell/protocol/checker.hpp"
#include "hybridcell/protocol/key_file.hpp"
#include "hybridcell/protocol/udp.hpp"

using namespace hybridcell::protocol;
using namespace hybridcell::protocol::tools;

namespace {

constexpr const char* kUsage =
    "usage: protocol_receiver --bind-port P [options]\n"
    "\n"
    "Receives host frames (source id 1, destination id 2) on 127.0.0.1:P, checks each one as\n"
    "safety_mcu would (docs/protocol.md) and prints its verdict, then a JSON summary line.\n"
    "\n"
    "options:\n"
    "  --bind-port P     UDP port to listen on (0 or absent: an ephemeral port, printed)\n"
    "  --expect N        end after N datagrams (default 0: only --idle-ms ends it)\n"
    "  --idle-ms M       end after M ms without a datagram (default 2000)\n"
    "  --key FILE        pre-shared key file (64 hex digits, mode 0600); without: CRC only\n"
    "  --max-age-ms A    send-to-receive bound of the checker (default 50)\n"
    "  --peer-port Q     take datagrams only from 127.0.0.1:Q, send it a Heartbeat every 20 ms\n"
    "                    announcing this receiver's connection id, and refuse frames that do not\n"
    "                    echo it (verdict \"wrong session\"); without: any port, no session binding\n"
    "  --help            this text\n"
    "\n"
    "exit status: 0 done, 1 cannot open the socket, 2 bad usage or key file\n";

const char* type_name(const Payload& p) {
  switch (p.index()) {
    case 0: return "Heartbeat";
    case 1: return "HumanSpheres";
    case 2: return "RobotPlan";
    default: return "SafetyStatus";
  }
}

void sleep_us(long us) {
  timespec ts{us / 1'000'000L, (us % 1'000'000L) * 1000L};
  nanosleep(&ts, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // line by line, also into a pipe
  if (has_flag(argc, argv, "--help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (const std::string bad = unknown_option(
          argc, argv, {"--bind-port", "--expect", "--idle-ms", "--key", "--max-age-ms", "--peer-port"},
          {});
      !bad.empty()) {
    std::fprintf(stderr, "error: unknown option or missing value: '%s' (see --help)\n", bad.c_str());
    return 2;
  }
  UdpConfig uc;
  uc.bind_port = static_cast<std::uint16_t>(arg_long(argc, argv, "--bind-port", 0));
  // Without --peer-port: any port on the peer address, the sender's port may be ephemeral.
  uc.peer_port = static_cast<std::uint16_t>(arg_long(argc, argv, "--peer-port", 0));
  const bool announce = uc.peer_port != 0;
  const long expect = arg_long(argc, argv, "--expect", 0);
  const long idle_ms = arg_long(argc, argv, "--idle-ms", 2000);
  CheckerConfig cc;
  cc.expected_source_id = kHostId;
  cc.own_id = kSafetyId;
  const long max_age_ms =
      arg_long(argc, argv, "--max-age-ms", static_cast<long>(cc.max_age_us / 1000));
  if (max_age_ms <= 0) {
    std::fprintf(stderr, "error: --max-age-ms must be positive\n");
    return 2;
  }
  cc.max_age_us = static_cast<std::uint64_t>(max_age_ms) * 1000;
  const std::string key_path = arg(argc, argv, "--key", "");
  std::string err;
  if (!key_path.empty() && !load_key_file(key_path, &cc.key, &err)) {
    std::fprintf(stderr, "error: %s\n", err.c_str());
    return 2;
  }
  std::random_device rd;
  std::uint64_t own_connection = 0;
  while (own_connection == 0) own_connection = (std::uint64_t{rd()} << 32) | rd();
  if (announce) cc.own_connection_id = own_connection;
  UdpEndpoint udp;
  if (const UdpStatus st = udp.open(uc); st != UdpStatus::kOk) {
    std::fprintf(stderr, "error: cannot bind UDP port %u: %s\n", uc.bind_port, to_string(st));
    return 1;
  }
  std::printf("receiver: listening on 127.0.0.1:%u, %s, connection %016llx%s\n", udp.local_port(),
              cc.key.present ? "HMAC-SHA256" : "CRC only",
              static_cast<unsigned long long>(own_connection),
              announce ? ", session bound" : "");
  std::fflush(stdout);

  ReceiverChecker checker(cc);
  std::vector<std::uint8_t> buf(kMaxFrameSize + 64);
  std::vector<std::uint8_t> tx(kMaxFrameSize);
  Frame frame;
  long received = 0;
  std::uint32_t tx_seq = 0;
  std::uint32_t heartbeats = 0;
  std::uint64_t last_rx = monotonic_us();
  std::uint64_t next_announce = last_rx;
  while (expect == 0 || received < expect) {
    std::uint64_t now = monotonic_us();
    if (announce && now >= next_announce) {
      next_announce = now + 20'000;
      FrameHeader h;
      h.source_id = kSafetyId;
      h.destination_id = kHostId;
      h.connection_id = own_connection;
      h.sequence = ++tx_seq;
      h.timestamp_us = now;
      h.echo_connection_id = checker.has_connection() ? checker.connection_id() : 0;
      Heartbeat hb;
      hb.counter = ++heartbeats;
      hb.echo_seq = checker.last_sequence();
      std::size_t n = 0;
      if (encode(h, Payload{hb}, cc.key, tx, &n) == DecodeStatus::kOk) {
        (void)udp.send(std::span<const std::uint8_t>(tx.data(), n));
      }
    }
    std::size_t n = 0;
    const UdpStatus st = udp.receive(buf, &n);
    now = monotonic_us();
    if (st == UdpStatus::kWouldBlock) {
      if (now - last_rx > static_cast<std::uint64_t>(idle_ms) * 1000) break;
      sleep_us(200);
      continue;
    }
    last_rx = now;
    if (st != UdpStatus::kOk) {
      std::printf("drop datagram: %s\n", to_string(st));
      continue;
    }
    ++received;
    const Verdict v = checker.check(std::span(buf.data(), n), now, &frame);
    if (v == Verdict::kAccept) {
      const auto* hs = std::get_if<HumanSpheres>(&frame.payload);
      std::printf("recv seq=%u %s humans=%u verdict=accept\n", frame.header.sequence,
                  type_name(frame.payload), hs ? hs->human_count : 0);
    } else {
      std::printf("recv bytes=%zu verdict=%s\n", n, to_string(v));
    }
  }
  const CheckerCounters& c = checker.counters();
  std::printf("summary {");
  for (std::size_t i = 0; i < kVerdictCount; ++i) {
    std::printf("%s\"%s\":%u", i ? "," : "", to_string(static_cast<Verdict>(i)), c.by_verdict[i]);
  }
  std::printf(",\"lost\":%u}\n", c.lost);
  return 0;
}
