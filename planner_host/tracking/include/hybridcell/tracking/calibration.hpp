// Sensor extrinsics: where each skeleton sensor sits in the cell frame, read from a calibration
// file the user edits (format in docs/tracking.md, default config/tracking/sensors.json):
//
//   {"sensors":[{"id":1,"name":"north","position_m":[x,y,z],"quaternion_wxyz":[w,x,y,z],
//                "error_mm":E}]}
//
// error_mm (optional, 0..1000): the calibration's own figure for how far this sensor's view sits
// from the others' (calibrate_sensors writes the median residual offset of its pairs over the
// calibration recording); the tracker never reports an uncertainty below the largest one.
//
// cell_from_sensor maps sensor-frame points (Kinect skeleton space) into the cell frame (m).
// Loading allocates and throws CalibrationError with file, sensor and field named; nothing else
// here throws.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace hybridcell::tracking {

class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SensorPose {
  std::uint16_t sensor_id = 0;
  std::string name;
  Eigen::Isometry3d cell_from_sensor = Eigen::Isometry3d::Identity();
  double error_m = 0;  // the file's error_mm in m; 0: not stated
};

struct Calibration {
  std::vector<SensorPose> sensors;
  // nullptr if the id is not calibrated (its frames must be dropped).
  const SensorPose* find(std::uint16_t sensor_id) const;
};

// `source` names the text in error messages (usually the file path).
Calibration parse_calibration(const std::string& text, const std::string& source);
Calibration load_calibration(const std::string& path);
std::string calibration_to_json(const Calibration& calibration);

// A sensor at `position` looking at `target` with its y axis as close to cell +z as possible.
SensorPose sensor_looking_at(std::uint16_t id, const Eigen::Vector3d& position,
                             const Eigen::Vector3d& target);

}  // namespace hybridcell::tracking
