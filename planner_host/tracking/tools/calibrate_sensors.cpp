// calibrate_sensors: every skeleton sensor's pose in the cell frame from a recording of one
// person walking through the shared views (tracking/extrinsic_calibration.hpp), anchored by one
// surveyed sensor; or, with --check, a recording of the running cell scanned for a knocked
// sensor (tracking/calibration_monitor.hpp).
//
//   calibrate_sensors --recording rec.jsonl --initial sensors.json --reference ID --out new.json
//   calibrate_sensors --check --recording rec.jsonl --calibration sensors.json [--window S]
//
// The initial file gives the sensors' ids and names and the reference's surveyed pose; the other
// poses in it may be far off (they are only compared with the result). Prints every pair's
// matches, every sensor's residual, its offset from the others with the new poses (written to
// the file as error_mm, calibration.hpp) and how far it moved, then a JSON summary line. Exit
// codes: 0 done (check: no knocked sensor), 2 bad options, unreadable files or input that cannot
// determine the poses (a message naming the sensor and the reason; nothing is written),
// 3 check: a sensor was knocked.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hybridcell/hw/skeleton_recording.hpp"
#include "hybridcell/tracking/calibration_monitor.hpp"
#include "hybridcell/tracking/extrinsic_calibration.hpp"

namespace {

using namespace hybridcell;
constexpr double kDeg = M_PI / 180.0;

struct Options {
  std::string recording, initial, out, calibration;
  bool check = false;
  long reference = -1;
  double window_s = 3.0;
};

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "calibrate_sensors: %s\n", what.c_str());
  std::exit(2);
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail(a + " needs a value");
      return argv[++i];
    };
    char* end = nullptr;
    if (a == "--recording")
      o.recording = value();
    else if (a == "--initial")
      o.initial = value();
    else if (a == "--out")
      o.out = value();
    else if (a == "--calibration")
      o.calibration = value();
    else if (a == "--check")
      o.check = true;
    else if (a == "--reference") {
      const std::string v = value();
      o.reference = std::strtol(v.c_str(), &end, 10);
      if (*end != '\0' || o.reference < 0 || o.reference > 65535)
        fail("--reference needs a sensor id 0..65535");
    } else if (a == "--window") {
      const std::string v = value();
      o.window_s = std::strtod(v.c_str(), &end);
      if (*end != '\0' || !(o.window_s >= 0.5 && o.window_s <= 60))
        fail("--window needs 0.5..60 s");
    } else {
      fail("unknown option " + a);
    }
  }
  if (o.recording.empty()) fail("--recording FILE is required");
  if (o.check && o.calibration.empty()) fail("--check needs --calibration FILE");
  if (!o.check && (o.initial.empty() || o.out.empty() || o.reference < 0)) {
    fail("calibration needs --initial FILE, --reference ID and --out FILE");
  }
  return o;
}

struct Arrival {
  std::uint64_t arrival_us;
  hw::SkeletonFrame frame;
};

std::vector<Arrival> read_recording(const std::string& path) {
  hw::SkeletonReplayer replay;
  std::string error;
  if (!replay.open(path, &error)) fail(error);
  std::vector<Arrival> out;
  Arrival a{};
  int bad = 0;
  for (;;) {
    const hw::ReplayStatus s = replay.next(&a.arrival_us, &a.frame);
    if (s == hw::ReplayStatus::kEnd) break;
    if (s == hw::ReplayStatus::kBadLine) {
      if (++bad <= 5)
        std::fprintf(stderr, "calibrate_sensors: skipped %s\n", replay.last_error().c_str());
      continue;
    }
    out.push_back(a);
  }
  std::printf("calibrate_sensors: %zu frames from %s (%d bad lines skipped)\n", out.size(),
              path.c_str(), bad);
  return out;
}

tracking::Calibration load(const std::string& path) {
  try {
    return tracking::load_calibration(path);
  } catch (const tracking::CalibrationError& e) {
    fail(e.what());
  }
}

// Each sensor's stated error (SensorPose::error_m): the median, over the recording evaluated
// every 0.5 s, of its residual offset against the others (CalibrationMonitor's score) with the
// new calibration: how far its view still sits from the consensus, which the tracker then never
// reports an uncertainty below. 0 for a sensor never scored.
void state_errors(const std::vector<Arrival>& arrivals, tracking::Calibration* calibration) {
  tracking::CalibrationMonitor monitor(*calibration, tracking::MonitorConfig{});
  std::vector<std::vector<double>> scores(calibration->sensors.size());
  constexpr std::uint64_t kEveryUs = 500000;
  std::uint64_t next = arrivals.empty() ? 0 : arrivals.front().arrival_us + kEveryUs;
  const auto evaluate = [&](std::uint64_t now) {
    const std::vector<tracking::SensorCheck>& checks = monitor.evaluate(now);
    for (std::size_t i = 0; i < checks.size(); ++i) {
      if (checks[i].scored_pairs > 0) scores[i].push_back(checks[i].score_m);
    }
  };
  for (const Arrival& a : arrivals) {
    for (; next <= a.arrival_us; next += kEveryUs) evaluate(next);
    monitor.add_frame(a.frame);
  }
  evaluate(next);
  for (std::size_t i = 0; i < scores.size(); ++i) {
    std::vector<double>& v = scores[i];
    if (v.empty()) continue;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    // Rounded up to 0.1 mm, so the file never states less than was measured.
    calibration->sensors[i].error_m = std::ceil(v[v.size() / 2] * 1e4) * 1e-4;
  }
}

