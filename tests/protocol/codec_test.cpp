#include <cmath>
#include <cstring>
#include <variant>
#include <vector>

#include "hybridcell/protocol/frame.hpp"
#include "test_messages.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::protocol;
using namespace hybridcell::protocol::test;

namespace {

std::vector<std::uint8_t> encoded(const Payload& p, const Key& key = Key{}) {
  std::vector<std::uint8_t> buf(kMaxFrameSize);
  std::size_t n = 0;
  CHECK(encode(header(5, 1000), p, key, buf, &n) == DecodeStatus::kOk);
  buf.resize(n);
  return buf;
}

bool same(const HumanSpheres& a, const HumanSpheres& b) {
  if (a.capture_time_us != b.capture_time_us || a.human_count != b.human_count ||
      a.tracking_uncertainty_mm != b.tracking_uncertainty_mm)
    return false;
  for (std::size_t h = 0; h < a.human_count; ++h) {
    const Human& x = a.humans[h];
    const Human& y = b.humans[h];
    if (x.id != y.id || x.state != y.state || x.sphere_count != y.sphere_count) return false;
    for (std::size_t s = 0; s < x.sphere_count; ++s) {
      const Sphere& p = x.spheres[s];
      const Sphere& q = y.spheres[s];
      if (p.x != q.x || p.y != q.y || p.z != q.z || p.radius != q.radius || p.quality != q.quality)
        return false;
    }
  }
  return true;
}

bool same(const RobotPlan& a, const RobotPlan& b) {
  if (a.plan_id != b.plan_id || a.start_time_us != b.start_time_us ||
      a.joint_count != b.joint_count || a.waypoint_count != b.waypoint_count)
    return false;
  for (std::size_t i = 0; i < a.waypoint_count; ++i) {
    if (a.waypoints[i].t_offset_us != b.waypoints[i].t_offset_us) return false;
    for (std::size_t j = 0; j < a.joint_count; ++j)
      if (a.waypoints[i].q[j] != b.waypoints[i].q[j]) return false;
  }
  return true;
}

void check_spheres_round_trip(int humans, int per_human, const Key& key) {
  const HumanSpheres m = spheres(humans, per_human);
  const auto buf = encoded(m, key);
  Frame f;
  CHECK(decode(buf, key, &f) == DecodeStatus::kOk);
  CHECK(f.header.type == MsgType::kHumanSpheres);
  LONGS_EQUAL(5, f.header.sequence);
  CHECK(same(m, std::get<HumanSpheres>(f.payload)));
}

}  // namespace

TEST_GROUP(Codec){};

TEST(Codec, Crc32cMatchesTheStandardCheckValue) {
  const char* s = "123456789";
  const auto* p = reinterpret_cast<const std::uint8_t*>(s);
  UNSIGNED_LONGS_EQUAL(0xE3069283u, crc32c({p, 9}));
  UNSIGNED_LONGS_EQUAL(0xE3069283u, crc32c_portable({p, 9}));
}

TEST(Codec, HardwareAndTableCrcAgreeOnEveryLengthUpToAFullFrame) {
  std::vector<std::uint8_t> data(kMaxFrameSize);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 31 + 7);
  for (std::size_t n = 0; n <= data.size(); n += 13) {
    UNSIGNED_LONGS_EQUAL(crc32c_portable({data.data(), n}), crc32c({data.data(), n}));
  }
}

TEST(Codec, HumanSpheresRoundTripEmptyTypicalAndFull) {
  check_spheres_round_trip(0, 0, Key{});
  check_spheres_round_trip(2, 21, Key{});
  check_spheres_round_trip(4, 32, Key{});
}

TEST(Codec, TheTrackingUncertaintyTravelsInBytesNineAndTenOfTheSpheresPayload) {
  HumanSpheres m = spheres(1, 2);
  m.tracking_uncertainty_mm = 0x1234;
  const auto buf = encoded(m);
  LONGS_EQUAL(0x34, buf[kHeaderSize + 9]);  // little-endian, docs/protocol.md
  LONGS_EQUAL(0x12, buf[kHeaderSize + 10]);
  LONGS_EQUAL(0, buf[kHeaderSize + 11]);
  Frame f;
  CHECK(decode(buf, Key{}, &f) == DecodeStatus::kOk);
  LONGS_EQUAL(0x1234, std::get<HumanSpheres>(f.payload).tracking_uncertainty_mm);
}

TEST(Codec, HumanSpheresRoundTripWithHmacTag) {
  check_spheres_round_trip(4, 32, test_key());
}

