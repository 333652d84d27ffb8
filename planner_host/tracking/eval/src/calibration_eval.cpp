#include "hybridcell/tracking/calibration_eval.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "hybridcell/tracking/extrinsic_calibration.hpp"

namespace hybridcell::tracking {

humans::Scene walking_scene(int sensors, std::uint64_t seed,
                            const std::shared_ptr<const humans::KinectClip>& walker) {
  humans::Scene scene;
  for (const humans::KinectConfig& c :
       humans::ring_of_sensors(sensors, {0, 0}, 3.0, 2.2, {0, 0, 1.0}, seed)) {
    scene.add_sensor(c);
  }
  humans::Placement a;
  a.yaw_rad = M_PI / 2;
  a.path_scale = 0.5;
  scene.add_person(std::make_shared<humans::ClipPerformer>(walker, a));
  return scene;
}

Calibration perturbed_calibration(const humans::Scene& scene, std::uint16_t reference_id,
                                  double error_m, double error_rad, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Calibration c;
  for (std::size_t i = 0; i < scene.sensor_count(); ++i) {
    const humans::KinectConfig& k = scene.sensor(i).config();
    SensorPose p;
    p.sensor_id = k.sensor_id;
    p.name = "kinect" + std::to_string(k.sensor_id);
    p.cell_from_sensor = k.cell_from_sensor;
    const Eigen::Vector3d shift = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    if (k.sensor_id != reference_id) {
      p.cell_from_sensor.translation() += error_m * shift;
      p.cell_from_sensor.linear() =
          p.cell_from_sensor.linear() * Eigen::AngleAxisd(error_rad, axis).toRotationMatrix();
    }
    c.sensors.push_back(p);
  }
  return c;
}

CalibrationErrors calibration_errors(const Calibration& estimate, const humans::Scene& scene) {
  CalibrationErrors e;
  for (std::size_t i = 0; i < scene.sensor_count(); ++i) {
    const humans::KinectConfig& k = scene.sensor(i).config();
    const SensorPose* s = estimate.find(k.sensor_id);
    if (s == nullptr) {
      e.max_m = e.max_rad = INFINITY;
      continue;
    }
    e.max_m = std::max(e.max_m, distance_between(s->cell_from_sensor, k.cell_from_sensor));
    e.max_rad = std::max(e.max_rad, rotation_between(s->cell_from_sensor, k.cell_from_sensor));
  }
  return e;
}

KnockResult run_knock_check(humans::Scene& scene, const Calibration& calibration,
                            const KnockRun& run, const MonitorConfig& config) {
  CalibrationMonitor monitor(calibration, config);
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(run.turn_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const auto knock_us = static_cast<std::uint64_t>(run.knock_s * 1e6);
  KnockResult r;
  std::vector<bool> reported(scene.sensor_count() + 1, false);
  double next_s = run.evaluate_every_s;
  const auto check = [&](double t_s) {
    const auto now_us = static_cast<std::uint64_t>(std::llround(t_s * 1e6));
    const std::vector<SensorCheck>& checks = monitor.evaluate(now_us);
    for (std::size_t i = 0; i < checks.size(); ++i) {
      const SensorCheck& c = checks[i];
      if (t_s < run.knock_s) r.clean_score_max_m = std::max(r.clean_score_max_m, c.score_m);
      if (!c.knocked || reported[i]) continue;
      reported[i] = true;
      if (c.sensor_id == run.knocked_id && t_s >= run.knock_s) {
        r.detect_s = t_s - run.knock_s;
      } else {
        ++r.false_alarms;
      }
    }
  };
  for (humans::Delivery d : scene.run(run.seconds)) {
    while (next_s <= d.arrival_s) {
      check(next_s);
      next_s += run.evaluate_every_s;
    }
    if (d.frame.sensor_id == run.knocked_id && d.frame.capture_time_us >= knock_us) {
      for (std::size_t b = 0; b < d.frame.body_count; ++b) {
        for (hw::JointSample& j : d.frame.bodies[b].joints) {
          const Eigen::Vector3d p =
              turn * Eigen::Vector3d(j.position_m[0], j.position_m[1], j.position_m[2]);
          j.position_m = {p.x(), p.y(), p.z()};
        }
      }
    }
    monitor.add_frame(d.frame);
  }
  return r;
}

std::vector<hw::SkeletonFrame> frames_of(const std::vector<humans::Delivery>& deliveries) {
  std::vector<hw::SkeletonFrame> out;
  out.reserve(deliveries.size());
  for (const humans::Delivery& d : deliveries) out.push_back(d.frame);
  return out;
}

}  // namespace hybridcell::tracking
