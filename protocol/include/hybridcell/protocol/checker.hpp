// Receiver-side checks of the black channel (IEC 61784-3 error types): corruption, repetition,
// loss, insertion, wrong sequence, delay, masquerade. Given a datagram and the receive time it
// accepts the frame or names the reason for rejecting it, and counts every reason.
//
// One checker per expected peer. No allocation, no exceptions, O(frame size) per call.
// Not thread-safe: call from the cyclic thread only.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "hybridcell/protocol/frame.hpp"

namespace hybridcell::protocol {

enum class Verdict : std::uint8_t {
  kAccept = 0,
  kCorrupt,          // too short, bad magic, bad CRC, length or payload structure wrong
  kWrongVersion,
  kWrongConnection,  // another connection id while the current one is alive
  kForged,           // missing or bad HMAC tag, or wrong source/destination id
  kRepeated,         // same sequence number as the last accepted
  kOld,              // lower sequence number than the last accepted (reordered or replayed)
  kTooOld,           // source timestamp older than max_age_us at receive time
  kFromFuture,       // source timestamp ahead of receive time by more than max_future_us
  kOutOfRange,       // a value is non-finite or outside its plausible range
  kWrongType,        // a message type this receiver does not take
  kSequenceJump,     // sequence number ahead by more than max_sequence_gap (inserted frame)
  kWrongSession,     // echo connection id is not this receiver's current one (replay across a
                     // restart, or a frame meant for another receiver)
  kStaleCapture,     // HumanSpheres captured longer before the send than max_capture_latency_us:
                     // honest but useless data (a stalled sensor path), not a channel fault
};
inline constexpr std::size_t kVerdictCount = 14;

const char* to_string(Verdict v);

struct CheckerConfig {
  std::uint16_t expected_source_id = 0;
  std::uint16_t own_id = 0;
  Key key;                                  // key.present == false: CRC-only channel
  std::uint64_t max_age_us = 50'000;        // send-to-receive delay beyond this is "too old"
  std::uint64_t max_future_us = 5'000;      // tolerated clock skew into the future
  std::uint64_t reconnect_after_us = 500'000;  // silence after which a new connection id is adopted
  // Session binding: non-zero, every frame must echo this id (this receiver's own random
  // connection id of this process start) or it is kWrongSession. 0: not enforced (the host,
  // which would otherwise deadlock with safety_mcu learning its id).
  std::uint64_t own_connection_id = 0;
  // HumanSpheres capture time against the frame's own timestamp (the send time): a capture
  // later than the send by more than max_capture_lead_us is kOutOfRange, one earlier by more
  // than max_capture_latency_us is kStaleCapture. Both limits inclusive (equal is accepted).
  std::uint64_t max_capture_lead_us = 1'000;
  std::uint64_t max_capture_latency_us = 250'000;
  std::uint32_t max_sequence_gap = 1000;     // a larger forward jump is not a plausible loss
  std::uint32_t accepted_types = 0xFFFFFFFF;   // bit (1 << type) set: type is accepted
  float max_abs_coordinate_m = 20.0F;       // sphere centres beyond this are absurd
  float max_sphere_radius_m = 1.0F;         // a single body sphere larger than this is absurd
  float max_abs_joint_rad = 4.0F * 3.14159265F;
  std::uint32_t max_plan_duration_us = 30'000'000;
  float max_payload_extent_m = 2.0F;  // payload capsule points beyond this from the flange: absurd
};

struct CheckerCounters {
  std::array<std::uint32_t, kVerdictCount> by_verdict{};  // index: Verdict
  std::array<std::uint32_t, kDecodeStatusCount> by_decode{};  // index: DecodeStatus
  std::uint32_t lost = 0;         // sequence gaps among accepted frames
  std::uint32_t reconnects = 0;   // new connection ids adopted
};

class ReceiverChecker {
 public:
  explicit ReceiverChecker(const CheckerConfig& config);

  // Decodes and checks one datagram received at `now_us` (common time base). On kAccept `*out`
  // holds the frame; on any other verdict `*out` is unspecified and must not be used.
  [[nodiscard]] Verdict check(std::span<const std::uint8_t> datagram, std::uint64_t now_us,
                              Frame* out);

  const CheckerCounters& counters() const { return counters_; }
  std::uint32_t last_sequence() const { return last_seq_; }
  std::uint64_t connection_id() const { return connection_id_; }
  bool has_connection() const { return has_connection_; }

 private:
  Verdict check_session(const FrameHeader& h, std::uint64_t now_us);
  Verdict check_values(const FrameHeader& h, const Payload& p) const;

  CheckerConfig config_;
  CheckerCounters counters_;
  bool has_connection_ = false;
  std::uint64_t connection_id_ = 0;
  std::uint32_t last_seq_ = 0;
  std::uint64_t last_accept_us_ = 0;
};

}  // namespace hybridcell::protocol
