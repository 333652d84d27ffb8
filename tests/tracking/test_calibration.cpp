// Sensor extrinsics and the tracker's configuration file.
#include <string>

#include "error_of.hpp"
#include "hybridcell/tracking/calibration.hpp"
#include "hybridcell/tracking/tracking_config.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::tracking;

namespace {

using hybridcell::test::error_of;

}  // namespace

TEST_GROUP(Calibration){};

TEST(Calibration, RoundTripsThroughItsFileFormat) {
  Calibration c;
  c.sensors.push_back(sensor_looking_at(4, {3, 0, 2}, {0, 0, 1}));
  const Calibration back = parse_calibration(calibration_to_json(c), "mem");
  const SensorPose* s = back.find(4);
  CHECK(s != nullptr);
  CHECK(back.find(5) == nullptr);
  CHECK((s->cell_from_sensor.matrix() - c.sensors[0].cell_from_sensor.matrix()).norm() < 1e-9);
  // The sensor's optical axis (+z) points from its position at the target.
  const Eigen::Vector3d axis = s->cell_from_sensor.linear().col(2);
  CHECK((axis - Eigen::Vector3d(-3, 0, -1).normalized()).norm() < 1e-9);
  DOUBLES_EQUAL(0, s->error_m, 0);  // not stated: not written, read back as 0
}

TEST(Calibration, CarriesEachSensorsStatedErrorInMillimetres) {
  Calibration c;
  c.sensors.push_back(sensor_looking_at(4, {3, 0, 2}, {0, 0, 1}));
  c.sensors[0].error_m = 0.0123;
  const std::string text = calibration_to_json(c);
  CHECK_TEXT(text.find("\"error_mm\"") != std::string::npos, text.c_str());
  DOUBLES_EQUAL(0.0123, parse_calibration(text, "mem").find(4)->error_m, 1e-12);
  for (const char* bad : {"-1", "\"5\"", "1001"}) {
    const std::string file = std::string("{\"sensors\":[{\"id\":4,\"position_m\":[0,0,0],") +
                             "\"quaternion_wxyz\":[1,0,0,0],\"error_mm\":" + bad + "}]}";
    STRCMP_EQUAL("f.json: sensors[0] (id 4): \"error_mm\" must be a number of mm in 0..1000",
                 error_of([&] { parse_calibration(file, "f.json"); }).c_str());
  }
}

TEST(Calibration, NamesFileSensorAndFieldOfEveryError) {
  STRCMP_EQUAL("f.json: not valid JSON", error_of([] { parse_calibration("{", "f.json"); }).c_str());
  STRCMP_EQUAL("f.json: no sensors",
               error_of([] { parse_calibration("{\"sensors\":[]}", "f.json"); }).c_str());
  STRCMP_EQUAL(
      "f.json: sensors[0] (id 2): \"quaternion_wxyz\" is not unit length (norm 2.000000)",
      error_of([] {
        parse_calibration("{\"sensors\":[{\"id\":2,\"position_m\":[0,0,0],"
                          "\"quaternion_wxyz\":[2,0,0,0]}]}", "f.json");
      }).c_str());
  STRCMP_EQUAL("f.json: sensors[1] (id 2): duplicate id", error_of([] {
                 parse_calibration("{\"sensors\":[{\"id\":2,\"position_m\":[0,0,0],"
                                   "\"quaternion_wxyz\":[1,0,0,0]},{\"id\":2,\"position_m\":[0,0,0],"
                                   "\"quaternion_wxyz\":[1,0,0,0]}]}", "f.json");
               }).c_str());
  STRCMP_EQUAL("f.json: sensors[0] (id 1): \"position_m\" must be an array of 3 numbers",
               error_of([] {
                 parse_calibration("{\"sensors\":[{\"id\":1,\"quaternion_wxyz\":[1,0,0,0]}]}",
                                   "f.json");
               }).c_str());
  // Found by the tracking_config fuzz target: a name that is not a string escaped as
  // nlohmann::json's type_error instead of a CalibrationError naming the file.
  STRCMP_EQUAL("f.json: sensors[0] (id 3): \"name\" must be a string", error_of([] {
                 parse_calibration("{\"sensors\":[{\"id\":3,\"name\":[0,3,2.2],\"position_m\":[0,0,0],"
                                   "\"quaternion_wxyz\":[1,0,0,0]}]}", "f.json");
               }).c_str());
  STRCMP_EQUAL("cannot open calibration file /nonexistent.json",
               error_of([] { load_calibration("/nonexistent.json"); }).c_str());
}

TEST_GROUP(TrackerConfig){};

TEST(TrackerConfig, OverridesOnlyTheKeysItNames) {
  const TrackerConfig c = parse_tracker_config(
      "{\"fusion\":{\"lost_after_s\":0.3},\"limb_radius_m\":{\"ElbowLeft-WristLeft\":0.09}}", "t");
  DOUBLES_EQUAL(0.3, c.fusion.lost_after_s, 1e-12);
  DOUBLES_EQUAL(FusionConfig{}.gate_chi2, c.fusion.gate_chi2, 1e-12);
  DOUBLES_EQUAL(0.09, c.spheres.limb_radius_m[5], 1e-12);
  CHECK_EQUAL(std::string("ElbowLeft-WristLeft"), bone_name(5));
}

