#include "hybridcell/humans/worker_body.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace hybridcell::humans {
namespace {

using hw::Joint;
using hw::index;

constexpr double kStride = 1.4;     // m per gait cycle
constexpr double kHipSwing = 0.40;  // rad, thigh amplitude while walking
constexpr double kArmSwing = 0.30;  // rad

double smooth(double s) { return s * s * (3 - 2 * s); }  // 0..1 ease in/out

// Point of a limb swung by `angle` (forward positive) about the body's lateral axis.
Eigen::Vector3d swing(const Eigen::Vector3d& from, double length, double angle) {
  return from + length * Eigen::Vector3d(std::sin(angle), 0, -std::cos(angle));
}

// Two-link IK: elbow for shoulder s, hand target t, link lengths a, b, elbow bent down/out.
Eigen::Vector3d elbow_for(const Eigen::Vector3d& s, const Eigen::Vector3d& t, double a, double b,
                          const Eigen::Vector3d& hint) {
  const Eigen::Vector3d d = t - s;
  const double len = std::clamp(d.norm(), 1e-3, 0.999 * (a + b));
  const Eigen::Vector3d u = d.normalized();
  const double along = (a * a - b * b + len * len) / (2 * len);
  const double off = std::sqrt(std::max(0.0, a * a - along * along));
  Eigen::Vector3d perp = hint - hint.dot(u) * u;
  if (perp.norm() < 1e-6) perp = Eigen::Vector3d::UnitZ().cross(u);
  return s + along * u + off * perp.normalized();
}

}  // namespace

BodyStep plan_step(const Action& action, const Action* next, const Eigen::Vector2d& at, double heading,
                   double start_s, double walk_speed_mps) {
  BodyStep s;
  s.action = action;
  s.start_s = start_s;
  s.from = at;
  s.prev_heading = heading;
  const Eigen::Vector2d target = action.target.head<2>();
  if (action.kind == ActionKind::kWalk) {
    Eigen::Vector2d goal = target;
    if (next != nullptr && next->kind != ActionKind::kWalk && next->kind != ActionKind::kIdle) {
      const Eigen::Vector2d hand = next->target.head<2>();
      const Eigen::Vector2d dir = (hand - at).norm() > 1e-6 ? (hand - at).normalized() : Eigen::Vector2d(1, 0);
      goal = hand - kStandOffM * dir;
    }
    const double dist = (goal - at).norm();
    s.action.duration_s = std::max(0.5, dist / walk_speed_mps);
    if (dist > 1e-6) heading = std::atan2(goal.y() - at.y(), goal.x() - at.x());
    s.to = goal;
  } else {
    s.to = at;
    if (action.kind != ActionKind::kIdle && (target - at).norm() > 1e-3) {
      heading = std::atan2(target.y() - at.y(), target.x() - at.x());
    }
  }
  s.heading = heading;
  return s;
}

