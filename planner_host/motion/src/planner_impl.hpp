// Internals shared by motion_planner.cpp and transfer.cpp.
#pragma once

#include <random>
#include <string>
#include <vector>

#include "hybridcell/motion/motion_planner.hpp"

namespace hybridcell::motion {

struct MotionPlanner::Impl {
  std::mt19937 rng;

  // True when every posture between a and b (straight in joint space) is free; postures are
  // checked so that the tool and the held part move <= step between checks.
  bool segment_free(const safety::RobotModel& robot, CellScene& scene, const JointArray& a,
                    const JointArray& b, bool tolerant, double step, ContactReport* why) const;
  bool polyline_free(const safety::RobotModel& robot, CellScene& scene,
                     const std::vector<JointArray>& v, bool tolerant, double step,
                     ContactReport* why) const;
  // Deterministic greedy shortcut: from each kept vertex jump to the farthest one reachable by
  // a free straight segment.
  std::vector<JointArray> shortcut(const safety::RobotModel& robot, CellScene& scene,
                                   const std::vector<JointArray>& v, double step) const;
};

std::string describe(const ContactReport& c);

}  // namespace hybridcell::motion

namespace hybridcell::motion::detail {

// A collision-free joint polyline from `from` to `to` in the scene's current state: the
// straight segment when it is free, else an OMPL path, shortcut and densely re-checked.
MotionResult connect(const safety::RobotModel& robot, CellScene& scene, const MotionConfig& config,
                     const MotionPlanner::Impl& impl, const JointArray& from, const JointArray& to,
                     std::vector<JointArray>* path);

}  // namespace hybridcell::motion::detail
