#include <cmath>
#include <vector>

#include "hybridcell/protocol/checker.hpp"
#include "test_messages.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::protocol;
using namespace hybridcell::protocol::test;

namespace {

constexpr std::uint64_t kT0 = 10'000'000;  // µs

struct Channel {
  Key key;
  FrameHeader h = header(0, 0);
  std::vector<std::uint8_t> last;
  // HumanSpheres get a capture 10 ms before the send, as a tracker's would be, unless a test
  // sets the capture itself.
  bool stamp_capture = true;

  std::vector<std::uint8_t> frame(const Payload& payload, std::uint64_t ts,
                                  FrameHeader* over = nullptr) {
    Payload p = payload;
    if (auto* hs = std::get_if<HumanSpheres>(&p); hs != nullptr && stamp_capture) {
      hs->capture_time_us = ts - 10'000;
    }
    FrameHeader hh = h;
    hh.sequence = ++h.sequence;
    hh.timestamp_us = ts;
    if (over) {
      over->sequence = hh.sequence;
      if (over->timestamp_us == 0) over->timestamp_us = ts;
      hh = *over;
    }
    std::vector<std::uint8_t> buf(kMaxFrameSize);
    std::size_t n = 0;
    CHECK(encode(hh, p, key, buf, &n) == DecodeStatus::kOk);
    buf.resize(n);
    last = buf;
    return buf;
  }
};

CheckerConfig config(const Key& key = Key{}) {
  CheckerConfig c;
  c.expected_source_id = 1;
  c.own_id = 2;
  c.key = key;
  return c;
}

}  // namespace

TEST_GROUP(Checker) {
  Channel ch;
  ReceiverChecker checker{config()};
  Frame out;

  Verdict feed(const std::vector<std::uint8_t>& f, std::uint64_t now) {
    return checker.check(f, now, &out);
  }
  void accept_one() { CHECK(feed(ch.frame(spheres(1, 5), kT0), kT0 + 100) == Verdict::kAccept); }
};

TEST(Checker, AcceptsAFreshGoodFrame) {
  accept_one();
  LONGS_EQUAL(1, checker.counters().by_verdict[0]);
  LONGS_EQUAL(1, checker.last_sequence());
}

TEST(Checker, RejectsACorruptedFrameAsCorrupt) {
  auto f = ch.frame(spheres(1, 5), kT0);
  f[40] ^= 0x20;
  CHECK(feed(f, kT0) == Verdict::kCorrupt);
  LONGS_EQUAL(1, checker.counters().by_decode[static_cast<int>(DecodeStatus::kBadCrc)]);
}

TEST(Checker, RejectsAnotherProtocolVersion) {
  FrameHeader h = header(0, 0);
  h.version = kVersion + 1;
  CHECK(feed(ch.frame(Heartbeat{}, kT0, &h), kT0) == Verdict::kWrongVersion);
}

TEST(Checker, RejectsARepeatedFrame) {
  accept_one();
  CHECK(feed(ch.last, kT0 + 200) == Verdict::kRepeated);
}

TEST(Checker, RejectsAnOlderSequenceNumber) {
  auto first = ch.frame(spheres(1, 5), kT0);
  accept_one();
  CHECK(feed(first, kT0 + 300) == Verdict::kOld);
}

TEST(Checker, RejectsSequenceNumberZero) {
  FrameHeader h = ch.h;
  Frame f;
  std::vector<std::uint8_t> buf(kMaxFrameSize);
  std::size_t n = 0;
  h.sequence = 0;
  h.timestamp_us = kT0;
  CHECK(encode(h, Heartbeat{}, Key{}, buf, &n) == DecodeStatus::kOk);
  CHECK(checker.check({buf.data(), n}, kT0, &f) == Verdict::kOld);
}

TEST(Checker, CountsLostFramesButAcceptsAfterAGap) {
  accept_one();
  ch.h.sequence += 4;
  accept_one();
  LONGS_EQUAL(4, checker.counters().lost);
}

TEST(Checker, RejectsAnImplausibleSequenceJump) {
  accept_one();
  ch.h.sequence += 5000;
  CHECK(feed(ch.frame(Heartbeat{}, kT0), kT0) == Verdict::kSequenceJump);
  ch.h.sequence = 1;
  accept_one();  // the genuine stream (sequence 2) is not blocked by the inserted frame
}

