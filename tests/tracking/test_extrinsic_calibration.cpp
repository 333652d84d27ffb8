// Extrinsic calibration from a person walking through the shared views (extrinsic_calibration.hpp):
// recovery from a badly wrong start, and refusals of input that cannot determine the poses.
#include <cmath>
#include <memory>
#include <string>

#include "error_of.hpp"
#include "fusion_fixtures.hpp"
#include "hybridcell/tracking/calibration_eval.hpp"
#include "hybridcell/tracking/extrinsic_calibration.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::tracking;

namespace {

constexpr double kDeg = M_PI / 180.0;

// A person who does not move: the walker's pose nearest the cell centre, held.
class StandingStill final : public humans::Performer {
 public:
  explicit StandingStill(humans::Pose pose) : pose_(pose) {}
  humans::Pose pose_at(double) const override { return pose_; }

 private:
  humans::Pose pose_;
};

std::string error_of(const std::vector<hw::SkeletonFrame>& frames, const Calibration& start) {
  return test::error_of([&] { (void)calibrate_extrinsics(frames, start, 1); });
}

}  // namespace

TEST_GROUP(ExtrinsicCalibration){};

TEST(ExtrinsicCalibration, FitsTheRigidMotionOfNoiseFreePointsExactly) {
  const Eigen::Isometry3d truth = Eigen::Translation3d(0.3, -1.2, 2.0) *
                                  Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  std::vector<Eigen::Vector3d> a, b;
  for (int i = 0; i < 10; ++i) {
    b.emplace_back(std::sin(i), std::cos(3 * i), 0.1 * i);
    a.push_back(truth * b.back());
  }
  const Eigen::Isometry3d fit = fit_rigid(a, b, std::vector<double>(a.size(), 1.0));
  CHECK((fit.matrix() - truth.matrix()).norm() < 1e-9);
}

TEST(ExtrinsicCalibration,
     RecoversEverySensorFromThirtySecondsOfWalkingStartedTwentyCentimetresAndTenDegreesOff) {
  humans::Scene scene = walking_scene(4, 42, test::clip("01_01.bvh"));
  const Calibration start = perturbed_calibration(scene, 1, 0.20, 10 * kDeg, 42);
  const CalibrationErrors before = calibration_errors(start, scene);
  DOUBLES_EQUAL(0.20, before.max_m, 1e-9);
  const ExtrinsicResult r = calibrate_extrinsics(frames_of(scene.run(30.0)), start, 1);
  const CalibrationErrors after = calibration_errors(r.calibration, scene);
  std::printf("\ncalibration error after: %.1f mm, %.3f deg; residual per sensor (mm):",
              after.max_m * 1e3, after.max_rad / kDeg);
  for (const SensorResidual& s : r.sensors) std::printf(" %u: %.1f", s.sensor_id, s.rms_m * 1e3);
  std::printf("\n");
  CHECK(after.max_m <= 0.010);
  CHECK(after.max_rad <= 0.5 * kDeg);
  LONGS_EQUAL(4, r.sensors.size());
  for (const SensorResidual& s : r.sensors) {
    CHECK(s.matches > 1000);
    CHECK(s.rms_m > 0.01 && s.rms_m < 0.15);  // two sensors' joint noise, not a misfit
  }
  // The reference is the anchor: it keeps its surveyed pose.
  DOUBLES_EQUAL(0, r.sensors[0].moved_m, 1e-12);
}

TEST(ExtrinsicCalibration, RefusesTooFewSharedFramesNamingTheSensor) {
  humans::Scene scene = walking_scene(4, 43, test::clip("01_01.bvh"));
  const Calibration start = perturbed_calibration(scene, 1, 0.20, 10 * kDeg, 43);
  const std::string e = error_of(frames_of(scene.run(2.0)), start);
  CHECK_TEXT(e.find("cannot be located") != std::string::npos, e.c_str());
  CHECK_TEXT(e.find("shared frames with one person (need 150)") != std::string::npos, e.c_str());
}

TEST(ExtrinsicCalibration, RefusesAPersonStandingStillAsDegenerateMotion) {
  humans::Scene walk = walking_scene(4, 44, test::clip("01_01.bvh"));
  humans::Scene scene;
  for (std::size_t i = 0; i < walk.sensor_count(); ++i) scene.add_sensor(walk.sensor(i).config());
  humans::Pose still = walk.truth(0.0)[0];
  for (double t = 0; t < 30; t += 0.1) {
    const humans::Pose p = walk.truth(t)[0];
    if (p[0].head<2>().norm() < still[0].head<2>().norm()) still = p;
  }
  scene.add_person(std::make_shared<StandingStill>(still));
  const Calibration start = perturbed_calibration(scene, 1, 0.20, 10 * kDeg, 44);
  const std::string e = error_of(frames_of(scene.run(30.0)), start);
  CHECK_TEXT(e.find("degenerate motion: the person's path spans") != std::string::npos, e.c_str());
}

TEST(ExtrinsicCalibration, RefusesAReferenceSensorThatIsNotCalibrated) {
  Calibration start;
  start.sensors.push_back(sensor_looking_at(2, {3, 0, 2}, {0, 0, 1}));
  start.sensors.push_back(sensor_looking_at(3, {-3, 0, 2}, {0, 0, 1}));
  STRCMP_EQUAL("reference sensor 1 is not in the initial calibration", error_of({}, start).c_str());
}
