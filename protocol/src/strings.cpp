#include "hybridcell/protocol/checker.hpp"
#include "hybridcell/protocol/frame.hpp"
#include "hybridcell/protocol/udp.hpp"

namespace hybridcell::protocol {

const char* to_string(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kTooShort: return "too short";
    case DecodeStatus::kBadMagic: return "bad magic";
    case DecodeStatus::kBadVersion: return "bad version";
    case DecodeStatus::kBadType: return "unknown message type";
    case DecodeStatus::kLengthMismatch: return "length mismatch";
    case DecodeStatus::kBadCrc: return "bad CRC-32C";
    case DecodeStatus::kMissingTag: return "missing HMAC tag";
    case DecodeStatus::kBadTag: return "bad HMAC tag";
    case DecodeStatus::kUnexpectedTag: return "unexpected HMAC tag";
    case DecodeStatus::kMalformedPayload: return "malformed payload";
    case DecodeStatus::kBufferTooSmall: return "buffer too small";
    case DecodeStatus::kInvalidMessage: return "invalid message";
  }
  return "?";
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kAccept: return "accept";
    case Verdict::kCorrupt: return "corrupt";
    case Verdict::kWrongVersion: return "wrong version";
    case Verdict::kWrongConnection: return "wrong connection";
    case Verdict::kForged: return "forged";
    case Verdict::kRepeated: return "repeated";
    case Verdict::kOld: return "old sequence";
    case Verdict::kTooOld: return "too old";
    case Verdict::kFromFuture: return "from the future";
    case Verdict::kOutOfRange: return "out of range";
    case Verdict::kWrongType: return "wrong type";
    case Verdict::kSequenceJump: return "sequence jump";
    case Verdict::kWrongSession: return "wrong session";
    case Verdict::kStaleCapture: return "stale capture";
  }
  return "?";
}

const char* to_string(UdpStatus s) {
  switch (s) {
    case UdpStatus::kOk: return "ok";
    case UdpStatus::kWouldBlock: return "would block";
    case UdpStatus::kBadAddress: return "bad address";
    case UdpStatus::kSocketError: return "socket error";
    case UdpStatus::kTruncated: return "truncated datagram";
    case UdpStatus::kForeignSender: return "foreign sender";
    case UdpStatus::kNotOpen: return "not open";
  }
  return "?";
}

}  // namespace hybridcell::protocol
