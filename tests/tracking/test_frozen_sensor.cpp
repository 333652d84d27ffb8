// The frozen-sensor rule (docs/tracking.md "Frozen sensors"): a sensor whose bodies repeat for
// frozen_after_frames frames in a row is refused and the people it claims are reported
// implausible, so that safety_mcu stops; a real body's jitter never trips it.
#include <cmath>
#include <string>

#include "hybridcell/humans/scene.hpp"
#include "hybridcell/tracking/evaluation.hpp"
#include "fusion_fixtures.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::test;
using tracking::FrameStatus;

namespace {

constexpr double kPeriodS = 1 / 30.0;
constexpr double kLatencyS = 0.05;

// One second of a live (jittered) body from sensor 1, ending before `*t_s`.
void feed_live(tracking::HumanTracker& t, const humans::Pose& pose, double* t_s, std::uint32_t* seq,
               double seconds, double jitter_m = 0.002) {
  for (const double end = *t_s + seconds; *t_s < end; *t_s += kPeriodS) {
    CHECK(t.add_frame(frame_of(pose, {0, 0, 2.5}, *t_s, ++*seq, true, jitter_m), us(*t_s + kLatencyS)) ==
          FrameStatus::kOk);
  }
}

}  // namespace

TEST_GROUP(FrozenSensor) {
  tracking::TrackerConfig config;
};

TEST(FrozenSensor, RefusesASensorRepeatingItsBodiesAndMarksItsPersonImplausible) {
  tracking::HumanTracker t(identity_calibration(), config.fusion);
  const humans::Pose pose = clip("Boxing_Toes.bvh")->frames[0];
  std::uint32_t seq = 0;
  double t_s = 1.0;
  feed_live(t, pose, &t_s, &seq, 1.0);
  CHECK(state_at(t, t_s) == TrackingState::kTracked);
  // The stuck driver repeats its last frame with fresh sequence numbers and capture times.
  hw::SkeletonFrame stuck = frame_of(pose, {0, 0, 2.5}, t_s, ++seq);
  const int n = config.fusion.frozen_after_frames;
  for (int repeat = 0; repeat <= n; ++repeat, t_s += kPeriodS) {
    stuck.frame_seq = seq++;
    stuck.capture_time_us = us(t_s);
    const FrameStatus s = t.add_frame(stuck, us(t_s + kLatencyS));
    // The original and the first n - 1 repeats still count as data; the n-th repeat is refused.
    CHECK_TEXT(s == (repeat < n ? FrameStatus::kOk : FrameStatus::kFrozen),
               ("repeat " + std::to_string(repeat) + ": " + tracking::to_string(s)).c_str());
    const TrackingState state = state_at(t, t_s + kLatencyS);
    CHECK_TEXT(state == (repeat < n ? TrackingState::kTracked : TrackingState::kImplausible),
               ("repeat " + std::to_string(repeat)).c_str());
  }
  CHECK_EQUAL(1u, t.sensor_stats(1)->frozen);
  CHECK_TRUE(t.sensor_stats(1)->frozen_now);
  CHECK_EQUAL(1u, t.refused_frames());
}

TEST(FrozenSensor, ReleasesThePersonOnlyOnceTheSensorMovesAgainForTheHoldTime) {
  tracking::HumanTracker t(identity_calibration(), config.fusion);
  const humans::Pose pose = clip("Boxing_Toes.bvh")->frames[0];
  std::uint32_t seq = 0;
  double t_s = 1.0;
  feed_live(t, pose, &t_s, &seq, 1.0);
  hw::SkeletonFrame stuck = frame_of(pose, {0, 0, 2.5}, t_s, ++seq);
  double last_frozen = 0;
  for (int i = 0; i < 9; ++i, t_s += kPeriodS) {  // 0.3 s frozen
    stuck.frame_seq = ++seq;
    stuck.capture_time_us = us(t_s);
    if (t.add_frame(stuck, us(t_s + kLatencyS)) == FrameStatus::kFrozen) last_frozen = t_s;
  }
  CHECK(last_frozen > 0);
  CHECK_TRUE(t.sensor_stats(1)->frozen_now);  // until a live frame comes
  // Live again: accepted at once, but the person stays implausible for the hold time.
  double released = -1;
  for (const double end = t_s + 2.0; t_s < end; t_s += kPeriodS) {
    CHECK(t.add_frame(frame_of(pose, {0, 0, 2.5}, t_s, ++seq), us(t_s + kLatencyS)) == FrameStatus::kOk);
    const TrackingState s = state_at(t, t_s + kLatencyS);
    if (released < 0 && s != TrackingState::kImplausible) released = t_s + kLatencyS;
    if (released > 0) CHECK(s == TrackingState::kTracked);
  }
  CHECK_FALSE(t.sensor_stats(1)->frozen_now);
  CHECK(released > 0);
  DOUBLES_EQUAL(last_frozen + config.fusion.frozen_hold_s, released, kPeriodS + 1e-6);
}

