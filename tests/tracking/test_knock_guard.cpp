// Acting on the running calibration check (knock_guard.hpp): the benchmark cell (two people, four
// virtual Kinects, the calibration the tracker gets: 10 mm, 5 mrad off), sensor 2 shifted by
// 10 cm at 10 s. The tracker takes every frame the guard does not exclude, in arrival order,
// and the guard checks every 0.5 s of arrival time, as LiveTracker's check thread does.
#include <cmath>
#include <cstdio>
#include <string>

#include "fusion_fixtures.hpp"
#include "hybridcell/tracking/evaluation.hpp"
#include "hybridcell/tracking/knock_guard.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::tracking;
using hybridcell::test::us;

namespace {

constexpr std::uint16_t kKnocked = 2;
constexpr double kKnockS = 10.0;

struct GuardRun {
  std::vector<KnockReport> reports;
  std::vector<double> report_s;  // arrival time of each report
  int excluded_frames = 0;
  double uncertainty_before_m = 0;  // the tracker's own estimate just before the knock
  double uncertainty_end_m = 0;     // ... and at the end of the run
};

GuardRun run_guarded(bool exclude, double seconds) {
  humans::Scene scene =
      benchmark_scene(4, 42, test::clip("01_01.bvh"), test::clip("Boxing_Toes.bvh"));
  scene.sensor(kKnocked - 1).add_fault({humans::FaultKind::kShifted, kKnockS, 1e9, 0.10});
  EvalConfig eval;
  eval.seed = 42;
  const Calibration calibration = nominal_calibration(scene, eval);
  KnockGuardConfig config;
  config.exclude_knocked = exclude;
  KnockGuard guard(calibration, config);
  HumanTracker tracker(calibration, TrackerConfig{}.fusion);
  FusedHumans fused;
  GuardRun r;
  double next_s = config.period_s;
  for (const humans::Delivery& d : scene.run(seconds)) {
    while (next_s <= d.arrival_s) {
      for (const KnockReport& k : guard.check(us(next_s))) {
        r.reports.push_back(k);
        r.report_s.push_back(next_s);
      }
      if (std::fabs(next_s - kKnockS) < 1e-9) {
        tracker.snapshot(us(next_s), &fused);
        r.uncertainty_before_m = fused.uncertainty_m;
      }
      next_s += config.period_s;
    }
    if (guard.excluded(d.frame.sensor_id)) {
      ++r.excluded_frames;
      continue;
    }
    if (tracker.add_frame(d.frame, us(d.arrival_s)) == FrameStatus::kOk) guard.offer(d.frame);
  }
  tracker.snapshot(us(seconds), &fused);
  r.uncertainty_end_m = fused.uncertainty_m;
  std::printf(
      "\nexclude=%d: %zu report(s), first at %.1f s, %d frames excluded, uncertainty "
      "%.1f mm before the knock, %.1f mm at %.0f s\n",
      exclude ? 1 : 0, r.reports.size(), r.reports.empty() ? -1.0 : r.report_s[0],
      r.excluded_frames, r.uncertainty_before_m * 1e3, r.uncertainty_end_m * 1e3, seconds);
  return r;
}

}  // namespace

TEST_GROUP(KnockGuard){};

TEST(KnockGuard, ReportsTheKnockedSensorOnceWithinTenSecondsAndStopsFusingIt) {
  const GuardRun r = run_guarded(true, 30);
  LONGS_EQUAL(1, r.reports.size());
  LONGS_EQUAL(kKnocked, r.reports[0].sensor_id);
  CHECK(r.reports[0].excluded);
  CHECK(r.report_s[0] > kKnockS && r.report_s[0] <= kKnockS + 10);
  CHECK(r.excluded_frames > 0);
  const std::string line = describe(r.reports[0], us(r.report_s[0]));
  STRCMP_CONTAINS("event=sensor_knocked sensor=2 name=", line.c_str());
  STRCMP_CONTAINS("action=excluded t_us=13000000 (recalibrate: calibrate_sensors)", line.c_str());
  // With the knocked sensor out, the others agree again: the tracker's own bound falls back
  // to where it was before the knock instead of carrying the 10 cm until a recalibration.
  CHECK(r.uncertainty_end_m < 0.04);
  CHECK(r.uncertainty_end_m < r.uncertainty_before_m + 0.02);
}

TEST(KnockGuard, OnlyReportsWhenExclusionIsSwitchedOffAndTheUncertaintyKeepsTheKnock) {
  const GuardRun r = run_guarded(false, 30);
  LONGS_EQUAL(1, r.reports.size());
  LONGS_EQUAL(kKnocked, r.reports[0].sensor_id);
  CHECK_FALSE(r.reports[0].excluded);
  LONGS_EQUAL(0, r.excluded_frames);
  CHECK(r.uncertainty_end_m > 0.06);  // the 10 cm knock, seen against the consensus
}

TEST(KnockGuard, ExcludesNothingAndReportsNothingBeforeAnyCheck) {
  humans::Scene scene =
      benchmark_scene(4, 42, test::clip("01_01.bvh"), test::clip("Boxing_Toes.bvh"));
  EvalConfig eval;
  KnockGuard guard(nominal_calibration(scene, eval), KnockGuardConfig{});
  for (std::uint16_t id = 0; id < 8; ++id) CHECK_FALSE(guard.excluded(id));
  CHECK(guard.check(0).empty());
  LONGS_EQUAL(0, guard.dropped_frames());
}
