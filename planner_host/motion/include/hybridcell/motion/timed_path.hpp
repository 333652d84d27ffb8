// A timed joint-space path: samples (t, q, qd) with straight-line interpolation between them,
// and the time parameterisation that produces one from a geometric polyline.
//
// Timing: each polyline segment is one synchronised trapezoidal profile (all joints start and
// stop together; the robot is at rest at every polyline vertex), limited per joint by
// speed_fraction x max_speed and accel_fraction x min(max_accel, max_decel) of the robot file.
// Cost O(samples); allocates (host only).
#pragma once

#include <cstddef>
#include <vector>

#include "hybridcell/hw/motion_job.hpp"
#include "hybridcell/safety/robot_model.hpp"

namespace hybridcell::motion {

using hw::JointArray;

struct TimedPath {
  std::size_t joint_count = 0;
  std::vector<double> t_s;     // strictly increasing, t_s.front() == 0
  std::vector<JointArray> q;   // rad, one per t_s
  std::vector<JointArray> qd;  // rad/s, one per t_s (profile velocity at the sample)

  [[nodiscard]] bool empty() const { return t_s.empty(); }
  [[nodiscard]] double duration_s() const { return t_s.empty() ? 0.0 : t_s.back(); }
  // Position and velocity at t (clamped to [0, duration]); linear between samples. False when
  // the path is empty.
  bool sample(double t, JointArray* q_out, JointArray* qd_out = nullptr) const;
  // Appends `other`, shifted to start at this path's end (its first sample is dropped when it
  // equals this path's last posture).
  void append(const TimedPath& other);
};

struct TimingConfig {
  double speed_fraction = 0.6;  // (0, 1] of each joint's max speed
  double accel_fraction = 1.0;  // (0, 1] of min(max_accel, max_decel)
  double sample_s = 0.01;       // sample spacing of the output, s
};

// Times the polyline `vertices` (>= 1 posture), at rest at every vertex. Returns false when a
// fraction or the sample spacing is out of range or a posture is non-finite.
[[nodiscard]] bool time_polyline(const safety::RobotModel& robot,
                                 const std::vector<JointArray>& vertices,
                                 const TimingConfig& config, TimedPath* out);

// Times a densely sampled polyline (a Cartesian straight line solved by IK every few mm) as
// one profile without stops: the speed bound holds on every piece, and the acceleration bound
// is split between the profile's own acceleration and the velocity turns at the piece joints
// (u'^2 x change of direction), which caps the cruise speed on a bending line.
[[nodiscard]] bool time_dense_polyline(const safety::RobotModel& robot,
                                       const std::vector<JointArray>& vertices,
                                       const TimingConfig& config, TimedPath* out);

}  // namespace hybridcell::motion
