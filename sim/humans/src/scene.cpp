#include "hybridcell/humans/scene.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace hybridcell::humans {

Eigen::Isometry3d look_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - position).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (std::abs(z.dot(up)) > 0.99) up = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d x = up.cross(z).normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = z.cross(x);
  pose.linear().col(2) = z;
  pose.translation() = position;
  return pose;
}

std::vector<KinectConfig> ring_of_sensors(int n, const Eigen::Vector2d& centre, double radius_m,
                                          double height_m, const Eigen::Vector3d& aim,
                                          std::uint64_t seed) {
  std::vector<KinectConfig> out;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 1.0 / 30.0);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n - M_PI / 2;  // the first sensor faces the cell from -y
    KinectConfig c;
    c.sensor_id = static_cast<std::uint16_t>(i + 1);
    c.cell_from_sensor = look_at(
        {centre.x() + radius_m * std::cos(a), centre.y() + radius_m * std::sin(a), height_m}, aim);
    c.phase_s = phase(rng);
    c.latency_s = 0.05 + 0.01 * (i % 4);  // each bridge and cable its own latency, 50-80 ms
    c.seed = seed * 1000 + static_cast<std::uint64_t>(i) + 1;
    out.push_back(c);
  }
  return out;
}

std::vector<Pose> Scene::truth(double t_s) const {
  std::vector<Pose> poses;
  poses.reserve(people_.size());
  for (const auto& p : people_) poses.push_back(p->pose_at(t_s));
  return poses;
}

std::vector<Delivery> Scene::run(double t_end_s) {
  std::vector<Delivery> out;
  for (VirtualKinect& s : sensors_) {
    while (s.next_capture_s() < t_end_s) {
      const std::vector<Pose> poses = truth(s.next_capture_s());
      if (auto d = s.capture(poses)) out.push_back(*d);
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Delivery& a, const Delivery& b) { return a.arrival_s < b.arrival_s; });
  return out;
}

std::vector<NominalPose> Scene::nominal_poses(double error_m, double error_rad,
                                              std::uint64_t seed) const {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<NominalPose> out;
  for (const VirtualKinect& s : sensors_) {
    NominalPose n;
    n.sensor_id = s.config().sensor_id;
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Eigen::AngleAxisd tilt(error_rad * u(rng), axis);
    n.cell_from_sensor = s.config().cell_from_sensor;
    n.cell_from_sensor.linear() = n.cell_from_sensor.linear() * tilt.toRotationMatrix();
    n.cell_from_sensor.translation() += error_m * Eigen::Vector3d(u(rng), u(rng), u(rng));
    out.push_back(n);
  }
  return out;
}

}  // namespace hybridcell::humans
