#include "hybridcell/protocol/frame.hpp"

#include <sodium.h>

#include "byte_io.hpp"
#include "codec.hpp"

namespace hybridcell::protocol {
namespace {

constexpr std::size_t kPayloadLengthOffset = 28;
constexpr std::size_t kFlagsOffset = 30;

void hmac(const Key& key, std::span<const std::uint8_t> data, std::uint8_t* tag) {
  // crypto_auth_hmacsha256 keeps its state on the stack; libsodium does not allocate here.
  crypto_auth_hmacsha256_state st;
  crypto_auth_hmacsha256_init(&st, key.bytes.data(), key.bytes.size());
  crypto_auth_hmacsha256_update(&st, data.data(), data.size());
  crypto_auth_hmacsha256_final(&st, tag);
}

bool valid_type(std::uint8_t t) { return t >= 1 && t <= 4; }

}  // namespace

DecodeStatus encode(const FrameHeader& header, const Payload& payload, const Key& key,
                    std::span<std::uint8_t> out, std::size_t* written) {
  *written = 0;
  if (out.size() < kHeaderSize + kCrcSize) return DecodeStatus::kBufferTooSmall;
  // The payload goes first so its length is known when the header is written.
  detail::Writer pw(out.subspan(kHeaderSize));
  if (!detail::encode_payload(payload, pw)) return DecodeStatus::kInvalidMessage;
  const std::size_t tail = kCrcSize + (key.present ? kTagSize : 0);
  if (!pw.ok() || out.size() - kHeaderSize - pw.pos() < tail) return DecodeStatus::kBufferTooSmall;
  const std::size_t payload_len = pw.pos();

  detail::Writer w(out);
  w.u16(kMagic);
  w.u8(header.version);
  w.u8(static_cast<std::uint8_t>(detail::type_of(payload)));
  w.u16(header.source_id);
  w.u16(header.destination_id);
  w.u64(header.connection_id);
  w.u32(header.sequence);
  w.u64(header.timestamp_us);
  w.u16(static_cast<std::uint16_t>(payload_len));
  w.u8(key.present ? kFlagTag : 0);
  w.u8(0);
  w.u64(header.echo_connection_id);

  const std::size_t crc_at = kHeaderSize + payload_len;
  const std::uint32_t crc = crc32c(out.first(crc_at));
  detail::Writer cw(out.subspan(crc_at));
  cw.u32(crc);
  std::size_t total = crc_at + kCrcSize;
  if (key.present) {
    hmac(key, out.first(total), out.data() + total);
    total += kTagSize;
  }
  *written = total;
  return DecodeStatus::kOk;
}

DecodeStatus decode(std::span<const std::uint8_t> data, const Key& key, Frame* out) {
  if (data.size() < kHeaderSize + kCrcSize) return DecodeStatus::kTooShort;
  const std::size_t payload_len =
      data[kPayloadLengthOffset] | (std::size_t{data[kPayloadLengthOffset + 1]} << 8);
  const std::uint8_t flags = data[kFlagsOffset];
  const bool has_tag = (flags & kFlagTag) != 0;
  // Everything after this point lies inside the declared length, so no read can overrun.
  if (payload_len > kMaxPayloadSize ||
      data.size() != kHeaderSize + payload_len + kCrcSize + (has_tag ? kTagSize : 0)) {
    return DecodeStatus::kLengthMismatch;
  }
  const std::size_t crc_at = kHeaderSize + payload_len;
  detail::Reader cr(data.subspan(crc_at, kCrcSize));
  if (cr.u32() != crc32c(data.first(crc_at))) return DecodeStatus::kBadCrc;

  detail::Reader r(data.first(kHeaderSize));
  if (r.u16() != kMagic) return DecodeStatus::kBadMagic;
  FrameHeader& h = out->header;
  h.version = r.u8();
  if (h.version != kVersion) return DecodeStatus::kBadVersion;
  const std::uint8_t type = r.u8();
  if (!valid_type(type)) return DecodeStatus::kBadType;
  h.type = static_cast<MsgType>(type);
  h.source_id = r.u16();
  h.destination_id = r.u16();
  h.connection_id = r.u64();
  h.sequence = r.u32();
  h.timestamp_us = r.u64();
  h.payload_length = r.u16();
  h.flags = r.u8();
  if ((flags & ~kFlagTag) != 0 || r.u8() != 0) return DecodeStatus::kMalformedPayload;
  h.echo_connection_id = r.u64();

  if (key.present && !has_tag) return DecodeStatus::kMissingTag;
  if (!key.present && has_tag) return DecodeStatus::kUnexpectedTag;
  if (key.present) {
    std::uint8_t tag[kTagSize];
    hmac(key, data.first(crc_at + kCrcSize), tag);
    if (sodium_memcmp(tag, data.data() + crc_at + kCrcSize, kTagSize) != 0) {
      return DecodeStatus::kBadTag;
    }
  }
  if (!detail::decode_payload(h.type, data.subspan(kHeaderSize, payload_len), &out->payload)) {
    return DecodeStatus::kMalformedPayload;
  }
  return DecodeStatus::kOk;
}

}  // namespace hybridcell::protocol
