#include "hybridcell/cell/cell_flow.hpp"

#include "flow_state.hpp"

namespace hybridcell::cell {

std::string join_lines(const std::vector<std::string>& lines, const char* sep) {
  std::string out;
  for (const auto& l : lines) out += (out.empty() ? "" : sep) + l;
  return out;
}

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

void CellFlow::Impl::on_safety(const CellInput& in, std::vector<Decision>& out) {
  const bool stopped =
      in.mode == display::SafetyMode::kStop || in.mode == display::SafetyMode::kFault;
  const bool was_stopped =
      safety == display::SafetyMode::kStop || safety == display::SafetyMode::kFault;
  safety = in.mode;
  safety_detail = in.detail;
  if (!stopped) {
    if (was_stopped && safety_ran)
      emit(out, in.t_s, "safety_resume", -1,
           "robot may move again (" + std::string(display::to_string(in.mode)) + ")");
    safety_ran = true;
  } else if (!was_stopped && safety_ran) {
    ++stats.safety_stops;
    if (robot_part >= 0) ++stats.safety_stops_robot_pending;
    emit(out, in.t_s, "safety_stop", robot_part,
         std::string(display::to_string(in.mode)) + ": " + in.detail);
  }
}

void CellFlow::Impl::on_humans(const CellInput& in, std::vector<Decision>& out) {
  const bool clear_needed = in.human_in_robot_zone && robot_part >= 0;
  if (clear_needed && !keep_clear)
    emit(out, in.t_s, "keep_clear", robot_part, "Step back: the robot is moving");
  keep_clear = clear_needed;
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
