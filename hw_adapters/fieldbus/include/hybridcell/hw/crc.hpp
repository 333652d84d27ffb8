// Checksums of the fieldbus maps (docs/fieldbus.md). Both are table-free bitwise loops: a
// command block is at most 8 bytes, so the loop costs well under a microsecond and needs no
// static table. Pure functions; no allocation; safe from any thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace hybridcell::hw {

// CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection, no final xor.
// Check value: crc16_ccitt("123456789") == 0x29B1. An all-zero block never yields 0.
[[nodiscard]] constexpr std::uint16_t crc16_ccitt(std::span<const std::uint8_t> bytes) {
  std::uint16_t crc = 0xFFFF;
  for (std::uint8_t b : bytes) {
    crc = static_cast<std::uint16_t>(crc ^ (static_cast<std::uint16_t>(b) << 8));
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000U) != 0 ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021U)
                                 : static_cast<std::uint16_t>(crc << 1);
    }
  }
  return crc;
}

// CRC-8/AUTOSAR (as the AUTOSAR E2E profiles use): poly 0x2F, init 0xFF, final xor 0xFF.
// Check value: crc8_autosar("123456789") == 0xDF.
[[nodiscard]] constexpr std::uint8_t crc8_autosar(std::span<const std::uint8_t> bytes) {
  std::uint8_t crc = 0xFF;
  for (std::uint8_t b : bytes) {
    crc = static_cast<std::uint8_t>(crc ^ b);
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x80U) != 0 ? static_cast<std::uint8_t>((crc << 1) ^ 0x2FU)
                               : static_cast<std::uint8_t>(crc << 1);
    }
  }
  return static_cast<std::uint8_t>(crc ^ 0xFF);
}

}  // namespace hybridcell::hw
