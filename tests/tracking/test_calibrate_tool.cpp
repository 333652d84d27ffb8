// calibrate_sensors as a process: from a recording of 30 s of simulated walking and a start file
// 20 cm and 10 deg off on every sensor but the reference, it writes the calibration the tracker
// reads (checked against the simulator's true poses) and prints the residual per sensor; on a
// recording too short to determine the poses it names the problem and writes nothing.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>

#include "fusion_fixtures.hpp"
#include "hybridcell/hw/skeleton_recording.hpp"
#include "hybridcell/tracking/calibration_eval.hpp"
#include "hybridcell/tracking/evaluation.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::tracking;

namespace {

const std::string kBin = HC_BIN_DIR;

std::string temp(const char* name) {
  return "/tmp/hc_calib_" + std::to_string(::getpid()) + "_" + name;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Runs `args` with stdout and stderr into `log`; returns the exit code.
int run_tool(const std::string& args, const std::string& log) {
  const int rc = std::system((kBin + "/calibrate_sensors " + args + " >" + log + " 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

void write_recording(humans::Scene& scene, double seconds, const std::string& rec) {
  hw::SkeletonRecorder out;
  std::string error;
  CHECK_TEXT(out.open(rec, &error), error.c_str());
  for (const humans::Delivery& d : scene.run(seconds)) {
    CHECK(out.write(static_cast<std::uint64_t>(std::llround(d.arrival_s * 1e6)), d.frame));
  }
  out.close();
}

// Records `seconds` of the walking scene and writes the start calibration; returns the scene.
humans::Scene record(double seconds, const std::string& rec, const std::string& start) {
  humans::Scene scene = walking_scene(4, 45, test::clip("01_01.bvh"));
  write_recording(scene, seconds, rec);
  std::ofstream(start) << calibration_to_json(
      perturbed_calibration(scene, 1, 0.20, 10 * M_PI / 180, 45));
  return scene;
}

}  // namespace

TEST_GROUP(CalibrateSensorsTool){};

TEST(CalibrateSensorsTool, WritesTheCalibrationTheTrackerReadsAndPrintsTheResidualPerSensor) {
  const std::string rec = temp("rec.jsonl"), start = temp("start.json"), out = temp("out.json"),
                    log = temp("log");
  const humans::Scene scene = record(30, rec, start);
  LONGS_EQUAL(
      0,
      run_tool("--recording " + rec + " --initial " + start + " --reference 1 --out " + out, log));
  const std::string text = read_file(log);
  for (const char* s : {"sensor 1 (kinect1): residual", "sensor 2 (kinect2): residual",
                        "sensor 3 (kinect3): residual", "sensor 4 (kinect4): residual", "wrote"}) {
    CHECK_TEXT(text.find(s) != std::string::npos, text.c_str());
  }
  const CalibrationErrors e = calibration_errors(load_calibration(out), scene);
  std::printf("\ncalibrate_sensors: %.1f mm, %.3f deg from the true poses\n", e.max_m * 1e3,
              e.max_rad * 180 / M_PI);
  CHECK(e.max_m <= 0.010);
  CHECK(e.max_rad <= 0.5 * M_PI / 180);
  // Every sensor's offset from the others is stated in the file (the tracker's uncertainty
  // floor): a calibrated cell's few mm to 2 cm (calibration_monitor.hpp), never 0.
  for (const SensorPose& s : load_calibration(out).sensors) {
    std::printf("sensor %u: error_mm %.1f\n", s.sensor_id, s.error_m * 1e3);
    CHECK_TEXT(s.error_m > 0 && s.error_m <= 0.03, text.c_str());
  }
  for (const std::string& f : {rec, start, out, log}) std::remove(f.c_str());
}

TEST(CalibrateSensorsTool, NamesTheProblemAndWritesNothingForARecordingTooShort) {
  const std::string rec = temp("rec.jsonl"), start = temp("start.json"), out = temp("out.json"),
                    log = temp("log");
  (void)record(2, rec, start);
  LONGS_EQUAL(
      2,
      run_tool("--recording " + rec + " --initial " + start + " --reference 1 --out " + out, log));
  const std::string text = read_file(log);
  CHECK_TEXT(text.find("cannot be located from the recording") != std::string::npos, text.c_str());
  CHECK_TEXT(text.find("nothing written") != std::string::npos, text.c_str());
  CHECK(::access(out.c_str(), F_OK) != 0);
  for (const std::string& f : {rec, start, log}) std::remove(f.c_str());
}

TEST(CalibrateSensorsTool, CheckModeNamesTheSensorKnockedDuringARecordingAndExitsThree) {
  const std::string rec = temp("run.jsonl"), cal = temp("cal.json"), log = temp("log");
  humans::Scene scene =
      benchmark_scene(4, 46, test::clip("01_01.bvh"), test::clip("Boxing_Toes.bvh"));
  scene.sensor(2).add_fault({humans::FaultKind::kShifted, 8.0, 1e9, 0.10});
  write_recording(scene, 16, rec);
  EvalConfig eval;
  eval.seed = 46;
  std::ofstream(cal) << calibration_to_json(nominal_calibration(scene, eval));
  LONGS_EQUAL(3, run_tool("--check --recording " + rec + " --calibration " + cal, log));
  const std::string text = read_file(log);
  CHECK_TEXT(text.find("sensor 3 (kinect3) knocked") != std::string::npos, text.c_str());
  CHECK_TEXT(text.find("sensor 1 (kinect1) knocked") == std::string::npos, text.c_str());
  for (const std::string& f : {rec, cal, log}) std::remove(f.c_str());
}
