// CellFlow: the cell's decision core (paper sec. 6), a deterministic state machine. Inputs are
// the events of the control points, the robot, safety_mcu, tracking and the display, each with
// its time; outputs are decisions (logged, compared by replay), robot requests and what the
// display shows. No I/O, no clock, no threads: the same inputs give the same decisions.
//
// Two tracks run at once: the human's (pick at CP1, place at CP2 or on the fixture, return a
// wrong part, correct a pose, finishing steps) and the robot's (one pick-and-place at a time).
// The human fetches the next part while the robot assembles the last one; the robot waits for
// the human's finishing steps of a part before it assembles the next.
// Deviations (sec. 6.2) through planning::FeasibilityOracle::classify over the committed parts
// (assembled, at CP2 or in the robot's gripper): process error -> alarm, return the part, plan
// unchanged; improvement -> accepted, the remaining sequence replanned, the robot gets that part;
// wrong pose at CP2 -> the robot waits, the human gets check_placement's corrections.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hybridcell/cell/cell_plan.hpp"
#include "hybridcell/display/display_state.hpp"

namespace hybridcell::cell {

enum class InputKind : std::uint8_t {
  kStart,         // the cell starts; `part` may name the last part already assembled (--start-after)
  kCp1Taken,      // CP1 saw a part leave the bin: `part` (or "unknown"), `detail` = CP1 message
  kCp1Restored,   // CP1: the bin looks as before the pick again (a wrong part was returned)
  kCp2Placed,     // CP2 decision for `part`: pose_ok, corrections, measured pose
  kRobotPicked,   // the robot holds `part` (control point 2 is free again)
  kRobotDone,     // the robot placed `part` in the assembly
  kRobotFailed,   // the robot's job for `part` was aborted or rejected (`detail`)
  kSafety,        // safety_mcu's mode changed: `mode`, `detail` = reasons in words
  kHumans,        // tracking: number of humans, whether one is inside the robot's zone
  kConfirm,       // the display (or a timer in simulation) confirms the human step `confirm_id`
  kTick,          // time passes (timers)
};
[[nodiscard]] const char* to_string(InputKind k);

struct CellInput {
  InputKind kind = InputKind::kTick;
  double t_s = 0;  // CLOCK_MONOTONIC, s
  std::string part;
  std::string detail;
  bool pose_ok = false;
  std::vector<std::string> corrections;
  display::Pose measured;
  display::SafetyMode mode = display::SafetyMode::kStop;
  int humans = 0;
  bool human_in_robot_zone = false;
  std::string confirm_id;
};

// What the flow decided. `kind` is one of: instruct, alarm, alarm_cleared, accept, improvement,
// wait_pose, robot_request, robot_picked, assembled, robot_failed, confirm, complete,
// safety_stop, safety_resume, keep_clear, ignored. Replay compares kind, part and text.
struct Decision {
  double t_s = 0;
  std::string kind;
  std::string part;
  std::string text;
};

// A pick-and-place for the robot: take `part` at control point 2 (measured pose) and put it at
// its target in the assembly. `assembled` lists the parts already in (for collision checks).
struct RobotRequest {
  std::string part;
  display::Pose pick;
  display::Pose place;
  std::array<double, 3> insertion_direction{0, 0, -1};  // unit, the part's last approach motion
  std::vector<std::string> assembled;
};

// What a control point is waiting for, so the app knows which scans to take.
enum class Awaiting : std::uint8_t { kNothing, kCp1Pick, kCp1Return, kCp2Placement };

struct FlowConfig {
  double human_step_confirm_s = 0;  // > 0: a human's own step is taken as done after this long
};

class CellFlow {
 public:
  // Throws std::invalid_argument for a plan the oracle refuses (> 64 parts, a cycle, a bad index).
  CellFlow(CellPlan plan, FlowConfig config);
  ~CellFlow();
  CellFlow(const CellFlow&) = delete;
  CellFlow& operator=(const CellFlow&) = delete;

  // Feeds one input; returns the decisions it caused (possibly none). Robot requests that became
  // due are appended to `*requests` when non-null. Never throws on bad input: an input that does
  // not fit the state (unknown part, a CP2 event with nothing expected) gives an "ignored"
  // decision with the reason.
  std::vector<Decision> step(const CellInput& in, std::vector<RobotRequest>* requests = nullptr);

  // The display's instruction, part, assembly, alerts and pose correction (safety and the top
  // view are the app's). Cost: copies the current view.
  [[nodiscard]] display::DisplayState view() const;
  [[nodiscard]] Awaiting awaiting() const;
  [[nodiscard]] std::string expected_part() const;  // what the human should bring; "" when none
  [[nodiscard]] std::string awaited_cp2_part() const;  // the part CP2 should check; "" when none
  [[nodiscard]] std::string pending_confirm_id() const;  // the human step to confirm; "" when none
  [[nodiscard]] std::vector<std::string> assembled() const;  // in order of assembly
  [[nodiscard]] std::vector<std::string> sequence() const;   // current plan, base first
  [[nodiscard]] bool complete() const;
  [[nodiscard]] bool robot_busy() const;

  struct Stats {
    int deviations_error = 0, deviations_improvement = 0, deviations_adjustment = 0;
    int safety_stops = 0, robot_failures = 0;
    // Of safety_stops, those that began while a robot job was pending: the STOPs that held up
    // the robot's work. The others held a robot that had nothing to do (a person working next
    // to it), which is the standstill monitoring of ISO/TS 15066 rather than lost work.
    int safety_stops_robot_pending = 0;
  };
  [[nodiscard]] Stats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hybridcell::cell
