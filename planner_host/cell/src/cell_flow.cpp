#include "hybridcell/cell/cell_flow.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hybridcell/planning/precedence.hpp"

namespace hybridcell::cell {
namespace {

using planning::bit;
using planning::Deviation;
using planning::PartMask;

enum class Human : std::uint8_t { kIdle, kPick, kReturn, kPlaceFixture, kPlaceCp2, kAwaitRobot, kFinish, kDone };

std::string join(const std::vector<std::string>& lines, const char* sep) {
  std::string out;
  for (const auto& l : lines) out += (out.empty() ? "" : sep) + l;
  return out;
}

}  // namespace

const char* to_string(InputKind k) {
  switch (k) {
    case InputKind::kStart: return "start";
    case InputKind::kCp1Taken: return "cp1_taken";
    case InputKind::kCp1Restored: return "cp1_restored";
    case InputKind::kCp2Placed: return "cp2_placed";
    case InputKind::kRobotPicked: return "robot_picked";
    case InputKind::kRobotDone: return "robot_done";
    case InputKind::kRobotFailed: return "robot_failed";
    case InputKind::kSafety: return "safety";
    case InputKind::kHumans: return "humans";
    case InputKind::kConfirm: return "confirm";
    case InputKind::kTick: return "tick";
  }
  return "tick";
}

struct CellFlow::Impl {
  CellPlan plan;
  FlowConfig config;
  planning::FeasibilityOracle oracle;
  std::vector<int> sequence;
  std::vector<int> order;  // assembled, in order
  PartMask assembled = 0, committed = 0;

