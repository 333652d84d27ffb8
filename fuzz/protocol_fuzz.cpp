// libFuzzer target: arbitrary bytes through the decoder and the receiver checker, keyed and
// unkeyed. Whatever is accepted must re-encode to exactly the bytes received: so no accepted
// frame carries a byte the receiver did not check (a non-zero reserved byte, a payload longer
// or shorter than its type, issue 18 defect 3), and the re-encoding is accepted again.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "hybridcell/protocol/checker.hpp"

using namespace hybridcell::protocol;

namespace {

CheckerConfig config(bool keyed) {
  CheckerConfig c;
  c.expected_source_id = 1;
  c.own_id = 2;
  c.max_age_us = ~0ull / 4;
  c.max_future_us = ~0ull / 4;
  if (keyed) {
    c.key.present = true;
    for (std::size_t i = 0; i < c.key.bytes.size(); ++i) c.key.bytes[i] = static_cast<std::uint8_t>(i);
  }
  return c;
}

// Random bytes almost never carry a valid CRC, so a second pass repairs the length field and
// the CRC to let the fuzzer reach the header, payload and value checks behind them.
std::vector<std::uint8_t> with_valid_crc(const std::uint8_t* data, std::size_t size) {
  std::vector<std::uint8_t> f(data, data + size);
  if (f.size() < kHeaderSize + kCrcSize || f.size() - kHeaderSize - kCrcSize > 0xFFFF) return f;
  const std::size_t len = f.size() - kHeaderSize - kCrcSize;
  f[28] = static_cast<std::uint8_t>(len);  // payload length, header offset 28
  f[29] = static_cast<std::uint8_t>(len >> 8);
  f[30] = 0;  // no tag
  const std::uint32_t c = crc32c({f.data(), kHeaderSize + len});
  for (int i = 0; i < 4; ++i) f[kHeaderSize + len + i] = static_cast<std::uint8_t>(c >> (8 * i));
  return f;
}

void check_one(const std::uint8_t* data, std::size_t size);

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  check_one(data, size);
  const std::vector<std::uint8_t> repaired = with_valid_crc(data, size);
  check_one(repaired.data(), repaired.size());
  return 0;
}

namespace {

void check_one(const std::uint8_t* data, std::size_t size) {
  static Frame frame;
  for (bool keyed : {false, true}) {
    ReceiverChecker checker(config(keyed));
    const CheckerConfig cfg = config(keyed);
    if (checker.check({data, size}, 1000, &frame) != Verdict::kAccept) continue;
    std::vector<std::uint8_t> out(kMaxFrameSize);
    std::size_t n = 0;
    if (encode(frame.header, frame.payload, cfg.key, out, &n) != DecodeStatus::kOk) __builtin_trap();
    if (n != size || std::memcmp(out.data(), data, n) != 0) __builtin_trap();
    ReceiverChecker again(cfg);
    if (again.check({out.data(), n}, 1000, &frame) != Verdict::kAccept) __builtin_trap();
  }
}

}  // namespace
