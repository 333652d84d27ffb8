// Demo and test peer: receives frames over UDP, runs each through the ReceiverChecker and prints
// the verdict; ends after --expect datagrams or --idle-ms without one, with a JSON summary line.
//
// protocol_receiver --bind-port P [--expect N] [--idle-ms M] [--key FILE] [--max-age-ms A]
//
// --max-age-ms: the checker's send-to-receive bound (default 50 ms, CheckerConfig's); the tests
// scale it by HC_TIMING_SLACK where the processes run several times slower (TSan, qemu).
#include <time.h>

#include <cstdio>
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

const char* type_name(const Payload& p) {
  switch (p.index()) {
    case 0: return "Heartbeat";
    case 1: return "HumanSpheres";
    case 2: return "RobotPlan";
    default: return "SafetyStatus";
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // line by line, also into a pipe
  UdpConfig uc;
  uc.bind_port = static_cast<std::uint16_t>(arg_long(argc, argv, "--bind-port", 0));
  uc.peer_port = 0;  // any port on the peer address: the sender's port is ephemeral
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
  UdpEndpoint udp;
  if (const UdpStatus st = udp.open(uc); st != UdpStatus::kOk) {
    std::fprintf(stderr, "error: cannot bind UDP port %u: %s\n", uc.bind_port, to_string(st));
    return 1;
  }
  std::printf("receiver: listening on 127.0.0.1:%u, %s\n", udp.local_port(),
              cc.key.present ? "HMAC-SHA256" : "CRC only");
  std::fflush(stdout);

  ReceiverChecker checker(cc);
  std::vector<std::uint8_t> buf(kMaxFrameSize + 64);
  Frame frame;
  long received = 0;
  std::uint64_t last_rx = monotonic_us();
  while (expect == 0 || received < expect) {
    std::size_t n = 0;
    const UdpStatus st = udp.receive(buf, &n);
    const std::uint64_t now = monotonic_us();
    if (st == UdpStatus::kWouldBlock) {
      if (now - last_rx > static_cast<std::uint64_t>(idle_ms) * 1000) break;
      timespec ts{0, 200'000};
      nanosleep(&ts, nullptr);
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
