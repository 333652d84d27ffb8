// Little-endian encoding of MCAP's primitive fields and records (spec "Serialization"):
// integers little-endian, String = uint32 length + UTF-8 bytes, Map and Array = uint32 byte
// length + entries, a record = uint8 opcode + uint64 content length + content.
#pragma once

#include <cstdint>
#include <map>
#include <string_view>
#include <vector>

namespace hybridcell::recording::mcap {

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

inline constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

// Appends fields to a byte vector; begin()/end() wrap them in a record.
class Encoder {
 public:
  explicit Encoder(std::vector<std::uint8_t>* out) : out_(out) {}
  void u8(std::uint8_t v) { out_->push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void raw(std::string_view bytes) { out_->insert(out_->end(), bytes.begin(), bytes.end()); }
  void str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s);
  }
  // A record of `op` whose content is what is appended until end_record().
  void begin_record(std::uint8_t op) {
    u8(op);
    record_at_ = out_->size();
    u64(0);
  }
  void end_record() { patch64(record_at_, out_->size() - record_at_ - 8); }
  // Map<uint16, uint64> (channel id -> offset or count): prefix, then the pairs in key order.
  void channel_map(const std::map<std::uint16_t, std::uint64_t>& m) {
    const std::size_t at = begin_prefix();
    for (const auto& [channel, value] : m) {
      u16(channel);
      u64(value);
    }
    end_prefix(at);
  }
  // A uint32 byte-length prefix (Map, Array) patched by end_prefix() with what follows it.
  [[nodiscard]] std::size_t begin_prefix() {
    const std::size_t at = out_->size();
    u32(0);
    return at;
  }
  void end_prefix(std::size_t at) {
    const auto n = static_cast<std::uint32_t>(out_->size() - at - 4);
    for (int i = 0; i < 4; ++i)
      (*out_)[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(n >> (8 * i));
  }

 private:
  void le(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_->push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void patch64(std::size_t at, std::uint64_t v) {
    for (int i = 0; i < 8; ++i)
      (*out_)[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::vector<std::uint8_t>* out_;
  std::size_t record_at_ = 0;
};

}  // namespace hybridcell::recording::mcap
