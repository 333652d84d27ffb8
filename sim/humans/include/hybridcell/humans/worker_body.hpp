// The procedural body of a cell worker, shared by the looping ScriptedWorker (cell_script.hpp)
// and the reactive worker of sim_world, which is fed actions as the operator display changes.
//
// A body step is one action (walk, pick, place, reach, idle) with its start time, the root's
// floor path and the facing direction. body_pose() gives the Kinect-layout joints at any time
// inside the step: a sinusoidal gait while walking, two-link IK for the right arm with a
// forward lean for low hand targets, segment lengths from stature by Drillis and Contini's
// ratios. Units: m, s, rad; cell frame. Neither function allocates.
#pragma once

#include <Eigen/Core>

#include "hybridcell/humans/retarget.hpp"

namespace hybridcell::humans {

enum class ActionKind : unsigned char { kWalk, kPick, kPlace, kReach, kIdle };

struct Action {
  ActionKind kind = ActionKind::kIdle;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  // walk: floor point; others: hand point
  double duration_s = 1.0;                           // walk: derived from distance and speed
};

// Where the worker stands, horizontally, from a hand target (m).
inline constexpr double kStandOffM = 0.45;

struct BodyStep {
  Action action;
  double start_s = 0;
  Eigen::Vector2d from = Eigen::Vector2d::Zero();  // root at the start
  Eigen::Vector2d to = Eigen::Vector2d::Zero();    // root at the end
  double heading = 0;                              // facing direction at the end, rad
  double prev_heading = 0;                         // facing direction at the start, rad
};

// Lays out `action` starting at `start_s` from root `at` facing `heading`. A walk goes to the
// stand point of `next` when that is a hand action (kStandOffM short of its target, facing it),
// else to its own target; its duration is distance / speed (at least 0.5 s).
BodyStep plan_step(const Action& action, const Action* next, const Eigen::Vector2d& at, double heading,
                   double start_s, double walk_speed_mps);

// Pose at time `t_s` (clamped into the step) for a worker of `stature_m`.
Pose body_pose(const BodyStep& step, double t_s, double stature_m);

}  // namespace hybridcell::humans
