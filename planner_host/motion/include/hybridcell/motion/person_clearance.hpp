// Where the tracked people are heading, and how close a planned robot motion would come to them
// (issue 21 §3: the host keeps the robot away from people instead of driving towards them and
// leaving the rest to safety_mcu's stops).
//
// PersonPredictor turns the tracker's published spheres (protocol::HumanSpheres, no velocity)
// into spheres with a velocity: each sphere's centre differenced against the same person's same
// sphere in the previous snapshot, clamped to a human's top speed. A person seen for the first
// time, or a sphere index that was not there before, gets velocity zero and the growth term below
// covers where it may go.
//
// path_clearance predicts every sphere along a stretch of a TimedPath: at path time t (robot at
// full path rate from `from_s`) a sphere stands at c + v·min(t - from_s, horizon_s), its radius
// grown by growth_m_per_s·min(t - from_s, horizon_s) for the error of the straight-line
// prediction; the clearance is the smallest surface distance between any robot capsule and any
// predicted sphere. A planning aid, not a safety function: safety_mcu's separation stays the
// guarantee whatever this says.
//
// Cost: path_clearance is O(samples · capsules · spheres), about 0.5 ms for a 3 s stretch at
// 0.05 s with two people (20 spheres each, 8 capsules). Allocates (host only). Never throws;
// non-finite input spheres are skipped (the tracker never publishes them).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hybridcell/motion/timed_path.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "hybridcell/safety/robot_model.hpp"

namespace hybridcell::motion {

struct PersonSphere {
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();  // cell frame
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  double radius_m = 0;  // as published (already padded by the tracker)
};

struct PredictionConfig {
  double max_speed_m_s = 2.0;   // a sphere's velocity is clamped to this (ISO 13855's K near)
  double min_dt_s = 0.02;       // snapshots closer than this keep the previous velocity
  double max_dt_s = 0.5;        // snapshots farther apart than this give velocity zero
  double horizon_s = 1.0;       // no sphere is predicted farther ahead than this
  double growth_m_per_s = 0.5;  // radius growth per second of prediction (turns, starts)
};

class PersonPredictor {
 public:
  explicit PersonPredictor(PredictionConfig config = {}) : config_(config) {}
  // A new snapshot of the tracker's output at now_us (monotonic µs). Lost people are dropped
  // (nothing is known of where they are; safety_mcu stops the robot for them anyway).
  void update(const protocol::HumanSpheres& spheres, std::uint64_t now_us);
  // The spheres of the last snapshot with their velocities.
  [[nodiscard]] const std::vector<PersonSphere>& spheres() const { return current_; }
  [[nodiscard]] const PredictionConfig& config() const { return config_; }

 private:
  struct Keyed {
    std::uint16_t human_id = 0;
    std::uint8_t index = 0;
    PersonSphere sphere;
  };
  PredictionConfig config_;
  std::vector<Keyed> previous_;
  std::vector<PersonSphere> current_;
  std::uint64_t previous_us_ = 0;
};

struct PathClearance {
  double clearance_m = 1e9;  // smallest capsule-to-sphere surface distance (negative: overlap)
  double at_path_s = 0;      // path time where it occurs
  std::size_t capsule = 0;   // which robot capsule (safety::RobotPose order)
  bool any_person = false;   // false: no spheres, clearance_m stays 1e9
};

// The clearance of the path stretch [from_s, to_s] (clamped to the path) against `people`
// predicted as above, sampled every sample_s (and at to_s).
[[nodiscard]] PathClearance path_clearance(const safety::RobotModel& robot, const TimedPath& path,
                                           double from_s, double to_s,
                                           const std::vector<PersonSphere>& people,
                                           const PredictionConfig& prediction,
                                           double sample_s = 0.05);

// Whether the robot may start a stretch of its transfer now: only while the predicted clearance
// is at least min_clearance_m, or after waiting max_wait_s for it (then safety_mcu's slowing and
// stops handle the person, as they would without this gate). The robot waits where it is, which
// is a rest posture: home before a transfer, the grasp after a pick.
struct GateConfig {
  // About safety_mcu's required separation while the robot moves on its plan (0.45-0.65 m):
  // closer, the robot would be stopped anyway, so waiting at rest costs nothing and saves the
  // stop-and-hold churn. Farther, it goes and safety_mcu slows or stops it as the person moves.
  // Chosen on the full demo's seed 1 (0.7 m and a 1 s, 0.5 m/s prediction waited 74 s of 334 s).
  double min_clearance_m = 0.5;
  double max_wait_s = 10.0;
};

class JobGate {
 public:
  explicit JobGate(GateConfig config = {}) : config_(config) {}
  // True when the stretch may start at now_s (any monotonic seconds). The first refusal starts
  // the wait; a start ends it.
  [[nodiscard]] bool may_start(const PathClearance& clearance, double now_s);
  [[nodiscard]] bool waiting() const { return waiting_; }
  // Seconds waited for the current stretch so far (0 when not waiting).
  [[nodiscard]] double waited_s(double now_s) const { return waiting_ ? now_s - since_s_ : 0.0; }
  // Seconds waited in total, over every stretch since construction.
  [[nodiscard]] double total_waited_s() const { return total_s_; }
  void reset() { waiting_ = false; }

 private:
  GateConfig config_;
  bool waiting_ = false;
  double since_s_ = 0;
  double total_s_ = 0;
};

}  // namespace hybridcell::motion
