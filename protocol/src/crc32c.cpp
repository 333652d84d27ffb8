#include <array>
#include <cstdint>
#include <cstring>
#include <span>

#include "hybridcell/protocol/frame.hpp"

namespace hybridcell::protocol {
namespace {

// Reflected Castagnoli polynomial 0x1EDC6F41; a 256-entry table built at compile time keeps the
// per-frame cost at one lookup per byte with no start-up work.
constexpr std::uint32_t kPolyReflected = 0x82F63B78u;

constexpr std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) {
      c = (c & 1u) != 0 ? (c >> 1) ^ kPolyReflected : c >> 1;
    }
    t[i] = c;
  }
  return t;
}

constexpr std::array<std::uint32_t, 256> kTable = make_table();

std::uint32_t crc_table(std::uint32_t c, std::span<const std::uint8_t> data) {
  for (std::uint8_t b : data) {
    c = kTable[(c ^ b) & 0xFFu] ^ (c >> 8);
  }
  return c;
}

#if defined(__x86_64__)
// SSE4.2's crc32 instruction computes exactly CRC-32C, 8 bytes per instruction: a full
// HumanSpheres frame costs ~0.3 µs instead of ~3 µs with the table.
__attribute__((target("sse4.2"))) std::uint32_t crc_sse42(std::uint32_t c,
                                                          std::span<const std::uint8_t> data) {
  const std::uint8_t* p = data.data();
  std::size_t n = data.size();
  std::uint64_t c64 = c;
  while (n >= 8) {
    std::uint64_t word = 0;
    std::memcpy(&word, p, 8);
    c64 = __builtin_ia32_crc32di(c64, word);
    p += 8;
    n -= 8;
  }
  c = static_cast<std::uint32_t>(c64);
  while (n > 0) {
    c = __builtin_ia32_crc32qi(c, *p);
    ++p;
    --n;
  }
  return c;
}

const bool have_sse42 = __builtin_cpu_supports("sse4.2");
#endif

}  // namespace

std::uint32_t crc32c(std::span<const std::uint8_t> data) {
#if defined(__x86_64__)
  if (have_sse42) return crc_sse42(0xFFFFFFFFu, data) ^ 0xFFFFFFFFu;
#endif
  return crc_table(0xFFFFFFFFu, data) ^ 0xFFFFFFFFu;
}

std::uint32_t crc32c_portable(std::span<const std::uint8_t> data) {
  return crc_table(0xFFFFFFFFu, data) ^ 0xFFFFFFFFu;
}

}  // namespace hybridcell::protocol