int calibrate(const Options& o) {
  const tracking::Calibration initial = load(o.initial);
  const std::vector<Arrival> arrivals = read_recording(o.recording);
  std::vector<hw::SkeletonFrame> frames;
  frames.reserve(arrivals.size());
  for (const Arrival& a : arrivals) frames.push_back(a.frame);
  tracking::ExtrinsicResult r;
  try {
    r = tracking::calibrate_extrinsics(frames, initial, static_cast<std::uint16_t>(o.reference));
  } catch (const tracking::CalibrationError& e) {
    fail(std::string(e.what()) + "; nothing written");
  }
  state_errors(arrivals, &r.calibration);
  nlohmann::json summary{{"reference", o.reference}, {"iterations", r.iterations}};
  for (const tracking::PairEstimate& p : r.pairs) {
    std::printf("pair %u-%u: %d shared frames, %zu joint matches, %zu inliers, rms %.1f mm%s%s\n",
                p.a, p.b, p.shared_frames, p.matches, p.inliers, p.rms_m * 1e3,
                p.used ? "" : ", not used: ", p.problem.c_str());
  }
  for (std::size_t i = 0; i < r.sensors.size(); ++i) {
    const tracking::SensorResidual& s = r.sensors[i];
    const double error_mm = r.calibration.sensors[i].error_m * 1e3;
    std::printf(
        "sensor %u (%s): residual %.1f mm over %zu joint matches, offset from the others %.1f mm, "
        "%s %.1f mm, %.2f deg\n",
        s.sensor_id, initial.sensors[i].name.c_str(), s.rms_m * 1e3, s.matches, error_mm,
        s.sensor_id == o.reference ? "reference, moved" : "moved from the initial file by",
        s.moved_m * 1e3, s.moved_rad / kDeg);
    summary["residual_mm"][std::to_string(s.sensor_id)] = s.rms_m * 1e3;
    summary["error_mm"][std::to_string(s.sensor_id)] = error_mm;
  }
  // Written whole or not at all: a tracker never reads half a calibration.
  const std::string tmp = o.out + ".tmp";
  FILE* f = std::fopen(tmp.c_str(), "w");
  const std::string text = tracking::calibration_to_json(r.calibration) + "\n";
  if (f == nullptr || std::fwrite(text.data(), 1, text.size(), f) != text.size() ||
      std::fclose(f) != 0 || std::rename(tmp.c_str(), o.out.c_str()) != 0) {
    (void)std::remove(tmp.c_str());
    fail("cannot write " + o.out);
  }
  std::printf("calibrate_sensors: wrote %s\n%s\n", o.out.c_str(), summary.dump().c_str());
  return 0;
}

int check(const Options& o) {
  const tracking::Calibration calibration = load(o.calibration);
  const std::vector<Arrival> arrivals = read_recording(o.recording);
  tracking::MonitorConfig config;
  config.window_s = o.window_s;
  tracking::CalibrationMonitor monitor(calibration, config);
  constexpr std::uint64_t kEveryUs = 500000;
  const std::uint64_t t0 = arrivals.empty() ? 0 : arrivals.front().arrival_us;
  std::uint64_t next = t0 + kEveryUs;
  std::vector<bool> reported(calibration.sensors.size(), false);
  nlohmann::json knocked = nlohmann::json::array();
  const auto evaluate = [&](std::uint64_t now) {
    const std::vector<tracking::SensorCheck>& checks = monitor.evaluate(now);
    for (std::size_t i = 0; i < checks.size(); ++i) {
      if (!checks[i].knocked || reported[i]) continue;
      reported[i] = true;
      std::printf("t=%.1f s: sensor %u (%s) knocked: residual offset %.0f mm over %d pairs\n",
                  static_cast<double>(now - t0) * 1e-6, checks[i].sensor_id,
                  calibration.sensors[i].name.c_str(), checks[i].score_m * 1e3,
                  checks[i].scored_pairs);
      knocked.push_back(
          {{"sensor", checks[i].sensor_id}, {"t_s", static_cast<double>(now - t0) * 1e-6}});
    }
  };
  for (const Arrival& a : arrivals) {
    for (; next <= a.arrival_us; next += kEveryUs) evaluate(next);
    monitor.add_frame(a.frame);
  }
  evaluate(next);
  std::printf("%s\n", nlohmann::json{{"knocked", knocked}}.dump().c_str());
  return knocked.empty() ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    return o.check ? check(o) : calibrate(o);
  } catch (const std::exception& e) {
    fail(e.what());
  }
}
