// Measures encode + decode + check time per HumanSpheres frame at full capacity
// (4 humans x 32 spheres), with the CRC-only channel and with HMAC-SHA256.
//
// bench_protocol [--frames N] [--json]     last line with --json: one JSON object
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "demo_common.hpp"
#include "hybridcell/protocol/checker.hpp"

using namespace hybridcell::protocol;
using namespace hybridcell::protocol::tools;

namespace {

std::uint64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000u +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

struct Result {
  std::uint64_t median_ns = 0, p99_ns = 0, max_ns = 0;
  std::size_t frame_bytes = 0;
  long rejected = 0;
};

Result run(long frames, const Key& key) {
  HumanSpheres msg = sample_spheres(4, 32, 1);
  CheckerConfig cc;
  cc.expected_source_id = kHostId;
  cc.own_id = kSafetyId;
  cc.key = key;
  cc.max_age_us = ~0ull / 4;  // timing only: the synthetic timestamps are not aged
  ReceiverChecker checker(cc);
  FrameHeader h;
  h.source_id = kHostId;
  h.destination_id = kSafetyId;
  h.connection_id = 0x1234;
  std::vector<std::uint8_t> buf(kMaxFrameSize);
  static Frame out;  // ~2.6 kB; static keeps it off the measured stack frames
  std::vector<std::uint64_t> t(static_cast<std::size_t>(frames));
  Result r;
  for (long i = 0; i < frames; ++i) {
    h.sequence = static_cast<std::uint32_t>(i + 1);
    h.timestamp_us = 1'000'000 + static_cast<std::uint64_t>(i);
    // Captured 1 ms before it is sent: the checker refuses a capture later than the send time
    // (+1 ms) or more than 250 ms before it (protocol v2, issue 18), so a bench frame without a
    // plausible capture time measured the rejection path only.
    msg.capture_time_us = h.timestamp_us - 1000;
    std::size_t n = 0;
    const std::uint64_t t0 = now_ns();
    const DecodeStatus es = encode(h, msg, key, buf, &n);
    const Verdict v = checker.check(std::span(buf.data(), n), h.timestamp_us + 100, &out);
    const std::uint64_t t1 = now_ns();
    if (es != DecodeStatus::kOk || v != Verdict::kAccept) ++r.rejected;
    t[static_cast<std::size_t>(i)] = t1 - t0;
    r.frame_bytes = n;
  }
  std::sort(t.begin(), t.end());
  r.median_ns = t[t.size() / 2];
  r.p99_ns = t[t.size() * 99 / 100];
  r.max_ns = t.back();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const long frames = arg_long(argc, argv, "--frames", 200'000);
  if (frames <= 0) {
    std::fprintf(stderr, "error: --frames must be positive\n");
    return 2;
  }
  Key key;
  key.present = true;
  for (std::size_t i = 0; i < key.bytes.size(); ++i) key.bytes[i] = static_cast<std::uint8_t>(i);
  const Result crc = run(frames, Key{});
  const Result mac = run(frames, key);
  std::printf("HumanSpheres full capacity (4 x 32 spheres), %ld frames each\n", frames);
  std::printf("  CRC-32C only: %zu bytes, median %llu ns, p99 %llu ns, max %llu ns\n",
              crc.frame_bytes, static_cast<unsigned long long>(crc.median_ns),
              static_cast<unsigned long long>(crc.p99_ns),
              static_cast<unsigned long long>(crc.max_ns));
  std::printf("  + HMAC-SHA256: %zu bytes, median %llu ns, p99 %llu ns, max %llu ns\n",
              mac.frame_bytes, static_cast<unsigned long long>(mac.median_ns),
              static_cast<unsigned long long>(mac.p99_ns),
              static_cast<unsigned long long>(mac.max_ns));
  if (crc.rejected != 0 || mac.rejected != 0) {
    std::fprintf(stderr, "error: %ld + %ld frames were rejected\n", crc.rejected, mac.rejected);
    return 1;
  }
  if (has_flag(argc, argv, "--json")) {
    std::printf(
        "{\"frames\":%ld,\"frame_bytes\":%zu,\"median_ns\":%llu,\"p99_ns\":%llu,\"max_ns\":%llu,"
        "\"hmac_median_ns\":%llu,\"hmac_p99_ns\":%llu,\"hmac_max_ns\":%llu}\n",
        frames, mac.frame_bytes, static_cast<unsigned long long>(crc.median_ns),
        static_cast<unsigned long long>(crc.p99_ns), static_cast<unsigned long long>(crc.max_ns),
        static_cast<unsigned long long>(mac.median_ns),
        static_cast<unsigned long long>(mac.p99_ns), static_cast<unsigned long long>(mac.max_ns));
  }
  return 0;
}