TEST(TrackerConfig, RefusesTyposWrongTypesAndValuesOutOfRange) {
  STRCMP_EQUAL("t: fusion.lost_afer_s: unknown key",
               error_of([] { parse_tracker_config("{\"fusion\":{\"lost_afer_s\":1}}", "t"); }).c_str());
  STRCMP_EQUAL("t: spheres.pad_sigmas: must be a number",
               error_of([] { parse_tracker_config("{\"spheres\":{\"pad_sigmas\":\"3\"}}", "t"); }).c_str());
  STRCMP_EQUAL("t: noise.tracked_m: -1.000000 outside [0.000100, 1.000000]",
               error_of([] { parse_tracker_config("{\"noise\":{\"tracked_m\":-1}}", "t"); }).c_str());
  STRCMP_EQUAL("t: unknown section \"fuson\"",
               error_of([] { parse_tracker_config("{\"fuson\":{}}", "t"); }).c_str());
}

TEST(TrackerConfig, ReadsTheFrozenSensorRuleAndRefusesValuesOutOfRange) {
  const TrackerConfig c = parse_tracker_config(
      "{\"fusion\":{\"frozen_after_frames\":5,\"frozen_tolerance_m\":0,\"frozen_hold_s\":2}}", "t");
  LONGS_EQUAL(5, c.fusion.frozen_after_frames);
  DOUBLES_EQUAL(0.0, c.fusion.frozen_tolerance_m, 1e-12);
  DOUBLES_EQUAL(2.0, c.fusion.frozen_hold_s, 1e-12);
  STRCMP_EQUAL("t: fusion.frozen_after_frames: 0.000000 outside [1.000000, 300.000000]",
               error_of([] { parse_tracker_config("{\"fusion\":{\"frozen_after_frames\":0}}", "t"); }).c_str());
  // A tolerance as large as a body tracker's jitter would take a person standing still for a
  // stuck sensor.
  STRCMP_EQUAL("t: fusion.frozen_tolerance_m: 0.020000 outside [0.000000, 0.010000]",
               error_of([] { parse_tracker_config("{\"fusion\":{\"frozen_tolerance_m\":0.02}}", "t"); }).c_str());
}

TEST(TrackerConfig, ReadsTheUncertaintyAndCalibrationCheckSettingsAndWantsFlagsAsBooleans) {
  const TrackerConfig c = parse_tracker_config(
      "{\"uncertainty\":{\"window_frames\":60,\"min_samples\":200,\"window_s\":2},"
      "\"calibration_check\":{\"enabled\":false,\"exclude_knocked\":false,\"period_s\":1,"
      "\"knock_m\":0.08,\"confirm\":3,\"min_matches\":50}}",
      "t");
  LONGS_EQUAL(60, c.fusion.uncertainty.window_frames);
  LONGS_EQUAL(200, c.fusion.uncertainty.min_samples);
  DOUBLES_EQUAL(2.0, c.fusion.uncertainty.window_s, 1e-12);
  CHECK_FALSE(c.calibration_check.enabled);
  CHECK_FALSE(c.calibration_check.exclude_knocked);
  DOUBLES_EQUAL(1.0, c.calibration_check.period_s, 1e-12);
  DOUBLES_EQUAL(0.08, c.calibration_check.monitor.knock_m, 1e-12);
  LONGS_EQUAL(3, c.calibration_check.monitor.confirm);
  LONGS_EQUAL(50, c.calibration_check.monitor.min_matches);
  DOUBLES_EQUAL(MonitorConfig{}.ratio, c.calibration_check.monitor.ratio, 1e-12);
  STRCMP_EQUAL("t: calibration_check.enabled: must be true or false",
               error_of([] {
                 parse_tracker_config("{\"calibration_check\":{\"enabled\":1}}", "t");
               }).c_str());
  STRCMP_EQUAL("t: calibration_check.knock_mm: unknown key",
               error_of([] {
                 parse_tracker_config("{\"calibration_check\":{\"knock_mm\":50}}", "t");
               }).c_str());
  // The residual ring holds at most kMaxWindowFrames frames per sensor.
  STRCMP_EQUAL("t: uncertainty.window_frames: 500.000000 outside [1.000000, 128.000000]",
               error_of([] {
                 parse_tracker_config("{\"uncertainty\":{\"window_frames\":500}}", "t");
               }).c_str());
}

TEST(TrackerConfig, ShippedDefaultFileLoads) {
  const TrackerConfig c = load_tracker_config(HC_TRACKING_CONFIG_DIR "/tracking.json");
  CHECK(c.fusion.lost_after_s > 0);
  // The shipped file states the built-in defaults of the check and the uncertainty estimate.
  CHECK(c.calibration_check.enabled);
  CHECK(c.calibration_check.exclude_knocked);
  LONGS_EQUAL(UncertaintyConfig{}.window_frames, c.fusion.uncertainty.window_frames);
  DOUBLES_EQUAL(MonitorConfig{}.knock_m, c.calibration_check.monitor.knock_m, 1e-12);
  const Calibration cal = load_calibration(HC_TRACKING_CONFIG_DIR "/sensors.json");
  CHECK(cal.sensors.size() >= 4);
}
