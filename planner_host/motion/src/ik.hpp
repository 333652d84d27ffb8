// Numerical inverse kinematics (damped least squares) for the tool frame of a RobotModel.
// Internal to hc_motion. Allocation-free per call; cost <= max_iterations forward kinematics.
#pragma once

#include <Eigen/Geometry>

#include "hybridcell/hw/motion_job.hpp"
#include "hybridcell/safety/robot_model.hpp"

namespace hybridcell::motion::detail {

struct IkParams {
  int max_iterations = 300;
  double damping = 0.05;
  double tolerance_m = 1e-4;
  double tolerance_rad = 1e-3;
};

// Iterates from `seed` towards the tool pose `target` (origin = tool point, rotation = last
// joint frame), clamping to the joint limits. True and *q set when converged within tolerance.
bool ik_from_seed(const safety::RobotModel& robot, const Eigen::Isometry3d& target,
                  const hw::JointArray& seed, const IkParams& params, hw::JointArray* q);

// Shifts joints by multiples of 2 pi (staying within limits) to come nearest to `near`.
void unwrap_towards(const safety::RobotModel& robot, const hw::JointArray& near, hw::JointArray* q);

// Max-norm distance over the robot's joints (rad).
double joint_distance(const safety::RobotModel& robot, const hw::JointArray& a,
                      const hw::JointArray& b);

bool within_limits(const safety::RobotModel& robot, const hw::JointArray& q);

}  // namespace hybridcell::motion::detail