TEST(Checker, RejectsAFrameOlderThanMaxAge) {
  CHECK(feed(ch.frame(spheres(1, 5), kT0), kT0 + 50'001) == Verdict::kTooOld);
}

TEST(Checker, NamesAReplayedFrameOldEvenWhenItIsAlsoTooOld) {
  auto first = ch.frame(spheres(1, 5), kT0);
  accept_one();
  CHECK(feed(first, kT0 + 1'000'000) == Verdict::kOld);
  CHECK(feed(ch.last, kT0 + 1'000'000) == Verdict::kRepeated);
}

TEST(Checker, RejectsAFrameFromTheFuture) {
  CHECK(feed(ch.frame(spheres(1, 5), kT0 + 5'001), kT0) == Verdict::kFromFuture);
  CHECK(feed(ch.frame(spheres(1, 5), kT0 + 5'000), kT0) == Verdict::kAccept);
}

TEST(Checker, RejectsAnotherConnectionWhileTheCurrentIsAlive) {
  accept_one();
  ch.h.connection_id ^= 1;
  CHECK(feed(ch.frame(spheres(1, 5), kT0 + 1000), kT0 + 1000) == Verdict::kWrongConnection);
  LONGS_EQUAL(0x0123456789ABCDEFull, checker.connection_id());
}

TEST(Checker, AdoptsANewConnectionAfterTheOldOneFellSilent) {
  accept_one();
  ch.h.connection_id ^= 1;
  ch.h.sequence = 0;
  const std::uint64_t later = kT0 + 100 + 500'000;
  CHECK(feed(ch.frame(spheres(1, 5), later), later) == Verdict::kAccept);
  LONGS_EQUAL(1, checker.counters().reconnects);
}

TEST(Checker, RejectsAFrameFromAnotherSourceIdAsForged) {
  FrameHeader h = header(0, 0);
  h.source_id = 9;
  CHECK(feed(ch.frame(Heartbeat{}, kT0, &h), kT0) == Verdict::kForged);
}

TEST(Checker, RejectsAFrameForAnotherDestinationAsForged) {
  FrameHeader h = header(0, 0);
  h.destination_id = 3;
  CHECK(feed(ch.frame(Heartbeat{}, kT0, &h), kT0) == Verdict::kForged);
}

TEST(Checker, RejectsAnUnauthenticatedFrameWhenKeyed) {
  ReceiverChecker keyed(config(test_key()));
  CHECK(keyed.check(ch.frame(Heartbeat{}, kT0), kT0, &out) == Verdict::kForged);
}

TEST(Checker, RejectsAFrameSignedWithTheWrongKey) {
  ReceiverChecker keyed(config(test_key()));
  ch.key = test_key();
  ch.key.bytes[0] ^= 0x55;
  CHECK(keyed.check(ch.frame(Heartbeat{}, kT0), kT0, &out) == Verdict::kForged);
  ch.key = test_key();
  CHECK(keyed.check(ch.frame(Heartbeat{}, kT0), kT0, &out) == Verdict::kAccept);
}

TEST(Checker, RejectsANanSphereCoordinate) {
  HumanSpheres m = spheres(2, 10);
  m.humans[1].spheres[9].y = std::nanf("");
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kOutOfRange);
}

TEST(Checker, RejectsInfiniteAndAbsurdRadii) {
  HumanSpheres m = spheres(1, 3);
  m.humans[0].spheres[0].radius = INFINITY;
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kOutOfRange);
  m.humans[0].spheres[0].radius = 1.5F;
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kOutOfRange);
  m.humans[0].spheres[0].radius = 0.0F;
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kOutOfRange);
  m.humans[0].spheres[0].radius = -0.1F;
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kOutOfRange);
}

TEST(Checker, AcceptsATrackingUncertaintyUpToHalfAMetreAndRejectsMore) {
  HumanSpheres m = spheres(1, 3);
  m.tracking_uncertainty_mm = kMaxTrackingUncertaintyMm;
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kAccept);
  m.tracking_uncertainty_mm = kMaxTrackingUncertaintyMm + 1;
  CHECK(feed(ch.frame(m, kT0 + 10), kT0 + 10) == Verdict::kOutOfRange);
}

TEST(Checker, RejectsASphereOutsideTheCell) {
  HumanSpheres m = spheres(1, 3);
  m.humans[0].spheres[2].x = 25.0F;
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kOutOfRange);
}

TEST(Checker, RejectsAnUnknownTrackingState) {
  HumanSpheres m = spheres(1, 3);
  m.humans[0].state = static_cast<TrackingState>(9);
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kOutOfRange);
}

TEST(Checker, RejectsAPlanWithTimesNotIncreasing) {
  RobotPlan p = plan(6, 5);
  p.waypoints[3].t_offset_us = p.waypoints[2].t_offset_us;
  CHECK(feed(ch.frame(p, kT0), kT0) == Verdict::kOutOfRange);
}

TEST(Checker, RejectsAPlanWithANonFiniteOrAbsurdJoint) {
  RobotPlan p = plan(6, 5);
  p.waypoints[1].q[2] = std::nanf("");
  CHECK(feed(ch.frame(p, kT0), kT0) == Verdict::kOutOfRange);
  p.waypoints[1].q[2] = 100.0F;
  CHECK(feed(ch.frame(p, kT0), kT0) == Verdict::kOutOfRange);
}

TEST(Checker, RejectsAnUnwantedMessageType) {
  CheckerConfig c = config();
  c.accepted_types = 1u << static_cast<unsigned>(MsgType::kHumanSpheres);
  ReceiverChecker only_spheres(c);
  CHECK(only_spheres.check(ch.frame(status(), kT0), kT0, &out) == Verdict::kWrongType);
}

