// Shared inputs of the fusion and frozen-sensor tests: the mocap clips, a boxer watched by a ring
// of virtual Kinects, and hand-made frames from one sensor with identity extrinsics.
#pragma once

#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "hybridcell/humans/scene.hpp"
#include "hybridcell/tracking/fusion.hpp"

namespace hybridcell::test {

using protocol::TrackingState;

inline std::shared_ptr<const humans::KinectClip> clip(const char* name) {
  static std::shared_ptr<const humans::KinectClip> walker, boxer;
  auto& c = std::string(name) == "01_01.bvh" ? walker : boxer;
  if (!c) {
    c = std::make_shared<humans::KinectClip>(
        humans::load_kinect_clip(std::string(humans::kMocapDir) + "/" + name));
  }
  return c;
}

inline humans::Scene boxer_scene(int sensors, std::uint64_t seed) {
  humans::Scene s;
  for (const auto& c : humans::ring_of_sensors(sensors, {0, 0}, 3.0, 2.2, {0, 0, 1}, seed)) {
    s.add_sensor(c);
  }
  humans::Placement p;
  p.yaw_rad = -M_PI / 2;
  s.add_person(std::make_shared<humans::ClipPerformer>(clip("Boxing_Toes.bvh"), p));
  return s;
}

// One body seen by sensor 1 (identity extrinsics): `pose` shifted by `offset`, with a sensor's
// jitter of `jitter_m` per axis (uniform, seeded by `seq`: a real body is never bit-identical
// from frame to frame, and the frozen-sensor rule relies on that).
inline hw::SkeletonFrame frame_of(const humans::Pose& pose, const Eigen::Vector3d& offset, double t_s,
                                  std::uint32_t seq, bool visible = true, double jitter_m = 0.002) {
  hw::SkeletonFrame f;
  f.sensor_id = 1;
  f.frame_seq = seq;
  f.capture_time_us = static_cast<std::uint64_t>(std::llround(t_s * 1e6));
  if (!visible) return f;
  f.body_count = 1;
  f.bodies[0].body_id = 5;
  std::mt19937 rng(seq);
  std::uniform_real_distribution<double> jitter(-jitter_m, jitter_m);
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    const Eigen::Vector3d p = pose[j] + offset + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
    f.bodies[0].joints[j] = {{p.x(), p.y(), p.z()}, hw::JointState::kTracked};
  }
  return f;
}

inline tracking::Calibration identity_calibration() {
  tracking::Calibration c;
  c.sensors.push_back(tracking::SensorPose{1, "s1", Eigen::Isometry3d::Identity()});
  return c;
}

inline std::uint64_t us(double s) { return static_cast<std::uint64_t>(std::llround(s * 1e6)); }

inline TrackingState state_at(const tracking::HumanTracker& t, double now_s, std::size_t* count = nullptr) {
  tracking::FusedHumans f;
  t.snapshot(us(now_s), &f);
  if (count != nullptr) *count = f.count;
  return f.count > 0 ? f.tracks[0].state : TrackingState::kLost;
}

}  // namespace hybridcell::test