Pose body_pose(const BodyStep& s, double t_s, double h) {
  const double since = t_s - s.start_s;
  const double u = std::clamp(since / s.action.duration_s, 0.0, 1.0);
  const bool walking = s.action.kind == ActionKind::kWalk;
  const Eigen::Vector2d root = walking ? s.from + smooth(u) * (s.to - s.from) : s.from;
  // Heading turns smoothly from the previous step's during the first 0.4 s.
  const double turn = std::remainder(s.heading - s.prev_heading, 2 * M_PI);
  const double heading = s.prev_heading + turn * smooth(std::clamp(since / 0.4, 0.0, 1.0));
  const double dist = (s.to - s.from).norm();
  const double phase = walking ? 2 * M_PI * (smooth(u) * dist) / kStride : 0;
  // The gait fades in over the first and out over the last 0.4 m, so the legs meet the
  // standing pose at both ends of a walk.
  const double gait = walking ? smooth(std::clamp(std::min(u, 1 - u) * dist / 0.4, 0.0, 1.0)) : 0.0;
  // Reach profile: out, hold, back.
  const double reach = walking || s.action.kind == ActionKind::kIdle
                           ? 0.0
                           : smooth(std::clamp(std::min(u, 1 - u) * 3.0, 0.0, 1.0));
  const Eigen::Vector3d target = s.action.target;
  const double lean = reach * std::clamp((1.15 - target.z()) * 1.2, 0.0, 0.7);

  // Body frame: x forward, y left, z up; origin on the floor under the hips.
  Pose b;
  const double hip_z = 0.530 * h;
  const Eigen::Vector3d hip(0, 0, hip_z);
  const Eigen::AngleAxisd bend(lean, Eigen::Vector3d::UnitY());
  const auto trunk = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return hip + bend * (p - hip); };
  b[index(Joint::kHipCenter)] = hip;
  b[index(Joint::kSpine)] = trunk({0, 0, hip_z + 0.12 * h});
  b[index(Joint::kShoulderCenter)] = trunk({0, 0, 0.818 * h});
  b[index(Joint::kHead)] = trunk({0.02, 0, 0.925 * h});
  const double upper = 0.186 * h, fore = 0.146 * h, hand = 0.06 * h;
  const double thigh = 0.245 * h, shank = 0.246 * h;
  for (const int side : {+1, -1}) {  // +1 left, -1 right
    const bool left = side > 0;
    const Eigen::Vector3d shoulder = trunk({0, side * 0.129 * h, 0.80 * h});
    const double swing_a = -side * gait * kArmSwing * std::sin(phase);
    Eigen::Vector3d elbow = swing(shoulder, upper, swing_a);
    Eigen::Vector3d wrist = swing(elbow, fore, swing_a + 0.25);
    if (!left && reach > 0) {
      const Eigen::Matrix3d to_body = Eigen::AngleAxisd(-heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Eigen::Vector3d goal_body = to_body * (target - Eigen::Vector3d(root.x(), root.y(), 0));
      const Eigen::Vector3d goal = wrist + reach * (goal_body - Eigen::Vector3d(0.05, 0, 0) - wrist);
      elbow = elbow_for(shoulder, goal, upper, fore, Eigen::Vector3d(0, -1, -1));
      wrist = elbow + fore * (goal - elbow).normalized();
    }
    const Eigen::Vector3d hand_p = wrist + hand * (wrist - elbow).normalized();
    const Eigen::Vector3d hip_j(0, side * 0.095 * h, hip_z);
    const double thigh_a = side * gait * kHipSwing * std::sin(phase);
    const double knee_bend = gait * 0.6 * std::max(0.0, std::sin(phase * side + M_PI / 2));
    const Eigen::Vector3d knee = swing(hip_j, thigh, thigh_a);
    const Eigen::Vector3d ankle = swing(knee, shank, thigh_a - knee_bend);
    const Eigen::Vector3d foot = ankle + Eigen::Vector3d(0.10 * h, 0, -0.03);
    b[index(left ? Joint::kShoulderLeft : Joint::kShoulderRight)] = shoulder;
    b[index(left ? Joint::kElbowLeft : Joint::kElbowRight)] = elbow;
    b[index(left ? Joint::kWristLeft : Joint::kWristRight)] = wrist;
    b[index(left ? Joint::kHandLeft : Joint::kHandRight)] = hand_p;
    b[index(left ? Joint::kHipLeft : Joint::kHipRight)] = hip_j;
    b[index(left ? Joint::kKneeLeft : Joint::kKneeRight)] = knee;
    b[index(left ? Joint::kAnkleLeft : Joint::kAnkleRight)] = ankle;
    b[index(left ? Joint::kFootLeft : Joint::kFootRight)] = foot;
  }
  // Stance foot on the floor: lift the body so the lowest ankle sits at its standing height.
  const double lowest = std::min(b[index(Joint::kAnkleLeft)].z(), b[index(Joint::kAnkleRight)].z());
  const double lift = 0.039 * h - lowest;
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Pose out;
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    out[j] = rot * (b[j] + Eigen::Vector3d(0, 0, lift)) + Eigen::Vector3d(root.x(), root.y(), 0);
  }
  return out;
}

}  // namespace hybridcell::humans
