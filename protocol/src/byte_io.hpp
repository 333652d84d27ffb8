// Little-endian, bounds-checked byte cursors for the wire format. A cursor that runs past its
// end sets `ok = false` and writes/reads nothing more, so callers check once at the end.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

namespace hybridcell::protocol::detail {

class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) : out_(out) {}

  void u8(std::uint8_t v) {
    if (!room(1)) return;
    out_[pos_++] = v;
  }
  void u16(std::uint16_t v) { uint_le(v, 2); }
  void u32(std::uint32_t v) { uint_le(v, 4); }
  void u64(std::uint64_t v) { uint_le(v, 8); }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void zeros(std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) u8(0);
  }

  std::size_t pos() const { return pos_; }
  bool ok() const { return ok_; }

 private:
  bool room(std::size_t n) {
    if (!ok_ || out_.size() - pos_ < n) {
      ok_ = false;
      return false;
    }
    return true;
  }
  void uint_le(std::uint64_t v, std::size_t n) {
    if (!room(n)) return;
    for (std::size_t i = 0; i < n; ++i) {
      out_[pos_++] = static_cast<std::uint8_t>(v >> (8 * i));
    }
  }

  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}

  std::uint8_t u8() { return static_cast<std::uint8_t>(uint_le(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(uint_le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(uint_le(4)); }
  std::uint64_t u64() { return uint_le(8); }
  float f32() { return std::bit_cast<float>(u32()); }
  // Reserved bytes: consumed, and the reader fails unless every one of them is zero, so a
  // frame cannot carry unchecked data (or a future field an older receiver would misread).
  void reserved(std::size_t n) {
    if (!room(n)) return;
    for (std::size_t i = 0; i < n; ++i) {
      if (in_[pos_ + i] != 0) ok_ = false;
    }
    pos_ += n;
  }

  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return in_.size() - pos_; }
  bool ok() const { return ok_; }

 private:
  bool room(std::size_t n) {
    if (!ok_ || in_.size() - pos_ < n) {
      ok_ = false;
      return false;
    }
    return true;
  }
  std::uint64_t uint_le(std::size_t n) {
    if (!room(n)) return 0;
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) {
      v |= static_cast<std::uint64_t>(in_[pos_++]) << (8 * i);
    }
    return v;
  }

  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace hybridcell::protocol::detail