TEST(Codec, FullHumanSpheresFrameHasTheDocumentedSize) {
  LONGS_EQUAL(kHeaderSize + 2204 + kCrcSize, encoded(spheres(4, 32)).size());
  LONGS_EQUAL(kMaxFrameSize, encoded(spheres(4, 32), test_key()).size());
}

TEST(Codec, RobotPlanRoundTripEmptyTypicalAndFull) {
  for (auto [j, w] : {std::pair{0, 0}, std::pair{6, 20}, std::pair{7, 64}}) {
    const RobotPlan m = plan(j, w);
    Frame f;
    CHECK(decode(encoded(m), Key{}, &f) == DecodeStatus::kOk);
    CHECK(same(m, std::get<RobotPlan>(f.payload)));
  }
}

TEST(Codec, HeartbeatRoundTrip) {
  Heartbeat hb{0xDEADBEEF, 17, 3};
  Frame f;
  CHECK(decode(encoded(hb), Key{}, &f) == DecodeStatus::kOk);
  const auto& got = std::get<Heartbeat>(f.payload);
  UNSIGNED_LONGS_EQUAL(0xDEADBEEF, got.counter);
  LONGS_EQUAL(17, got.echo_seq);
  LONGS_EQUAL(3, got.sender_state);
}

TEST(Codec, SafetyStatusRoundTrip) {
  const SafetyStatus s = status();
  Frame f;
  CHECK(decode(encoded(s), Key{}, &f) == DecodeStatus::kOk);
  const auto& g = std::get<SafetyStatus>(f.payload);
  CHECK(g.mode == s.mode);
  UNSIGNED_LONGS_EQUAL(s.reasons, g.reasons);
  CHECK(g.min_separation_m == s.min_separation_m);
  CHECK(g.required_separation_m == s.required_separation_m);
  LONGS_EQUAL(s.speed_override_pct, g.speed_override_pct);
  LONGS_EQUAL(s.last_spheres_seq, g.last_spheres_seq);
  LONGS_EQUAL(s.last_plan_seq, g.last_plan_seq);
  UNSIGNED_LONGS_EQUAL(s.fault_flags, g.fault_flags);
  CHECK(g.cycle_count == s.cycle_count);
  LONGS_EQUAL(s.overrun_count, g.overrun_count);
  LONGS_EQUAL(s.rejected_count, g.rejected_count);
  LONGS_EQUAL(s.fieldbus_error_count, g.fieldbus_error_count);
}

TEST(Codec, EncoderRefusesCountsBeyondCapacity) {
  HumanSpheres m = spheres(1, 3);
  m.human_count = kMaxHumans + 1;
  std::vector<std::uint8_t> buf(kMaxFrameSize);
  std::size_t n = 1;
  CHECK(encode(header(1, 1), m, Key{}, buf, &n) == DecodeStatus::kInvalidMessage);
  LONGS_EQUAL(0, n);
  RobotPlan p = plan(3, 3);
  p.joint_count = kMaxJoints + 1;
  CHECK(encode(header(1, 1), p, Key{}, buf, &n) == DecodeStatus::kInvalidMessage);
}

TEST(Codec, EncoderRefusesABufferTooSmallForTheFrame) {
  std::vector<std::uint8_t> buf(100);
  std::size_t n = 0;
  CHECK(encode(header(1, 1), spheres(2, 21), Key{}, buf, &n) == DecodeStatus::kBufferTooSmall);
}

TEST(Codec, EveryCorruptedByteOfACrcFrameIsRejected) {
  const auto good = encoded(spheres(2, 21));
  for (std::size_t i = 0; i < good.size(); ++i) {
    for (std::uint8_t flip : {0x01, 0x80, 0xFF}) {
      auto bad = good;
      bad[i] ^= flip;
      Frame f;
      const DecodeStatus s = decode(bad, Key{}, &f);
      if (s == DecodeStatus::kOk) FAIL(("byte " + std::to_string(i) + " accepted").c_str());
    }
  }
}

TEST(Codec, EveryCorruptedByteOfAnAuthenticatedFrameIsRejected) {
  const Key key = test_key();
  const auto good = encoded(spheres(1, 19), key);
  for (std::size_t i = 0; i < good.size(); ++i) {
    auto bad = good;
    bad[i] ^= 0x04;
    Frame f;
    if (decode(bad, key, &f) == DecodeStatus::kOk)
      FAIL(("byte " + std::to_string(i) + " accepted").c_str());
  }
}

TEST(Codec, EveryTruncationIsRejected) {
  const auto good = encoded(plan(6, 10));
  for (std::size_t n = 0; n < good.size(); ++n) {
    Frame f;
    CHECK(decode({good.data(), n}, Key{}, &f) != DecodeStatus::kOk);
  }
}

