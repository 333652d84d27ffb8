// CellFlow's state and the handlers that change it (private to hc_cell). The handlers are split
// by concern: the human's track (flow_human.cpp: picks at CP1, placements at CP2 or on the
// fixture, confirmations, finishing steps), the robot's track (flow_robot.cpp: one job at a
// time from CP2 into the assembly), safety and tracking inputs (cell_flow.cpp), and what the
// display shows (flow_view.cpp). Every handler appends its decisions to `out`; none does I/O.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hybridcell/cell/cell_flow.hpp"
#include "hybridcell/planning/precedence.hpp"

namespace hybridcell::cell {

enum class Human : std::uint8_t {
  kIdle,
  kPick,
  kReturn,
  kPlaceFixture,
  kPlaceCp2,
  kAwaitRobot,
  kFinish,
  kDone
};

// `lines` joined with `sep`.
std::string join_lines(const std::vector<std::string>& lines, const char* sep);

using planning::bit;
using planning::Deviation;
using planning::PartMask;

struct CellFlow::Impl {
  CellPlan plan;
  FlowConfig config;
  planning::FeasibilityOracle oracle;
  std::vector<int> sequence;
  std::vector<int> order;  // assembled, in order
  PartMask assembled = 0, committed = 0;

  Human human = Human::kIdle;
  int hand = -1;         // the part the human carries (or returns; -1 = unrecognised)
  int finish_part = -1;  // the part whose finishing steps run or are due
  std::size_t finish_index = 0;
  double step_since = 0;  // when the current confirmable step began
  std::vector<std::string> corrections;
  std::optional<display::Pose> observed;
  int cp2_part = -1;  // accepted at CP2, not yet taken by the robot
  display::Pose cp2_pose;
  bool cp2_requested = false;
  int robot_part = -1;  // the robot's current job
  int robot_failed_part = -1;
  double robot_failed_since = 0;

  display::SafetyMode safety = display::SafetyMode::kStop;
  bool safety_ran = false;  // RUN or SLOW seen since start: a later STOP is a stop of the cell
  std::string safety_detail;
  bool keep_clear = false;
  int alarm_count = 0;
  std::string alarm_id;  // current wrong-part alarm
  std::string alarm_text;
  std::string robot_alarm_id, robot_alarm_text;
  std::string last_instruction;
  Stats stats;

  Impl(CellPlan p, FlowConfig c)
      : plan(std::move(p)),
        config(c),
        oracle(static_cast<int>(plan.parts.size()), plan.before, product_mask(plan)) {
    if (plan.base < 0 || plan.base >= static_cast<int>(plan.parts.size())) {
      throw std::invalid_argument("cell plan: base index out of range");
    }
    for (int s : plan.sequence) {
      if (s < 0 || s >= static_cast<int>(plan.parts.size()))
        throw std::invalid_argument("cell plan: sequence index out of range");
    }
    sequence = plan.sequence;
  }
  static PartMask product_mask(const CellPlan& p) {
    if (p.parts.size() > static_cast<std::size_t>(planning::FeasibilityOracle::kMaxParts)) {
      throw std::invalid_argument("cell plan: more than 64 parts");
    }
    PartMask m = 0;
    for (std::size_t i = 0; i < p.parts.size(); ++i) {
      if (p.parts[i].in_product) m |= bit(static_cast<int>(i));
    }
    return m;
  }
  const std::string& name(int p) const {
    static const std::string unknown = "unknown part";
    return p >= 0 ? plan.parts[static_cast<std::size_t>(p)].name : unknown;
  }
  const PartInfo& info(int p) const { return plan.parts[static_cast<std::size_t>(p)]; }

  // The part the plan expects next: the first of the sequence not committed yet.
  int expected() const {
    for (int p : sequence) {
      if ((committed & bit(p)) == 0) return p;
    }
    return -1;
  }
  bool complete() const {
    return (assembled & oracle.product()) == oracle.product() && finish_part < 0;
  }

  void emit(std::vector<Decision>& out, double t, std::string kind, int part,
            std::string text) const {
    out.push_back({t, std::move(kind), part >= 0 ? name(part) : std::string(), std::move(text)});
  }

  // The human's track (flow_human.cpp).
  // Next human step after a part is handed over (or finished): the next pick, or wait/done.
  void next_human(double t);
  void on_start(const CellInput& in, std::vector<Decision>& out);
  void on_cp1(const CellInput& in, std::vector<Decision>& out);
  void on_restored(const CellInput& in, std::vector<Decision>& out);
  void on_cp2(const CellInput& in, std::vector<Decision>& out, std::vector<RobotRequest>* requests);
  void finish_confirmed(std::vector<Decision>& out, std::vector<RobotRequest>* requests, double t);
  // The human step the display's "Done" confirms now ("" when none).
  std::string confirm_id() const;
  void on_confirm(const std::string& id, std::vector<Decision>& out,
                  std::vector<RobotRequest>* requests, double t);
  void on_tick(double t, std::vector<Decision>& out, std::vector<RobotRequest>* requests);

  // The robot's track (flow_robot.cpp).
  void dispatch_robot(std::vector<Decision>& out, std::vector<RobotRequest>* requests, double t);
  void mark_assembled(int p, std::vector<Decision>& out, double t);
  void on_robot(const CellInput& in, std::vector<Decision>& out,
                std::vector<RobotRequest>* requests);
  void retry_robot(std::vector<Decision>& out, std::vector<RobotRequest>* requests, double t);
  std::string robot_retry_id() const { return robot_failed_part >= 0 ? robot_alarm_id : ""; }

  // Safety and tracking (cell_flow.cpp).
  void on_safety(const CellInput& in, std::vector<Decision>& out);
  void on_humans(const CellInput& in, std::vector<Decision>& out);

  // What the display shows (flow_view.cpp).
  display::DisplayState view() const;
  void instruction_view(display::DisplayState* v, int* shown) const;
  display::PartView part_view(int shown) const;
  void alerts_view(display::DisplayState* v) const;
};

}  // namespace hybridcell::cell
