// The tracker's own uncertainty (FusedHumans::uncertainty_m, residual_uncertainty.hpp): the
// bound it reports covers the true joint error in a calibrated cell, rises when a sensor is
// knocked (shifted or turned against what the tracker believes) and stays 0 until the residuals
// of two sensors support an estimate. Simulated cells at fixed seeds (printed on failure).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fusion_fixtures.hpp"
#include "hybridcell/humans/scene.hpp"
#include "hybridcell/tracking/evaluation.hpp"
#include "hybridcell/tracking/residual_uncertainty.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::test;

namespace {

constexpr std::uint64_t kSeed = 42;
constexpr double kSeconds = 12;

humans::Scene cell(std::uint64_t seed) {
  return tracking::benchmark_scene(4, seed, clip("01_01.bvh"), clip("Boxing_Toes.bvh"));
}

// The median of the tracker's estimate over the snapshots after `warmup_s`, the tracker
// believing `calibration`.
double median_estimate(humans::Scene& scene, const tracking::Calibration& calibration,
                       double warmup_s = 2.0) {
  tracking::TrackerConfig config;
  tracking::HumanTracker tracker(calibration, config.fusion);
  tracking::FusedHumans fused;
  std::vector<double> estimates;
  for (const humans::Delivery& d : scene.run(kSeconds)) {
    (void)tracker.add_frame(d.frame, us(d.arrival_s));
    tracker.snapshot(us(d.arrival_s), &fused);
    if (d.arrival_s >= warmup_s) estimates.push_back(fused.uncertainty_m);
  }
  std::nth_element(estimates.begin(),
                   estimates.begin() + static_cast<std::ptrdiff_t>(estimates.size() / 2),
                   estimates.end());
  return estimates[estimates.size() / 2];
}

std::string mm(const char* what, double m) {
  return std::string(what) + " " + std::to_string(m * 1e3) + " mm (seed " + std::to_string(kSeed) +
         ")";
}

}  // namespace

TEST_GROUP(TrackerUncertainty){};

TEST(TrackerUncertainty, TheUncertaintyEstimateCoversTheTrueJointErrorInAWellCalibratedCell) {
  // At the shipped 3 sigma the padding alone covers nearly every joint of this cell, so the
  // estimate is scored against half of it: it must close the gap the padding leaves open.
  tracking::TrackerConfig config;
  config.spheres.pad_sigmas = 1.5;
  tracking::EvalConfig eval;
  eval.seed = kSeed;
  humans::Scene scene = cell(kSeed);
  const tracking::EvalResult r = tracking::evaluate(scene, kSeconds, config, eval);
  const std::string figures = "cover " + std::to_string(r.uncertainty_cover) + ", padding alone " +
                              std::to_string(r.sigma_cover) + ", " +
                              mm("estimate", r.uncertainty_m_median);
  UT_PRINT(figures.c_str());
  CHECK_TEXT(r.uncertainty_share > 0.95, figures.c_str());
  CHECK_TEXT(r.sigma_cover < 0.95, ("the padding alone covers the cell: " + figures).c_str());
  CHECK_TEXT(r.uncertainty_cover >= 0.98, figures.c_str());
  // Not bought with an inflated bound: a calibrated cell's estimate stays a few centimetres.
  CHECK_TEXT(r.uncertainty_m_median <= 0.035, figures.c_str());
}

TEST(TrackerUncertainty, ASensorKnockedBy5CmRaisesTheUncertaintyEstimate) {
  tracking::EvalConfig eval;
  eval.seed = kSeed;
  humans::Scene calibrated = cell(kSeed);
  const double clean = median_estimate(calibrated, tracking::nominal_calibration(calibrated, eval));
  humans::Scene knocked = cell(kSeed);
  knocked.sensor(1).add_fault({humans::FaultKind::kShifted, 0, 1e9, 0.05});
  const double shifted = median_estimate(knocked, tracking::nominal_calibration(knocked, eval));
  const std::string figures = mm("calibrated", clean) + ", " + mm("knocked", shifted);
  UT_PRINT(figures.c_str());
  CHECK_TEXT(shifted >= 0.04, figures.c_str());
  CHECK_TEXT(shifted >= clean + 0.025, figures.c_str());
}

TEST(TrackerUncertainty, ASensorKnockedBy30CmRaisesTheEstimateToTheKnockThoughTheGateRefusesIt) {
  // Most of its joints lie outside the chi-square gate: counting accepted residuals only would
  // truncate them there (about 16 cm).
  tracking::EvalConfig eval;
  eval.seed = kSeed;
  humans::Scene knocked = cell(kSeed);
  knocked.sensor(1).add_fault({humans::FaultKind::kShifted, 0, 1e9, 0.30});
  const double estimate = median_estimate(knocked, tracking::nominal_calibration(knocked, eval));
  UT_PRINT(mm("knocked by 30 cm", estimate).c_str());
  CHECK_TEXT(estimate >= 0.25, mm("knocked by 30 cm", estimate).c_str());
}

TEST(TrackerUncertainty, ASensorTurnedByTwoDegreesRaisesTheUncertaintyEstimate) {
  tracking::EvalConfig eval;
  eval.seed = kSeed;
  humans::Scene scene = cell(kSeed);
  const tracking::Calibration believed = tracking::nominal_calibration(scene, eval);
  const double clean = median_estimate(scene, believed);
  // The tracker believes sensor 3 panned 2 degrees from where it looks (about 10 cm at 3 m).
  tracking::Calibration turned = believed;
  turned.sensors[2].cell_from_sensor.rotate(
      Eigen::AngleAxisd(2 * M_PI / 180, Eigen::Vector3d::UnitY()));
  humans::Scene again = cell(kSeed);
  const double knocked = median_estimate(again, turned);
  const std::string figures = mm("calibrated", clean) + ", " + mm("turned", knocked);
  UT_PRINT(figures.c_str());
  CHECK_TEXT(knocked >= 0.05, figures.c_str());
  CHECK_TEXT(knocked >= clean + 0.03, figures.c_str());
}