TEST(Codec, ShortDatagramIsTooShort) {
  std::uint8_t b[10] = {};
  Frame f;
  CHECK(decode(b, Key{}, &f) == DecodeStatus::kTooShort);
}

TEST(Codec, TrailingGarbageIsALengthMismatch) {
  auto buf = encoded(Heartbeat{});
  buf.push_back(0);
  Frame f;
  CHECK(decode(buf, Key{}, &f) == DecodeStatus::kLengthMismatch);
}

TEST(Codec, FrameWithoutTagIsMissingTagWhenAKeyIsConfigured) {
  Frame f;
  CHECK(decode(encoded(Heartbeat{}), test_key(), &f) == DecodeStatus::kMissingTag);
}

TEST(Codec, FrameWithTagIsUnexpectedWhenNoKeyIsConfigured) {
  Frame f;
  CHECK(decode(encoded(Heartbeat{}, test_key()), Key{}, &f) == DecodeStatus::kUnexpectedTag);
}

TEST(Codec, FrameSignedWithAnotherKeyHasABadTag) {
  Key other = test_key();
  other.bytes[31] ^= 1;
  Frame f;
  CHECK(decode(encoded(Heartbeat{}, other), test_key(), &f) == DecodeStatus::kBadTag);
}

namespace {
// Rewrites the CRC after a deliberate change, so a test reaches the check behind the CRC.
void fix_crc(std::vector<std::uint8_t>& buf) {
  const std::size_t at = buf.size() - kCrcSize;
  const std::uint32_t c = crc32c({buf.data(), at});
  for (int i = 0; i < 4; ++i) buf[at + i] = static_cast<std::uint8_t>(c >> (8 * i));
}
}  // namespace

TEST(Codec, WrongMagicWithValidCrcIsBadMagic) {
  auto buf = encoded(Heartbeat{});
  buf[0] ^= 0xFF;
  fix_crc(buf);
  Frame f;
  CHECK(decode(buf, Key{}, &f) == DecodeStatus::kBadMagic);
}

TEST(Codec, OtherVersionWithValidCrcIsBadVersion) {
  auto buf = encoded(Heartbeat{});
  buf[2] = 9;
  fix_crc(buf);
  Frame f;
  CHECK(decode(buf, Key{}, &f) == DecodeStatus::kBadVersion);
}

TEST(Codec, UnknownTypeWithValidCrcIsBadType) {
  auto buf = encoded(Heartbeat{});
  buf[3] = 77;
  fix_crc(buf);
  Frame f;
  CHECK(decode(buf, Key{}, &f) == DecodeStatus::kBadType);
}

TEST(Codec, SphereCountBeyondCapacityIsMalformed) {
  auto buf = encoded(spheres(1, 2));
  buf[kHeaderSize + 12 + 3] = kMaxSpheresPerHuman + 1;  // first human's sphere_count
  fix_crc(buf);
  Frame f;
  CHECK(decode(buf, Key{}, &f) == DecodeStatus::kMalformedPayload);
}

TEST(Codec, CountsThatDisagreeWithPayloadLengthAreMalformed) {
  auto buf = encoded(spheres(2, 5));
  buf[kHeaderSize + 8] = 1;  // human_count 2 -> 1: bytes left over
  fix_crc(buf);
  Frame f;
  CHECK(decode(buf, Key{}, &f) == DecodeStatus::kMalformedPayload);
  auto buf2 = encoded(spheres(1, 5));
  buf2[kHeaderSize + 8] = 3;  // more humans than bytes
  fix_crc(buf2);
  CHECK(decode(buf2, Key{}, &f) == DecodeStatus::kMalformedPayload);
}

TEST(Codec, NonZeroReservedHeaderBitsAreMalformed) {
  auto buf = encoded(Heartbeat{});
  buf[31] = 1;
  fix_crc(buf);
  Frame f;
  CHECK(decode(buf, Key{}, &f) == DecodeStatus::kMalformedPayload);
}

TEST(Codec, EveryDecodeStatusHasAName) {
  for (std::size_t i = 0; i < kDecodeStatusCount; ++i) {
    STRCMP_CONTAINS("", to_string(static_cast<DecodeStatus>(i)));
    CHECK(std::strcmp("?", to_string(static_cast<DecodeStatus>(i))) != 0);
  }
}

