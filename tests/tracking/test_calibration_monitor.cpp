// The calibration check on a running cell (calibration_monitor.hpp): a knocked sensor is named
// within 10 s of the knock, and a clean cell raises no alarm. Two people (the benchmark cell),
// four virtual Kinects, the calibration the tracker gets (10 mm, 5 mrad off).
#include <cmath>

#include "fusion_fixtures.hpp"
#include "hybridcell/tracking/calibration_eval.hpp"
#include "hybridcell/tracking/evaluation.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::tracking;

namespace {

KnockResult knock(std::uint64_t seed, double shift_m, double turn_rad, double seconds) {
  humans::Scene scene =
      benchmark_scene(4, seed, test::clip("01_01.bvh"), test::clip("Boxing_Toes.bvh"));
  KnockRun run;
  run.knocked_id = 2;
  run.knock_s = shift_m > 0 || turn_rad > 0 ? 10.0 : 1e9;
  run.turn_rad = turn_rad;
  run.seconds = seconds;
  if (shift_m > 0)
    scene.sensor(1).add_fault({humans::FaultKind::kShifted, run.knock_s, 1e9, shift_m});
  EvalConfig eval;
  eval.seed = seed;
  const KnockResult r =
      run_knock_check(scene, nominal_calibration(scene, eval), run, MonitorConfig{});
  std::printf("\nseed %llu: detected after %.1f s, %d false alarms, clean score up to %.1f mm\n",
              static_cast<unsigned long long>(seed), r.detect_s, r.false_alarms,
              r.clean_score_max_m * 1e3);
  return r;
}

}  // namespace

TEST_GROUP(CalibrationMonitor){};

TEST(CalibrationMonitor, NamesASensorShiftedTenCentimetresWithinTenSeconds) {
  const KnockResult r = knock(42, 0.10, 0, 22);
  CHECK(r.detect_s >= 0 && r.detect_s <= 10);
  LONGS_EQUAL(0, r.false_alarms);
}

TEST(CalibrationMonitor, NamesASensorTurnedTwoDegreesWithinTenSeconds) {
  const KnockResult r = knock(43, 0, 2 * M_PI / 180, 22);
  CHECK(r.detect_s >= 0 && r.detect_s <= 10);
  LONGS_EQUAL(0, r.false_alarms);
}

TEST(CalibrationMonitor, RaisesNoAlarmOverACleanMinuteWithTwoPeople) {
  const KnockResult r = knock(44, 0, 0, 60);
  LONGS_EQUAL(0, r.false_alarms);
  CHECK(r.detect_s < 0);
}