TEST(TrackerUncertainty, NoEstimateBeforeEnoughResiduals) {
  humans::Scene scene = cell(kSeed);
  tracking::TrackerConfig config;
  tracking::HumanTracker tracker(tracking::nominal_calibration(scene, tracking::EvalConfig{}),
                                 config.fusion);
  tracking::FusedHumans fused;
  double first_estimate_s = -1;
  int frames = 0;
  for (const humans::Delivery& d : scene.run(3.0)) {
    (void)tracker.add_frame(d.frame, us(d.arrival_s));
    tracker.snapshot(us(d.arrival_s), &fused);
    if (++frames <= 4) DOUBLES_EQUAL(0, fused.uncertainty_m, 0);  // one frame per sensor at most
    if (first_estimate_s < 0 && fused.uncertainty_m > 0) first_estimate_s = d.arrival_s;
  }
  CHECK_TEXT(first_estimate_s > 0, "no estimate within 3 s of a 4-sensor cell");
  CHECK(fused.uncertainty_m > 0);

  // One sensor alone has nobody to be compared with: never an estimate.
  tracking::HumanTracker single(identity_calibration(), config.fusion);
  const humans::Pose pose = clip("Boxing_Toes.bvh")->frames[0];
  for (std::uint32_t seq = 1; seq <= 90; ++seq) {
    const double t = seq / 30.0;
    (void)single.add_frame(frame_of(pose, {0, 0, 2.5}, t, seq), us(t + 0.05));
  }
  single.snapshot(us(3.1), &fused);
  CHECK_EQUAL(1u, fused.count);
  DOUBLES_EQUAL(0, fused.uncertainty_m, 0);
}

TEST(TrackerUncertainty, ASingleSensorReportsTheErrorItsCalibrationStates) {
  // The calibration's quality is the estimate's floor: with no second sensor to compare with,
  // the tracker reports what calibrate_sensors measured, not "no estimate".
  tracking::TrackerConfig config;
  tracking::Calibration calibration = identity_calibration();
  calibration.sensors[0].error_m = 0.012;
  tracking::HumanTracker single(calibration, config.fusion);
  const humans::Pose pose = clip("Boxing_Toes.bvh")->frames[0];
  tracking::FusedHumans fused;
  for (std::uint32_t seq = 1; seq <= 90; ++seq) {
    const double t = seq / 30.0;
    (void)single.add_frame(frame_of(pose, {0, 0, 2.5}, t, seq), us(t + 0.05));
  }
  single.snapshot(us(3.1), &fused);
  CHECK_EQUAL(1u, fused.count);
  DOUBLES_EQUAL(0.012, fused.uncertainty_m, 1e-12);
}

TEST(TrackerUncertainty, AStatedCalibrationErrorAboveTheResidualEstimateIsWhatTheTrackerReports) {
  tracking::EvalConfig eval;
  eval.seed = kSeed;
  humans::Scene scene = cell(kSeed);
  tracking::Calibration stated = tracking::nominal_calibration(scene, eval);
  stated.sensors[1].error_m = 0.08;  // a poor calibration, by its own account
  const double estimate = median_estimate(scene, stated);
  humans::Scene again = cell(kSeed);
  const double residual_only = median_estimate(again, tracking::nominal_calibration(again, eval));
  const std::string figures = mm("stated 80 mm", estimate) + ", " + mm("not stated", residual_only);
  UT_PRINT(figures.c_str());
  CHECK_TEXT(residual_only < 0.08, figures.c_str());  // otherwise the test shows nothing
  DOUBLES_EQUAL(0.08, estimate, 1e-12);
}

TEST_GROUP(ResidualUncertainty){};

TEST(ResidualUncertainty, ReportsTheWorstSensorsOffsetFromTheOthersOnceEachHasEnoughResiduals) {
  tracking::UncertaintyConfig config;
  config.min_samples = 100;
  tracking::ResidualUncertainty u(config);
  // Three sensors, 20 residuals a frame; sensor 1 sits 6 cm off along x, and the fused estimate
  // leaning toward it shifts every residual by -2 cm.
  const Eigen::Vector3d lean(-0.02, 0, 0);
  for (int frame = 0; frame < 10; ++frame) {
    for (std::size_t slot = 0; slot < 3; ++slot) {
      const Eigen::Vector3d bias =
          slot == 1 ? Eigen::Vector3d(0.06, 0, 0) : Eigen::Vector3d::Zero();
      for (int j = 0; j < 20; ++j) {
        const double noise = (j % 2 == 0 ? 1 : -1) * 0.03;  // zero mean over the frame
        u.add(slot, bias + lean + Eigen::Vector3d(noise, -noise, noise));
      }
      u.end_frame(slot, frame / 30.0);
    }
    if (frame < 4) DOUBLES_EQUAL(0, u.estimate_m(), 0);  // 80 residuals < 100 each
  }
  CHECK_EQUAL(200, u.samples(1));
  DOUBLES_EQUAL(0.06, u.estimate_m(), 1e-9);
  // A sensor that stops delivering drops out once its newest frame is older than the window.
  for (int frame = 10; frame < 200; ++frame) {
    for (std::size_t slot = 0; slot < 3; slot += 2) {
      for (int j = 0; j < 20; ++j) u.add(slot, lean);
      u.end_frame(slot, frame / 30.0);
    }
  }
  DOUBLES_EQUAL(0, u.estimate_m(), 1e-9);
}
