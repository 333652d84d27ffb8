// The robot's side of planner_host: one thread that turns CellFlow's pick-and-place requests into
// motion (planner_host/motion: OMPL + FCL transfer, five motion jobs), sends the jobs to the
// controller over the EKI-style channel (hw_adapters MotionClient), follows their status, and
// sends safety_mcu the RobotPlan window of the running transfer every plan period (a "holds
// still" plan while idle).
//
// Progress along the path: the controller reports on job transitions only, so between them the
// driver advances the path clock while safety_mcu reports RUN (scaled by the override in SLOW)
// and holds it in STOP/FAULT; every job start re-synchronises it. A plan that drifts from the
// robot's measured posture makes safety_mcu fall back to its worst-case roll-out (safe, slower).
// People (issue 21 §3): a transfer is sent in two stretches, to the pick (jobs 1-2) and to the
// place and home (jobs 3-5); each starts only while the tracked people, predicted ahead, keep
// GateConfig::min_clearance_m from it, else the robot waits at rest (home, or the grasp) for at
// most GateConfig::max_wait_s and then goes, leaving the person to safety_mcu.
// Failures (no path, unreachable, job aborted or rejected, controller gone) become kRobotFailed
// events with the reason; the robot is not sent anything after a failure until the next request.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hybridcell/cell/cell_config.hpp"
#include "hybridcell/cell/cell_flow.hpp"
#include "hybridcell/hw/motion_job.hpp"
#include "hybridcell/planning/manifest.hpp"
#include "hybridcell/protocol/messages.hpp"

namespace hybridcell::cell {

class SafetyLink;

struct RobotEvent {
  InputKind kind = InputKind::kRobotDone;  // kRobotPicked, kRobotDone or kRobotFailed
  std::string part;
  std::string detail;
};

class RobotDriver {
 public:
  // Loads the robot and builds the collision scene; throws std::runtime_error naming the problem.
  RobotDriver(const CellConfig& config, const planning::Manifest& manifest, SafetyLink* safety);
  ~RobotDriver();
  RobotDriver(const RobotDriver&) = delete;
  RobotDriver& operator=(const RobotDriver&) = delete;

  // Where the tracked people are (the tracker's latest spheres), read by the driver's thread
  // while it decides whether a stretch of a transfer may start (CellConfig::avoid_people). Set
  // before start(); without it every stretch starts at once.
  void set_people(std::function<protocol::HumanSpheres()> latest);
  void start();
  void submit(const RobotRequest& request);
  [[nodiscard]] std::vector<RobotEvent> take_events();
  // The posture the driver believes the robot has (rad) and the link capsules' floor projection
  // end points (cell frame, m) for the top view.
  [[nodiscard]] std::vector<std::array<double, 2>> link_polyline() const;
  // The believed posture itself (rad, one per joint of the robot model), for the recording's and
  // the DDS viewers' joint states.
  [[nodiscard]] std::vector<double> posture() const;
  [[nodiscard]] bool connected() const;
  [[nodiscard]] std::string status_line() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hybridcell::cell
