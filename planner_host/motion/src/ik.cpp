#include "ik.hpp"

#include <algorithm>
#include <cmath>

#include "hybridcell/safety/kinematics.hpp"

namespace hybridcell::motion::detail {

bool ik_from_seed(const safety::RobotModel& robot, const Eigen::Isometry3d& target,
                  const hw::JointArray& seed, const IkParams& params, hw::JointArray* q) {
  const std::size_t n = robot.joint_count;
  hw::JointArray x = seed;
  for (std::size_t j = 0; j < n; ++j) {
    x[j] = std::clamp(x[j], robot.joints[j].min_rad, robot.joints[j].max_rad);
  }
  safety::RobotPose pose;
  Eigen::MatrixXd J(6, static_cast<Eigen::Index>(n));
  for (int it = 0; it < params.max_iterations; ++it) {
    safety::forward_kinematics(robot, x, &pose);
    const Eigen::Matrix3d& R = pose.joint_rotation[n - 1];
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = target.translation() - pose.tool_point;
    const Eigen::AngleAxisd aa(target.linear() * R.transpose());
    e.tail<3>() = aa.angle() * aa.axis();
    if (!e.allFinite()) return false;
    if (e.head<3>().norm() < params.tolerance_m && e.tail<3>().norm() < params.tolerance_rad) {
      *q = x;
      return true;
    }
    for (std::size_t j = 0; j < n; ++j) {
      const Eigen::Vector3d& a = pose.joint_axis[j];
      J.block<3, 1>(0, static_cast<Eigen::Index>(j)) =
          a.cross(pose.tool_point - pose.joint_origin[j]);
      J.block<3, 1>(3, static_cast<Eigen::Index>(j)) = a;
    }
    const Eigen::Matrix<double, 6, 6> A =
        J * J.transpose() +
        params.damping * params.damping * Eigen::Matrix<double, 6, 6>::Identity();
    Eigen::VectorXd dq = J.transpose() * A.ldlt().solve(e);
    const double norm = dq.cwiseAbs().maxCoeff();
    if (norm > 0.3) dq *= 0.3 / norm;  // keep steps inside the linearisation's validity
    for (std::size_t j = 0; j < n; ++j) {
      x[j] = std::clamp(x[j] + dq[static_cast<Eigen::Index>(j)], robot.joints[j].min_rad,
                        robot.joints[j].max_rad);
    }
  }
  return false;
}

void unwrap_towards(const safety::RobotModel& robot, const hw::JointArray& near,
                    hw::JointArray* q) {
  for (std::size_t j = 0; j < robot.joint_count; ++j) {
    const safety::JointModel& jm = robot.joints[j];
    double best = (*q)[j];
    for (int k = -2; k <= 2; ++k) {
      const double c = (*q)[j] + 2.0 * M_PI * k;
      if (c < jm.min_rad || c > jm.max_rad) continue;
      if (std::abs(c - near[j]) < std::abs(best - near[j])) best = c;
    }
    (*q)[j] = best;
  }
}

double joint_distance(const safety::RobotModel& robot, const hw::JointArray& a,
                      const hw::JointArray& b) {
  double d = 0;
  for (std::size_t j = 0; j < robot.joint_count; ++j) d = std::max(d, std::abs(a[j] - b[j]));
  return d;
}

bool within_limits(const safety::RobotModel& robot, const hw::JointArray& q) {
  for (std::size_t j = 0; j < robot.joint_count; ++j) {
    if (!(q[j] >= robot.joints[j].min_rad && q[j] <= robot.joints[j].max_rad)) return false;
  }
  return true;
}

}  // namespace hybridcell::motion::detail