TEST(Checker, RejectedFramesDoNotMoveTheSequenceWindow) {
  accept_one();
  HumanSpheres m = spheres(1, 3);
  m.humans[0].spheres[0].radius = -1.0F;
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kOutOfRange);
  LONGS_EQUAL(1, checker.last_sequence());
}

TEST(Checker, CountsEveryVerdict) {
  accept_one();
  (void)feed(ch.last, kT0);
  (void)feed(ch.last, kT0);
  LONGS_EQUAL(1, checker.counters().by_verdict[static_cast<int>(Verdict::kAccept)]);
  LONGS_EQUAL(2, checker.counters().by_verdict[static_cast<int>(Verdict::kRepeated)]);
}

// Issue 18, defect 1: the capture time is bounded by the frame's own send time.
TEST(Checker, RejectsACaptureLaterThanTheSendTimePlusTheTolerance) {
  ch.stamp_capture = false;
  HumanSpheres m = spheres(1, 5);
  m.capture_time_us = kT0 + 60'000'000;  // a host clock glitch: +60 s
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kOutOfRange);
  m.capture_time_us = kT0 + config().max_capture_lead_us + 1;
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kOutOfRange);
  m.capture_time_us = kT0 + config().max_capture_lead_us;  // inclusive
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kAccept);
}

TEST(Checker, RejectsACaptureOlderThanTheMaximumSensorLatency) {
  ch.stamp_capture = false;
  HumanSpheres m = spheres(1, 5);
  m.capture_time_us = kT0 - config().max_capture_latency_us - 1;
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kStaleCapture);
  m.capture_time_us = kT0 - config().max_capture_latency_us;  // inclusive
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kAccept);
}

// Issue 18, defect 2: a person said to be seen must be carried by spheres.
TEST(Checker, RejectsATrackedOrOccludedHumanWithoutSpheres) {
  HumanSpheres m = spheres(2, 5);
  m.humans[0].sphere_count = 0;
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kOutOfRange);
  m = spheres(2, 5);
  m.humans[1].sphere_count = 0;  // human 1 is occluded
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kOutOfRange);
}

TEST(Checker, AcceptsALostHumanWithoutSpheres) {
  HumanSpheres m = spheres(1, 5);
  m.humans[0].state = TrackingState::kLost;
  m.humans[0].sphere_count = 0;
  CHECK(feed(ch.frame(m, kT0), kT0) == Verdict::kAccept);
}

// Issue 18, defect 4: a receiver that binds its session takes only frames echoing its id.
TEST(Checker, RejectsAFrameThatDoesNotEchoTheReceiversSession) {
  CheckerConfig c = config();
  c.own_connection_id = 0xB007'0002;
  ReceiverChecker bound(c);
  FrameHeader h = header(0, 0);
  h.echo_connection_id = 0xB007'0001;  // the id of the receiver's previous boot
  CHECK(bound.check(ch.frame(spheres(1, 5), kT0, &h), kT0, &out) == Verdict::kWrongSession);
  h.echo_connection_id = 0;  // a host that has not heard from this receiver yet
  CHECK(bound.check(ch.frame(spheres(1, 5), kT0, &h), kT0, &out) == Verdict::kWrongSession);
  h.echo_connection_id = c.own_connection_id;
  CHECK(bound.check(ch.frame(spheres(1, 5), kT0, &h), kT0, &out) == Verdict::kAccept);
  STRCMP_EQUAL("wrong session", to_string(Verdict::kWrongSession));
}

TEST(Checker, AWrongSessionFrameDoesNotMoveTheSequenceWindow) {
  CheckerConfig c = config();
  c.own_connection_id = 77;
  ReceiverChecker bound(c);
  FrameHeader h = header(0, 0);
  h.echo_connection_id = 77;
  CHECK(bound.check(ch.frame(spheres(1, 5), kT0, &h), kT0, &out) == Verdict::kAccept);
  FrameHeader old = header(0, 0);
  old.echo_connection_id = 76;
  ch.h.sequence += 500;  // a recording of a later point of an earlier session
  CHECK(bound.check(ch.frame(spheres(1, 5), kT0, &old), kT0, &out) == Verdict::kWrongSession);
  LONGS_EQUAL(1, bound.last_sequence());
}

TEST(Checker, RejectsAnAbsurdPayloadCapsule) {
  RobotPlan p = plan(6, 3);
  p.payload_count = 1;
  p.payload[0].radius = 0.2F;
  CHECK(feed(ch.frame(p, kT0), kT0) == Verdict::kAccept);
  p.payload[0].radius = 0.0F;
  CHECK(feed(ch.frame(p, kT0), kT0) == Verdict::kOutOfRange);
  p.payload[0].radius = 0.2F;
  p.payload[0].b[1] = std::nanf("");
  CHECK(feed(ch.frame(p, kT0), kT0) == Verdict::kOutOfRange);
  p.payload[0].b[1] = 3.0F;  // 3 m from the flange
  CHECK(feed(ch.frame(p, kT0), kT0) == Verdict::kOutOfRange);
}
