// Framing of the host <-> safety_mcu black channel: encode a message into a caller buffer,
// decode a buffer into caller-owned structs. Byte layout: docs/protocol.md.
//
// Neither function allocates, throws or reads past `len`. Cost is linear in the frame size
// (about 2.4 kB at full HumanSpheres capacity), plus one HMAC-SHA256 when a key is given.
#pragma once

#include <cstddef>
#include <array>
#include <cstdint>
#include <span>
#include <variant>

#include "hybridcell/protocol/messages.hpp"

namespace hybridcell::protocol {

inline constexpr std::uint16_t kMagic = 0x4348;  // "HC" on the wire
// Version 2 added the echo connection id (session binding against replay across a restart).
inline constexpr std::uint8_t kVersion = 2;
inline constexpr std::size_t kHeaderSize = 40;
inline constexpr std::size_t kCrcSize = 4;
inline constexpr std::size_t kTagSize = 32;
inline constexpr std::uint8_t kFlagTag = 0x01;  // an HMAC-SHA256 tag follows the CRC
// Payload sizes (bytes) as laid out in docs/protocol.md.
inline constexpr std::size_t kHeartbeatSize = 12;
inline constexpr std::size_t kSafetyStatusSize = 48;
inline constexpr std::size_t kSpheresHeaderSize = 12;
inline constexpr std::size_t kHumanHeaderSize = 4;
inline constexpr std::size_t kSphereSize = 17;
inline constexpr std::size_t kPlanHeaderSize = 16;
inline constexpr std::size_t kMaxSpheresPayload =
    kSpheresHeaderSize + kMaxHumans * (kHumanHeaderSize + kMaxSpheresPerHuman * kSphereSize);
inline constexpr std::size_t kPayloadCapsuleSize = 28;  // 7 float32
inline constexpr std::size_t kMaxPlanPayload = kPlanHeaderSize + kMaxWaypoints * (4 + 4 * kMaxJoints) +
                                               kMaxPayloadCapsules * kPayloadCapsuleSize;
// Largest payload of any message at full capacity (HumanSpheres: 2204 bytes), and the largest frame.
inline constexpr std::size_t kMaxPayloadSize =
    kMaxSpheresPayload > kMaxPlanPayload ? kMaxSpheresPayload : kMaxPlanPayload;
inline constexpr std::size_t kMaxFrameSize = kHeaderSize + kMaxPayloadSize + kCrcSize + kTagSize;

// A 32-byte pre-shared key. `present == false` means the channel is unauthenticated
// (CRC only), which configuration must allow explicitly.
struct Key {
  bool present = false;
  std::array<std::uint8_t, 32> bytes{};
};

struct FrameHeader {
  std::uint8_t version = kVersion;
  MsgType type = MsgType::kHeartbeat;
  std::uint16_t source_id = 0;
  std::uint16_t destination_id = 0;
  // The sender's session nonce: random, never 0, chosen afresh at every process start.
  std::uint64_t connection_id = 0;
  std::uint32_t sequence = 0;       // strictly increasing per connection, starts at 1
  std::uint64_t timestamp_us = 0;   // sender's send time in the common time base
  std::uint16_t payload_length = 0; // filled in by encode
  std::uint8_t flags = 0;           // filled in by encode
  // The connection id the sender last accepted from the receiver (0: none yet). A receiver
  // that binds its session (CheckerConfig::own_connection_id) takes only frames echoing its
  // own current id, so frames recorded before its restart, or sent to another receiver, fail.
  std::uint64_t echo_connection_id = 0;
};

using Payload = std::variant<Heartbeat, HumanSpheres, RobotPlan, SafetyStatus>;

struct Frame {
  FrameHeader header;
  Payload payload;
};

// Decoding outcome. Each kind of bad frame has its own value so the checker can count it.
enum class DecodeStatus : std::uint8_t {
  kOk = 0,
  kTooShort,          // shorter than header + CRC
  kBadMagic,
  kBadVersion,
  kBadType,           // unknown message type
  kLengthMismatch,    // payload_length disagrees with the datagram size
  kBadCrc,
  kMissingTag,        // key configured, frame carries no tag
  kBadTag,            // HMAC does not verify (forged or corrupted)
  kUnexpectedTag,     // no key configured, frame carries a tag
  kMalformedPayload,  // counts beyond capacity or inconsistent with payload_length
  kBufferTooSmall,    // encode only: `out` cannot hold the frame
  kInvalidMessage,    // encode only: counts beyond capacity
};
inline constexpr std::size_t kDecodeStatusCount = 13;

const char* to_string(DecodeStatus s);

// Writes the frame for `header` (type taken from `payload`) and `payload` into `out`.
// Returns kOk and sets `*written`, or kBufferTooSmall / kInvalidMessage (nothing usable written).
[[nodiscard]] DecodeStatus encode(const FrameHeader& header, const Payload& payload,
                                  const Key& key, std::span<std::uint8_t> out,
                                  std::size_t* written);

// Parses `data` into `*out`. Checks structure, CRC-32C and (with a key) the tag; it does not
// check sequence, time or value ranges: that is ReceiverChecker's job.
[[nodiscard]] DecodeStatus decode(std::span<const std::uint8_t> data, const Key& key, Frame* out);

// CRC-32C (Castagnoli, reflected, init and xorout 0xFFFFFFFF), check value 0xE3069283.
// Uses the SSE4.2 crc32 instruction where the CPU has it, else a table; both give the same value.
std::uint32_t crc32c(std::span<const std::uint8_t> data);
std::uint32_t crc32c_portable(std::span<const std::uint8_t> data);  // table only, for tests

}  // namespace hybridcell::protocol