TEST(FrozenSensor, NeverTakesAPersonStandingStillWithMillimetreJitterForAFrozenSensor) {
  tracking::HumanTracker t(identity_calibration(), config.fusion);
  const humans::Pose pose = clip("Boxing_Toes.bvh")->frames[0];
  std::uint32_t seq = 0;
  double t_s = 1.0;
  // 0.5 mm of jitter, a tenth of a Kinect's at 2.5 m, for 30 s: every frame accepted.
  feed_live(t, pose, &t_s, &seq, 30.0, 0.0005);
  CHECK(state_at(t, t_s) == TrackingState::kTracked);
  CHECK_EQUAL(0u, t.sensor_stats(1)->frozen);
}

TEST(FrozenSensor, ANewBodyOrAnEmptyViewEndsARunOfRepeats) {
  tracking::TrackerConfig strict = config;
  strict.fusion.frozen_after_frames = 2;
  tracking::HumanTracker t(identity_calibration(), strict.fusion);
  const humans::Pose pose = clip("Boxing_Toes.bvh")->frames[0];
  std::uint32_t seq = 0;
  double t_s = 1.0;
  hw::SkeletonFrame a = frame_of(pose, {0, 0, 2.5}, t_s, ++seq);
  hw::SkeletonFrame empty = frame_of(pose, {0, 0, 2.5}, t_s, ++seq, /*visible=*/false);
  // a, a (1 repeat), empty (ends the run), a, a (1 repeat), other id (ends it): never 2 repeats.
  hw::SkeletonFrame other_id = a;
  other_id.bodies[0].body_id = 6;
  for (hw::SkeletonFrame* f : {&a, &a, &empty, &a, &a, &other_id, &a}) {
    f->frame_seq = ++seq;
    f->capture_time_us = us(t_s);
    CHECK(t.add_frame(*f, us(t_s + kLatencyS)) == FrameStatus::kOk);
    t_s += kPeriodS;
  }
  a.frame_seq = ++seq;
  a.capture_time_us = us(t_s);
  CHECK(t.add_frame(a, us(t_s + kLatencyS)) == FrameStatus::kOk);  // 1 repeat
  a.frame_seq = ++seq;
  a.capture_time_us = us(t_s + kPeriodS);
  CHECK(t.add_frame(a, us(t_s + kPeriodS + kLatencyS)) == FrameStatus::kFrozen);  // 2 repeats
}

// One of four virtual Kinects freezes (FaultKind::kFrozen) while the boxer stays in its view:
// the other three still see the boxer, but the cell cannot vouch for a stuck sensor's view, so
// the person is implausible from the n-th repeat until the hold time after the freeze ends.
TEST(FrozenSensor, OneFrozenKinectOfFourMakesThePersonImplausibleWithinItsRepeatBound) {
  humans::Scene s = boxer_scene(4, 13);
  constexpr double kFrom = 3.0, kUntil = 5.0;
  s.sensor(1).add_fault({humans::FaultKind::kFrozen, kFrom, kUntil, 0});
  const humans::KinectConfig& frozen = s.sensor(1).config();
  tracking::HumanTracker t(tracking::nominal_calibration(s, tracking::EvalConfig{}), config.fusion);
  double first = -1, last = -1;
  int live_implausible = 0;
  for (const humans::Delivery& d : s.run(8.0)) {
    const std::uint64_t now = us(d.arrival_s);
    (void)t.add_frame(d.frame, now);
    const TrackingState state = state_at(t, d.arrival_s);
    if (state == TrackingState::kImplausible) {
      if (first < 0) first = d.arrival_s;
      last = d.arrival_s;
      if (d.arrival_s < kFrom) ++live_implausible;
    } else if (first > 0 && d.arrival_s < kUntil) {
      FAIL("the person was released while the sensor was still frozen");
    }
  }
  LONGS_EQUAL(0, live_implausible);
  CHECK(t.sensor_stats(frozen.sensor_id)->frozen > 0);
  // n repeats captured after the freeze, the n-th delivered after the sensor's latency (a
  // dropped frame may add one period).
  const double bound = (config.fusion.frozen_after_frames + 1) / frozen.rate_hz + frozen.latency_s +
                       frozen.latency_jitter_s;
  CHECK_TEXT(first > kFrom && first - kFrom <= bound,
             ("first implausible " + std::to_string(first - kFrom) + " s after the freeze").c_str());
  // Released once the hold time after the last frozen frame is over (its capture time before kUntil).
  CHECK(last >= kUntil);
  CHECK(last <= kUntil + config.fusion.frozen_hold_s + 0.1);
}
