// A simulated cell: people (performers) seen by virtual Kinects. Produces every sensor's
// deliveries in arrival order, the ground truth at any time, and the "nominal" extrinsics a
// calibration procedure would have measured (true pose plus a small calibration error).
// Allocates; meant for simulations, tests and benchmarks, not for a cyclic path.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "hybridcell/humans/performer.hpp"
#include "hybridcell/humans/virtual_kinect.hpp"

namespace hybridcell::humans {

struct NominalPose {
  std::uint16_t sensor_id = 0;
  Eigen::Isometry3d cell_from_sensor = Eigen::Isometry3d::Identity();
};

// Kinect skeleton-space axes (x left, y up, z forward) for a sensor at `position` aimed at
// `target`, y as close to cell +z as the view allows.
Eigen::Isometry3d look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target);

// `n` sensors on a circle of `radius_m` around `centre` at `height_m`, aimed at `aim`, with
// ids 1..n, unsynchronised phases and seeds derived from `seed`.
std::vector<KinectConfig> ring_of_sensors(int n, const Eigen::Vector2d& centre, double radius_m,
                                          double height_m, const Eigen::Vector3d& aim,
                                          std::uint64_t seed);

class Scene {
 public:
  void add_sensor(const KinectConfig& config) { sensors_.emplace_back(config); }
  void add_person(std::shared_ptr<const Performer> person) { people_.push_back(std::move(person)); }
  VirtualKinect& sensor(std::size_t i) { return sensors_[i]; }
  const VirtualKinect& sensor(std::size_t i) const { return sensors_[i]; }
  std::size_t sensor_count() const { return sensors_.size(); }

  std::vector<Pose> truth(double t_s) const;
  // Captures every frame of every sensor with capture time < t_end_s, sorted by arrival.
  std::vector<Delivery> run(double t_end_s);
  // True poses perturbed by up to `error_m` / `error_rad` (seeded, reproducible).
  std::vector<NominalPose> nominal_poses(double error_m, double error_rad, std::uint64_t seed) const;

 private:
  std::vector<VirtualKinect> sensors_;
  std::vector<std::shared_ptr<const Performer>> people_;
};

}  // namespace hybridcell::humans
