// What the simulated worker decides, from what the display shows: fetch the named part from the
// bin, bring it to control point 2 in the published pose (or to the fixture for the human's own
// steps), apply a pose correction by its words, return a part to the bin on an alarm, do the
// finishing steps, and step back out of the robot's area. Also the robot's side of the parts:
// a part the display reports as assembled moves from control point 2 onto the fixture.
//
// Scenarios (docs/world.md) are the world's script of deviations: 1 a compressor instead of
// EXHAUST TURBINE, 2 FIRST COMPRESSOR when FRONT SHAFT is asked, 3 FRONT SHAFT at CP2 turned
// 90 deg about the vertical and 3 cm off, 4 a reach into the robot's path while it moves.
//
// Deterministic: tick() takes the time and the latest view; effects on the parts happen at the
// middle of the hand action that causes them. Not thread-safe (one caller, the world loop).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "hybridcell/world/display_view.hpp"
#include "hybridcell/world/parts_world.hpp"
#include "hybridcell/world/reactive_worker.hpp"

namespace hybridcell::world {

struct ScenarioSet {
  bool wrong_part = false;       // 1
  bool early_part = false;       // 2
  bool wrong_pose = false;       // 3
  bool reach_in = false;         // 4
};
// "all", "none", or one of "1".."4"; false for anything else.
[[nodiscard]] bool parse_scenarios(const std::string& text, ScenarioSet* out);

struct MindConfig {
  // Where the worker waits while the robot works: out of reach is not enough. The tracked
  // spheres (padded by 3 sigma, up to 0.56 m radius for a standing worker) must stay beyond
  // safety_mcu's required separation (~0.65 m) from the robot at control point 2: from
  // (0.2, -0.6) the plan roll-out itself stopped for the waiting worker. From here the plan
  // roll-out clears it (gap 1.2-1.4 m), the worst-case one (used when plan and motion disagree)
  // does not (0.3-0.4 m); farther out, at (-0.8, -0.6) or (-0.6, -0.9), the worker's spheres
  // went stale at safety_mcu most of the time (not understood yet: docs/operation.md, Status).
  Eigen::Vector2d standby_m{-0.4, -0.6};
  double finish_hold_s = 3.0;              // a finishing step takes this long at the fixture
  double reaction_s = 1.0;                 // a changed screen is acted on after this long
  double bin_far_side_m = 0.7;             // the worker comes round to this far behind a bin part
  double bin_detour_m = 0.6;               // ... past the +x end of the CP1 region by this much
  // After a pick the worker waits for the screen this far from the bin towards standby_m: at
  // 0.5 the carrying hand came within 0.24 m of the CP1 region, inside its 0.3 m clearance; at
  // 0.65 the carried part was inside what CP1 segments (the region + 0.5 m), a foreign cluster.
  double bin_wait_fraction = 0.8;
  double correction_retry_s = 10.0;        // the same correction text is applied again after this
  double robot_moving_hold_s = 0.6;        // top-view change -> the robot counts as moving this long
  double grasp_radius_m = 0.06;            // robot tool this close (top view) to a CP2 part: grasping it
  double confirm_retry_s = 5.0;            // a confirmation still asked for is sent again after this
  std::string base_part;                   // the assembly's base (placed on the fixture by hand)
};

class WorkerMind {
 public:
  using Log = std::function<void(const std::string& line)>;
  using Confirm = std::function<void(const std::string& confirm_id)>;  // taps "Done" on the screen
  WorkerMind(const WorldConfig& world, MindConfig config, ScenarioSet scenarios, PartsWorld* parts,
             ReactiveWorker* body, Log log, Confirm confirm = {});

  // Runs due effects, then, when the worker is free, decides the next task from `view`.
  void tick(double now_s, const std::optional<DisplayView>& view);
  [[nodiscard]] bool busy(double now_s) const;
  [[nodiscard]] bool robot_moving(double now_s) const { return now_s < robot_moving_until_; }
  [[nodiscard]] const ScenarioSet& pending() const { return scenarios_; }  // deviations not yet done

 private:
  struct Effect {
    double at_s;
    std::function<void()> run;
    std::string what;
  };
  void track_robot(double now_s, const DisplayView& view);
  void sync_assembled(const DisplayView& view);
  bool decide(double now_s, const DisplayView& view);
  void schedule(double now_s, const std::vector<humans::Action>& actions, const std::vector<int>& effect_index,
                std::vector<Effect> effects, const std::string& task);
  void fetch(double now_s, const std::string& part);
  void deliver(double now_s, const std::string& part, const DisplayView& view, bool to_fixture);
  void give_back(double now_s, const std::string& part);
  void correct(double now_s, const std::string& part, const DisplayView& view);
  void finish(double now_s, const std::string& text, const std::string& confirm_id);
  void confirm_once(double now_s, const std::string& id);
  [[nodiscard]] std::string correction_text(const DisplayView& view) const;
  void reach_in(double now_s);
  [[nodiscard]] std::string part_named_in(const std::string& text) const;
  [[nodiscard]] Eigen::Vector3d hand_target(const std::string& part) const;
  [[nodiscard]] humans::Action walk_to(const Eigen::Vector2d& p) const;
  [[nodiscard]] Eigen::Vector2d behind_bin(const Eigen::Vector3d& target) const;
  [[nodiscard]] Eigen::Vector2d bin_detour(const Eigen::Vector3d& target) const;

  WorldConfig world_;
  MindConfig config_;
  ScenarioSet scenarios_;
  PartsWorld* parts_;
  ReactiveWorker* body_;
  Log log_;
  Confirm confirm_;
  std::map<std::string, double> confirmed_;  // confirm id -> when sent
  std::string tool_over_;                    // CP2 part the robot's tool is over
  std::vector<Effect> effects_;
  std::set<std::string> handled_;          // alerts / steps already acted on
  std::string last_correction_;
  double last_correction_s_ = -1e9;
  std::vector<double> last_links_;
  std::string seen_key_;
  double seen_since_s_ = 0;
  double robot_moving_until_ = -1e9;
  bool scenario3_done_ = false;
  std::set<std::string> warned_;
};

}  // namespace hybridcell::world
