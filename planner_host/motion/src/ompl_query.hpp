// One OMPL query in joint space (kept in its own translation unit: OMPL headers are heavy and
// not warning-clean). Internal to hc_motion.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "hybridcell/hw/motion_job.hpp"
#include "hybridcell/motion/motion_planner.hpp"
#include "hybridcell/safety/robot_model.hpp"

namespace hybridcell::motion::detail {

struct OmplQuery {
  PlannerKind kind = PlannerKind::kRRTConnect;
  double time_s = 1.0;
  unsigned seed = 1;
  double resolution = 0.002;  // fraction of the space's extent between validity checks
};

// Plans from `from` to `to` (both valid) in the box of the joint limits. The state sampler is
// seeded from query.seed, so a query repeats exactly. True with the raw (unsimplified) path in
// *path; false with *why on timeout or bad input.
bool plan_joint_path(const safety::RobotModel& robot,
                     const std::function<bool(const hw::JointArray&)>& valid,
                     const hw::JointArray& from, const hw::JointArray& to, const OmplQuery& query,
                     std::vector<hw::JointArray>* path, std::string* why);

}  // namespace hybridcell::motion::detail