// Issue 18, defect 3: every reserved byte of every payload is checked, not only the header's.
TEST(Codec, EveryNonZeroReservedPayloadByteIsMalformed) {
  struct Case {
    Payload payload;
    std::size_t first, count;  // reserved bytes, offsets within the payload
  };
  const Case cases[] = {
      {Heartbeat{}, 9, 3}, {spheres(1, 2), 11, 1}, {plan(6, 2), 15, 1}, {status(), 2, 2}};
  for (const Case& c : cases) {
    for (std::size_t i = c.first; i < c.first + c.count; ++i) {
      auto buf = encoded(c.payload);
      buf[kHeaderSize + i] = 0x01;
      fix_crc(buf);
      Frame f;
      CHECK(decode(buf, Key{}, &f) == DecodeStatus::kMalformedPayload);
    }
  }
}

TEST(Codec, NonZeroFlagBitsBeyondTheTagBitAreMalformed) {
  for (int bit = 1; bit < 8; ++bit) {
    auto buf = encoded(Heartbeat{});
    buf[30] = static_cast<std::uint8_t>(1u << bit);
    fix_crc(buf);
    Frame f;
    CHECK(decode(buf, Key{}, &f) == DecodeStatus::kMalformedPayload);
  }
}

TEST(Codec, EveryPayloadTypeHasItsExactLength) {
  // A 12-byte payload is a Heartbeat only when the type says so; any other length never is.
  const Payload samples[] = {Heartbeat{}, spheres(1, 2), plan(6, 2), status()};
  for (const Payload& p : samples) {
    const auto good = encoded(p);
    const std::size_t len = good.size() - kHeaderSize - kCrcSize;
    for (const int delta : {-1, +1, +4}) {
      std::vector<std::uint8_t> buf(good.begin(), good.begin() + static_cast<long>(kHeaderSize));
      const std::size_t bad_len = len + static_cast<std::size_t>(static_cast<long>(delta));
      buf.resize(kHeaderSize + bad_len + kCrcSize, 0);
      std::copy(good.begin() + static_cast<long>(kHeaderSize),
                good.begin() + static_cast<long>(kHeaderSize + std::min(len, bad_len)),
                buf.begin() + static_cast<long>(kHeaderSize));
      buf[28] = static_cast<std::uint8_t>(bad_len & 0xFF);
      buf[29] = static_cast<std::uint8_t>(bad_len >> 8);
      fix_crc(buf);
      Frame f;
      CHECK(decode(buf, Key{}, &f) == DecodeStatus::kMalformedPayload);
    }
  }
}

TEST(Codec, TheEchoConnectionIdRoundTrips) {
  FrameHeader h = header(3, 1000);
  h.echo_connection_id = 0x0123'4567'89AB'CDEFull;
  std::vector<std::uint8_t> buf(kMaxFrameSize);
  std::size_t n = 0;
  CHECK(encode(h, Heartbeat{}, Key{}, buf, &n) == DecodeStatus::kOk);
  buf.resize(n);
  LONGS_EQUAL(0xEF, buf[32]);  // little-endian at offset 32
  LONGS_EQUAL(0x01, buf[39]);
  Frame f;
  CHECK(decode(buf, Key{}, &f) == DecodeStatus::kOk);
  CHECK(f.header.echo_connection_id == h.echo_connection_id);
}

TEST(Codec, APlanCarriesThePayloadCapsulesOfTheHeldPart) {
  RobotPlan p = plan(6, 3);
  p.payload_count = 2;
  p.payload[0] = PayloadCapsule{{0.0F, 0.0F, 0.05F}, {0.0F, 0.0F, 0.25F}, 0.12F};
  p.payload[1] = PayloadCapsule{{0.1F, 0.0F, 0.0F}, {-0.1F, 0.0F, 0.0F}, 0.03F};
  const auto buf = encoded(p);
  LONGS_EQUAL(kHeaderSize + 16 + 3 * (4 + 24) + 2 * kPayloadCapsuleSize + kCrcSize, buf.size());
  Frame f;
  CHECK(decode(buf, Key{}, &f) == DecodeStatus::kOk);
  const auto& back = std::get<RobotPlan>(f.payload);
  LONGS_EQUAL(2, back.payload_count);
  DOUBLES_EQUAL(0.25, back.payload[0].b[2], 1e-7);
  DOUBLES_EQUAL(0.03, back.payload[1].radius, 1e-7);
}

TEST(Codec, APayloadCountBeyondCapacityIsRefused) {
  RobotPlan p = plan(6, 1);
  p.payload_count = kMaxPayloadCapsules + 1;
  std::vector<std::uint8_t> buf(kMaxFrameSize);
  std::size_t n = 0;
  CHECK(encode(header(1, 1), p, Key{}, buf, &n) == DecodeStatus::kInvalidMessage);
}