  Human human = Human::kIdle;
  int hand = -1;            // the part the human carries (or returns; -1 = unrecognised)
  int finish_part = -1;     // the part whose finishing steps run or are due
  std::size_t finish_index = 0;
  double step_since = 0;    // when the current confirmable step began
  std::vector<std::string> corrections;
  std::optional<display::Pose> observed;
  int cp2_part = -1;        // accepted at CP2, not yet taken by the robot
  display::Pose cp2_pose;
  bool cp2_requested = false;
  int robot_part = -1;      // the robot's current job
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
      : plan(std::move(p)), config(c), oracle(static_cast<int>(plan.parts.size()), plan.before, product_mask(plan)) {
    if (plan.base < 0 || plan.base >= static_cast<int>(plan.parts.size())) {
      throw std::invalid_argument("cell plan: base index out of range");
    }
    for (int s : plan.sequence) {
      if (s < 0 || s >= static_cast<int>(plan.parts.size())) throw std::invalid_argument("cell plan: sequence index out of range");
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
  bool complete() const { return (assembled & oracle.product()) == oracle.product() && finish_part < 0; }

  void emit(std::vector<Decision>& out, double t, std::string kind, int part, std::string text) const {
    out.push_back({t, std::move(kind), part >= 0 ? name(part) : std::string(), std::move(text)});
  }

  // Next human step after a part is handed over (or finished): the next pick, or wait/done.
  void next_human(double t) {
    corrections.clear();
    observed.reset();
    if (finish_part >= 0 && (assembled & bit(finish_part)) != 0) {
      human = Human::kFinish;
      step_since = t;
      return;
    }
    const int e = expected();
    human = e >= 0 ? Human::kPick : Human::kDone;
    hand = -1;
  }

  void dispatch_robot(std::vector<Decision>& out, std::vector<RobotRequest>* requests, double t) {
    if (robot_part >= 0 || cp2_part < 0 || cp2_requested || finish_part >= 0 || robot_failed_part >= 0) return;
    RobotRequest r;
    r.part = name(cp2_part);
    r.pick = cp2_pose;
    r.place = info(cp2_part).target;
    const auto& path = info(cp2_part).insertion_path_m;
    if (path.size() >= 2) {
      const auto& a = path[path.size() - 2];
      const auto& b = path.back();
      const double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (n > 1e-9) r.insertion_direction = {d[0] / n, d[1] / n, d[2] / n};
    }
    for (int p : order) r.assembled.push_back(name(p));
    robot_part = cp2_part;
    cp2_requested = true;
    emit(out, t, "robot_request", cp2_part, "Robot: pick " + name(cp2_part) + " at control point 2 and assemble it");
    if (requests != nullptr) requests->push_back(std::move(r));
  }

  void mark_assembled(int p, std::vector<Decision>& out, double t) {
    assembled |= bit(p);
    committed |= bit(p);
    order.push_back(p);
    emit(out, t, "assembled", p, name(p) + " is in the assembly (" + std::to_string(order.size()) + " parts)");
    if (!info(p).finishing.empty()) {
      finish_part = p;
      finish_index = 0;
    }
  }

  void finish_confirmed(std::vector<Decision>& out, std::vector<RobotRequest>* requests, double t) {
    emit(out, t, "confirm", finish_part, info(finish_part).finishing[finish_index]);
    if (++finish_index >= info(finish_part).finishing.size()) {
      finish_part = -1;
      next_human(t);
      dispatch_robot(out, requests, t);
    } else {
      step_since = t;
    }
  }

  void on_cp1(const CellInput& in, std::vector<Decision>& out) {
    if (human != Human::kPick) {
      emit(out, in.t_s, "ignored", -1, "CP1 reported " + in.part + " while no pick was expected");
      return;
    }
    const int e = expected();
    const int p = plan.index_of(in.part);
    const Deviation d = p < 0 ? Deviation::kProcessError : oracle.classify(committed, e, p, true);
    if (d == Deviation::kProcessError) {
      ++stats.deviations_error;
      alarm_id = "cp1-wrong-part-" + std::to_string(++alarm_count);
      const std::string what = p < 0 ? "The part you took was not recognised (" + in.detail + ")"
                                     : (info(p).in_product ? name(p) + " cannot go next"
                                                           : name(p) + " is not part of this product");
      alarm_text = "WRONG PART: " + what + ". Return it to the bin and pick up " + name(e) + ".";
      human = Human::kReturn;
      hand = p;
      emit(out, in.t_s, "alarm", p, alarm_text);
      return;
    }
    hand = p;
    committed |= bit(p);
    if (d == Deviation::kImprovement) {
      ++stats.deviations_improvement;
      std::vector<int> seq = order;
      for (int s : sequence) {
        if ((committed & bit(s)) != 0 && (assembled & bit(s)) == 0 && s != p) seq.push_back(s);
      }
      seq.push_back(p);
      for (int s : oracle.default_sequence(committed)) seq.push_back(s);
      sequence = seq;
      std::vector<std::string> names;
      for (int s : sequence) names.push_back(name(s));
      emit(out, in.t_s, "improvement", p,
           name(p) + " instead of " + name(e) + ": accepted, new sequence " + join(names, ", "));
    } else {
      emit(out, in.t_s, "accept", p, name(p) + " as planned");
    }
    human = p == plan.base ? Human::kPlaceFixture : Human::kPlaceCp2;
    step_since = in.t_s;
  }

  void on_restored(const CellInput& in, std::vector<Decision>& out) {
    if (human != Human::kReturn) {
      emit(out, in.t_s, "ignored", -1, "CP1 restored while no part was to be returned");
      return;
    }
    emit(out, in.t_s, "alarm_cleared", hand, "the part is back in the bin");
    alarm_id.clear();
    next_human(in.t_s);
  }

  void on_cp2(const CellInput& in, std::vector<Decision>& out, std::vector<RobotRequest>* requests) {
    if (human != Human::kPlaceCp2 || cp2_part >= 0 || in.part != name(hand)) {
      emit(out, in.t_s, "ignored", -1, "CP2 reported " + in.part + " while it waits for " +
                                           (human == Human::kPlaceCp2 && cp2_part < 0 ? name(hand) : "nothing"));
      return;
    }
    if (!in.pose_ok) {
      const Deviation d = oracle.classify(committed & ~bit(hand), hand, hand, false);
      ++stats.deviations_adjustment;
      corrections = in.corrections;
      observed = in.measured;
      emit(out, in.t_s, "wait_pose", hand,
           std::string(planning::to_string(d)) + ": robot waits; " + join(in.corrections, "; "));
      return;
    }
    cp2_part = hand;
    cp2_pose = in.measured;
    cp2_requested = false;
    emit(out, in.t_s, "cp2_ok", hand, name(hand) + " in the right pose at control point 2");
    const int p = hand;
    dispatch_robot(out, requests, in.t_s);
    if (!info(p).finishing.empty()) {
      human = Human::kAwaitRobot;
      corrections.clear();
      observed.reset();
    } else {
      next_human(in.t_s);
    }
  }

  void on_robot(const CellInput& in, std::vector<Decision>& out, std::vector<RobotRequest>* requests) {
    const int p = plan.index_of(in.part);
    if (p < 0 || p != robot_part) {
      emit(out, in.t_s, "ignored", -1, std::string("robot reported ") + to_string(in.kind) + " for " + in.part +
                                           " while its job is " + (robot_part >= 0 ? name(robot_part) : "none"));
      return;
    }
    if (in.kind == InputKind::kRobotPicked) {
      if (cp2_part == p) cp2_part = -1;
      emit(out, in.t_s, "robot_picked", p, "Robot holds " + name(p) + "; control point 2 is free");
      return;
    }
    if (in.kind == InputKind::kRobotFailed) {
      ++stats.robot_failures;
      robot_part = -1;
      robot_failed_part = p;
      robot_failed_since = in.t_s;
      robot_alarm_id = "robot-failed-" + std::to_string(++alarm_count);
      robot_alarm_text = "ROBOT could not assemble " + name(p) + ": " + in.detail + ". Operator: check the cell.";
      emit(out, in.t_s, "robot_failed", p, robot_alarm_text);
      return;
    }
    robot_part = -1;
    if (cp2_part == p) cp2_part = -1;
    mark_assembled(p, out, in.t_s);
    if (human == Human::kAwaitRobot && finish_part == p) {
      human = Human::kFinish;
      step_since = in.t_s;
    }
    dispatch_robot(out, requests, in.t_s);
    if (complete()) {
      human = Human::kDone;
      emit(out, in.t_s, "complete", -1, "Assembly complete: " + std::to_string(order.size()) + " parts");
    }
  }

  void retry_robot(std::vector<Decision>& out, std::vector<RobotRequest>* requests, double t) {
    const int p = robot_failed_part;
    robot_failed_part = -1;
    robot_alarm_id.clear();
    emit(out, t, "robot_retry", p, "Robot retries " + name(p));
    cp2_part = p;
    cp2_requested = false;
    dispatch_robot(out, requests, t);
  }

  std::string confirm_id() const {
    if (human == Human::kPlaceFixture) return "fixture-" + std::to_string(hand);
    if (human == Human::kFinish) return "finish-" + std::to_string(finish_part) + "-" + std::to_string(finish_index);
    return "";
  }
  std::string robot_retry_id() const { return robot_failed_part >= 0 ? robot_alarm_id : ""; }

  void on_confirm(const std::string& id, std::vector<Decision>& out, std::vector<RobotRequest>* requests, double t) {
    if (!id.empty() && id == robot_retry_id()) {
      retry_robot(out, requests, t);
      return;
    }
    if (id.empty() || id != confirm_id()) {
      emit(out, t, "ignored", -1, "confirmation \"" + id + "\" does not match the current step");
      return;
    }
    if (human == Human::kPlaceFixture) {
      emit(out, t, "confirm", hand, name(hand) + " placed on the fixture");
      mark_assembled(hand, out, t);
      next_human(t);
      if (complete()) emit(out, t, "complete", -1, "Assembly complete: " + std::to_string(order.size()) + " parts");
      return;
    }
    finish_confirmed(out, requests, t);
    if (complete()) {
      human = Human::kDone;
      emit(out, t, "complete", -1, "Assembly complete: " + std::to_string(order.size()) + " parts");
    }
  }

  void on_tick(double t, std::vector<Decision>& out, std::vector<RobotRequest>* requests) {
    const double wait = config.human_step_confirm_s;
    if (wait <= 0) return;
    if (!confirm_id().empty() && t - step_since >= wait) on_confirm(confirm_id(), out, requests, t);
    if (robot_failed_part >= 0 && t - robot_failed_since >= wait) retry_robot(out, requests, t);
  }

  void on_start(const CellInput& in, std::vector<Decision>& out) {
    if (human != Human::kIdle) {
      emit(out, in.t_s, "ignored", -1, "start while running");
      return;
    }
    if (!in.part.empty()) {
      const int last = plan.index_of(in.part);
      const auto it = std::find(sequence.begin(), sequence.end(), last);
      if (last < 0 || it == sequence.end()) {
        emit(out, in.t_s, "ignored", -1, "start after " + in.part + ": not in the sequence; starting from the beginning");
      } else {
        for (auto s = sequence.begin(); s != it + 1; ++s) {
          assembled |= bit(*s);
          committed |= bit(*s);
          order.push_back(*s);
        }
        emit(out, in.t_s, "start", last, "starting with " + std::to_string(order.size()) + " parts assembled, up to " + in.part);
      }
    }
    next_human(in.t_s);
    if (complete()) emit(out, in.t_s, "complete", -1, "Assembly complete: " + std::to_string(order.size()) + " parts");
  }

  void on_safety(const CellInput& in, std::vector<Decision>& out) {
    const bool stopped = in.mode == display::SafetyMode::kStop || in.mode == display::SafetyMode::kFault;
    const bool was_stopped = safety == display::SafetyMode::kStop || safety == display::SafetyMode::kFault;
    safety = in.mode;
    safety_detail = in.detail;
    if (!stopped) {
      if (was_stopped && safety_ran) emit(out, in.t_s, "safety_resume", -1, "robot may move again (" + std::string(display::to_string(in.mode)) + ")");
      safety_ran = true;
    } else if (!was_stopped && safety_ran) {
      ++stats.safety_stops;
      emit(out, in.t_s, "safety_stop", robot_part, std::string(display::to_string(in.mode)) + ": " + in.detail);
    }
  }

  void on_humans(const CellInput& in, std::vector<Decision>& out) {
    const bool clear_needed = in.human_in_robot_zone && robot_part >= 0;
    if (clear_needed && !keep_clear) emit(out, in.t_s, "keep_clear", robot_part, "Step back: the robot is moving");
    keep_clear = clear_needed;
  }

  display::DisplayState view() const;
};

display::DisplayState CellFlow::Impl::view() const {
  display::DisplayState v;
  // Human steps of the current sequence: pick, place, then the part's finishing steps.
  int step = 0, count = 0, shown = 0;
  const int e = expected();
  for (int p : sequence) {
    const int pick = ++count, place = ++count;
    if ((human == Human::kPick || human == Human::kReturn) && p == e) step = pick;
    if ((human == Human::kPlaceFixture || human == Human::kPlaceCp2 || human == Human::kAwaitRobot) && p == hand) step = place;
    for (std::size_t i = 0; i < info(p).finishing.size(); ++i) {
      ++count;
      if (human == Human::kFinish && p == finish_part && i == finish_index) step = count;
    }
  }
  auto& ins = v.instruction;
  ins.step_count = count;
  ins.step = human == Human::kDone ? count : step;
  v.action.confirm_id = confirm_id();
  switch (human) {
    case Human::kIdle:
      ins.step = 0;
      break;
    case Human::kPick:
      shown = e;
      v.action.kind = "pick";
      ins.text = "Pick up " + name(e);
      ins.look_alike_hint = join(info(e).pick_warnings, "; ");
      break;
    case Human::kReturn:
      shown = hand;
      v.action.kind = "return";
      ins.text = "Return " + (hand >= 0 ? name(hand) : std::string("the part")) + " to the bin";
      break;
    case Human::kPlaceFixture:
      shown = hand;
      v.action.kind = "place_fixture";
      ins.text = "Place " + name(hand) + " on the fixture of the ASSEMBLY TABLE";
      v.action.place = info(hand).target;
      break;
    case Human::kPlaceCp2:
      shown = hand;
      if (cp2_part >= 0) {
        v.action.kind = "wait";
        ins.text = "Wait until the robot has taken " + name(cp2_part) + ", then place " + name(hand) + " on ASSEMBLY TABLE";
      } else if (!corrections.empty()) {
        v.action.kind = "correct";
        ins.text = "Correct the pose of " + name(hand) + ": " + corrections.front();
        v.action.place = info(hand).intake;
      } else {
        v.action.kind = "place_intake";
        ins.text = "Place " + name(hand) + " on ASSEMBLY TABLE";
        v.action.place = info(hand).intake;
      }
      break;
    case Human::kAwaitRobot:
      shown = hand;
      v.action.kind = "wait";
      ins.text = "Wait while the robot assembles " + name(hand);
      break;
    case Human::kFinish:
      shown = finish_part;
      v.action.kind = "finish";
      ins.text = info(finish_part).finishing[finish_index];
      break;
    case Human::kDone:
      shown = -1;
      v.action.kind = complete() ? "done" : "wait";
      ins.text = complete() ? "Assembly complete" : "Wait while the robot assembles the last part";
      break;
  }
  if (human != Human::kIdle && shown >= 0) {
    ins.part_name = name(shown);
    const PartInfo& pi = info(shown);
    display::PartView pv;
    pv.name = pi.name;
    pv.target = pi.target;
    pv.insertion_path_m = pi.insertion_path_m;
    pv.exploded_offset_m = pi.exploded_offset_m;
    pv.look_alikes = pi.look_alikes;
    if (human == Human::kPlaceCp2 && observed) {
      pv.observed = observed;
      pv.target = pi.intake;
    }
    v.part = pv;
  }
  for (int p : order) v.assembled.push_back({name(p), "", info(p).target});
  if (!alarm_id.empty()) v.alerts.push_back({display::Severity::kAlarm, alarm_id, alarm_text});
  if (!robot_alarm_id.empty()) v.alerts.push_back({display::Severity::kAlarm, robot_alarm_id, robot_alarm_text});
  if (human == Human::kPlaceCp2 && !corrections.empty()) {
    v.pose_corrections = corrections;
    v.pose_correction = join(corrections, "; ");
    v.alerts.push_back({display::Severity::kWarning, "cp2-pose-" + name(hand),
                        "WRONG POSE: " + name(hand) + " at control point 2; the robot waits. " + v.pose_correction});
  }
  if (keep_clear) v.alerts.push_back({display::Severity::kWarning, "keep-clear", "Step back: the robot is moving"});
  if (safety == display::SafetyMode::kFault) {
    v.alerts.push_back({display::Severity::kAlarm, "safety-fault", "SAFETY FAULT: " + safety_detail + ". Operator reset needed."});
  } else if (safety == display::SafetyMode::kStop && safety_ran) {
    v.alerts.push_back({display::Severity::kWarning, "safety-stop", "ROBOT STOPPED: " + safety_detail});
  }
  return v;
}

CellFlow::CellFlow(CellPlan plan, FlowConfig config) : impl_(std::make_unique<Impl>(std::move(plan), config)) {}
CellFlow::~CellFlow() = default;

std::vector<Decision> CellFlow::step(const CellInput& in, std::vector<RobotRequest>* requests) {
  std::vector<Decision> out;
  Impl& m = *impl_;
  switch (in.kind) {
    case InputKind::kStart: m.on_start(in, out); break;
    case InputKind::kCp1Taken: m.on_cp1(in, out); break;
    case InputKind::kCp1Restored: m.on_restored(in, out); break;
    case InputKind::kCp2Placed: m.on_cp2(in, out, requests); break;
    case InputKind::kRobotPicked:
    case InputKind::kRobotDone:
    case InputKind::kRobotFailed: m.on_robot(in, out, requests); break;
    case InputKind::kSafety: m.on_safety(in, out); break;
    case InputKind::kHumans: m.on_humans(in, out); break;
    case InputKind::kConfirm: m.on_confirm(in.confirm_id, out, requests, in.t_s); break;
    case InputKind::kTick: m.on_tick(in.t_s, out, requests); break;
  }
  const display::DisplayState v = m.view();
  const std::string key = v.action.kind + "|" + v.instruction.text;
  if (key != m.last_instruction) {
    m.last_instruction = key;
    m.emit(out, in.t_s, "instruct", m.plan.index_of(v.instruction.part_name), v.instruction.text);
  }
  return out;
}

display::DisplayState CellFlow::view() const { return impl_->view(); }
bool CellFlow::complete() const { return impl_->complete(); }
bool CellFlow::robot_busy() const { return impl_->robot_part >= 0; }
CellFlow::Stats CellFlow::stats() const { return impl_->stats; }
std::string CellFlow::pending_confirm_id() const {
  const std::string id = impl_->confirm_id();
  return id.empty() ? impl_->robot_retry_id() : id;
}
std::string CellFlow::expected_part() const {
  const int e = impl_->expected();
  return e >= 0 ? impl_->name(e) : "";
}
std::string CellFlow::awaited_cp2_part() const {
  const Impl& m = *impl_;
  return m.human == Human::kPlaceCp2 && m.cp2_part < 0 ? m.name(m.hand) : "";
}
Awaiting CellFlow::awaiting() const {
  const Impl& m = *impl_;
  if (m.human == Human::kPick) return Awaiting::kCp1Pick;
  if (m.human == Human::kReturn) return Awaiting::kCp1Return;
  if (m.human == Human::kPlaceCp2 && m.cp2_part < 0) return Awaiting::kCp2Placement;
  return Awaiting::kNothing;
}
std::vector<std::string> CellFlow::assembled() const {
  std::vector<std::string> out;
  for (int p : impl_->order) out.push_back(impl_->name(p));
  return out;
}
std::vector<std::string> CellFlow::sequence() const {
  std::vector<std::string> out;
  for (int p : impl_->sequence) out.push_back(impl_->name(p));
  return out;
}

}  // namespace hybridcell::cell
