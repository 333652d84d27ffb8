// A scripted worker who does the assembly task, for the end-to-end demo: walk to the parts bin,
// pick, walk to the robot's table, place, reach into the robot's area, walk back, and again.
//
// The body is procedural (segment lengths from stature by Drillis and Contini's ratios): a
// sinusoidal gait while walking, two-link inverse kinematics for the right arm and a forward
// lean of the trunk for low targets while picking, placing and reaching. Not mocap-real, but
// every joint moves continuously at human speeds, so tracking and the safety loop see a person
// who walks up to the robot and reaches in. Units: m, s, rad; cell frame. pose_at() does not
// allocate.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "hybridcell/humans/performer.hpp"
#include "hybridcell/humans/worker_body.hpp"

namespace hybridcell::humans {

// Where things are in the cell (defaults: inside the default four-sensor coverage).
struct CellLayout {
  Eigen::Vector2d start_m{-0.9, -0.7};
  Eigen::Vector3d bin_m{-1.2, 0.9, 0.75};        // part pick point
  Eigen::Vector3d table_m{0.6, 0.0, 0.85};       // place point in front of the robot
  Eigen::Vector3d robot_area_m{1.1, 0.1, 1.05};  // reach point inside the robot's workspace
};

// The cycle described above for `layout`.
std::vector<Action> assembly_cycle(const CellLayout& layout);

class ScriptedWorker final : public Performer {
 public:
  // Loops over `actions`; walks at `walk_speed_mps` and stands `arm_reach_m` away from hand
  // targets. Allocates only here.
  ScriptedWorker(std::vector<Action> actions, const Eigen::Vector2d& start, double stature_m = 1.75,
                 double walk_speed_mps = 1.2);
  Pose pose_at(double t_s) const override;
  double cycle_s() const { return cycle_s_; }

 private:
  std::vector<BodyStep> steps_;
  double cycle_s_ = 0;
  double h_ = 1.75;
  double speed_ = 1.2;
};

}  // namespace hybridcell::humans
