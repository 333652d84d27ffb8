// Pick-and-place motion for the robot: from the part lying at control point 2 to its place in the
// assembly, planned in joint space with OMPL (RRTConnect by default) against the CellScene, timed
// within the robot's limits, and cut into motion jobs for the controller.
//
// A transfer is five motions, one motion job each:
//   1 move  q_start -> pre-grasp (approach_m above the grasp along the tool axis)   OMPL
//   2 pick  pre-grasp -> grasp, straight down the tool axis, then close the gripper straight line
//   3 move  grasp -> lift (approach_m up) -> pre-place (clear above the assembly)      OMPL
//   4 place pre-place -> place, straight along the insertion direction, then open      straight
//   line 5 move  place -> retreat (approach_m back along the tool axis) -> home            OMPL
// Straight motions are Cartesian lines solved by IK every check step. Contacts: only the
// gripper with the part it takes, and the held part with the assembly at the end of the insertion
// (within the manifest's contact tolerance, CellScene::held_part_overlaps_assembly).
// Every path is re-checked densely (tool moves <= check_step_m between checks) before it is used.
//
// Not thread-safe (one CellScene). Cost: bounded by planning_time_s per OMPL query (three per
// transfer) plus the dense checks, typically 0.05-1 s per transfer. Never throws on bad input;
// every failure is a MotionError with a reason.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hybridcell/hw/motion_job.hpp"
#include "hybridcell/motion/cell_scene.hpp"
#include "hybridcell/motion/timed_path.hpp"
#include "hybridcell/safety/robot_model.hpp"

namespace hybridcell::motion {

enum class MotionError : std::uint8_t {
  kNone = 0,
  kBadInput,            // non-finite numbers, wrong joint count, unknown part, bad config
  kStartOutsideLimits,  // q_start beyond the software limits
  kStartInCollision,    // q_start overlaps an obstacle
  kUnreachable,         // no IK solution within limits for a grasp or place pose
  kGoalInCollision,     // IK solutions exist but every one collides
  kStraightBlocked,     // the pick descent, the insertion or a retreat collides
  kNoPath,              // OMPL found no path within planning_time_s
  kPathCheckFailed,     // the dense re-check found a collision the planner missed
};
const char* to_string(MotionError e);

struct MotionResult {
  MotionError error = MotionError::kNone;
  std::string reason;  // human-readable; names the pose, joint or colliding pair
  [[nodiscard]] bool ok() const { return error == MotionError::kNone; }
};

enum class PlannerKind : std::uint8_t { kRRTConnect, kBiTRRT, kPRMstar };

struct MotionConfig {
  PlannerKind planner = PlannerKind::kRRTConnect;
  double planning_time_s = 1.0;  // per OMPL query
  unsigned seed = 1;             // ompl::RNG::setSeed before every query: reproducible
  double check_step_m = 0.01;    // max tool travel between collision checks
  double approach_m = 0.08;      // pre-grasp distance above the grasp, and the lift
  double insertion_m = 0.05;     // shortest straight insertion; longer when the assembly
                                 // stands higher (CellScene::insertion_clearance_m)
  TimingConfig timing;           // speed and acceleration fractions, sample spacing
  // IK: damped least squares from the current q and from `ik_seeds` seeded random postures.
  int ik_seeds = 24;
  int ik_max_iterations = 300;
  double ik_damping = 0.05;
  double ik_tolerance_m = 1e-4;
  double ik_tolerance_rad = 1e-3;
  double job_sample_s = 0.012;     // waypoint spacing of the motion jobs (coarser when a job
                                   // would exceed kMaxWaypoints); fine enough that the
                                   // controller's chord velocities match the path's within
                                   // safety_mcu's plan velocity tolerance
  std::uint32_t first_job_id = 1;  // ids given to the five jobs, consecutive
};

struct TransferRequest {
  JointArray q_start{};  // measured posture, rad
  std::string part;      // manifest name, e.g. "MAIN FAN"
  Eigen::Isometry3d part_pose_cp2 = Eigen::Isometry3d::Identity();  // measured, cell frame
  std::vector<std::string> assembled;  // parts already in the product (obstacles)
  Eigen::Vector3d insertion_direction = -Eigen::Vector3d::UnitZ();  // part motion, cell frame
  bool return_home = true;  // job 5 ends at the layout's home posture
};

struct TransferPlan {
  std::vector<hw::MotionJob> jobs;  // in order; ids first_job_id..
  TimedPath path;                   // the whole transfer, starts at q_start
  std::vector<double> job_end_s;    // path time at which each job ends
  Eigen::Isometry3d grasp_tool = Eigen::Isometry3d::Identity();  // tool pose at the grasp
  Eigen::Isometry3d place_tool = Eigen::Isometry3d::Identity();  // tool pose at the place
  double planning_time_s = 0;                                    // wall time spent in plan_transfer
  // Largest distance from the tool point to any point of the part while held (m): the
  // envelope the RobotPlan carries to safety_mcu (a sphere about the tool point).
  double held_extent_m = 0;
};

class MotionPlanner {
 public:
  // `robot` must be finalized and placed (apply_base); `scene` must outlive the planner.
  MotionPlanner(const safety::RobotModel& robot, CellScene& scene, const MotionConfig& config);
  ~MotionPlanner();
  MotionPlanner(const MotionPlanner&) = delete;
  MotionPlanner& operator=(const MotionPlanner&) = delete;

  // The five-job transfer above. On failure *out is cleared and the scene's assembled set and
  // held part are left as the request set them.
  [[nodiscard]] MotionResult plan_transfer(const TransferRequest& request, TransferPlan* out);
  // A collision-free timed move between two postures in the current scene (one OMPL query).
  [[nodiscard]] MotionResult plan_move(const JointArray& from, const JointArray& to,
                                       TimedPath* out);
  // IK for a tool pose (tool_pose convention of CellScene): the solution within limits nearest
  // to `near` (max-norm); `collision_free` also rejects colliding solutions.
  [[nodiscard]] MotionResult solve_ik(const Eigen::Isometry3d& tool, const JointArray& near,
                                      bool collision_free, JointArray* q);

  // The motion jobs that make kuka_sim's controller model follow `path` from t0 to t1: points
  // every job_sample_s with speed fractions that give each segment its path duration.
  [[nodiscard]] hw::MotionJob make_job(const TimedPath& path, double t0_s, double t1_s,
                                       hw::JobType type, const std::string& part,
                                       std::uint32_t id) const;

  const MotionConfig& config() const { return config_; }

  struct Impl;  // internal (src/planner_impl.hpp)

 private:
  const safety::RobotModel& robot_;
  CellScene& scene_;
  MotionConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hybridcell::motion
