// libFuzzer target: the tracker's user-edited JSON files, tracking.json (parse_tracker_config)
// and sensors.json (parse_calibration), from the same bytes. Their contract: a valid result or
// their own error type naming the file; any other exception escaping is a finding, and every
// accepted sensor pose must be a finite rigid transform with a unique id, and an accepted
// frozen-sensor rule one that can trip.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

#include "hybridcell/tracking/calibration.hpp"
#include "hybridcell/tracking/tracking_config.hpp"

using namespace hybridcell::tracking;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const TrackerConfig t = parse_tracker_config(text, "fuzz/tracking.json");
    // The frozen-sensor rule must stay one that can trip: at least one repeat, a finite,
    // non-negative tolerance and hold.
    const FusionConfig& f = t.fusion;
    if (f.frozen_after_frames < 1 || !(f.frozen_tolerance_m >= 0) || !(f.frozen_hold_s >= 0)) __builtin_trap();
  } catch (const ConfigError& e) {
    if (std::string(e.what()).empty()) __builtin_trap();
  }
  Calibration c;
  try {
    c = parse_calibration(text, "fuzz/sensors.json");
  } catch (const CalibrationError& e) {
    if (std::string(e.what()).empty()) __builtin_trap();
    return 0;
  }
  std::set<std::uint16_t> ids;
  for (const SensorPose& s : c.sensors) {
    if (!ids.insert(s.sensor_id).second) __builtin_trap();
    const auto& m = s.cell_from_sensor.matrix();
    if (!m.allFinite()) __builtin_trap();
    const double det = s.cell_from_sensor.linear().determinant();
    if (std::abs(det - 1.0) > 1e-6) __builtin_trap();
  }
  return 0;
}
