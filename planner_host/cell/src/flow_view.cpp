// CellFlow, what the display shows: the human's instruction and step count, the part in hand
// with its target, the assembly so far, and the alerts (wrong part, robot failure, wrong pose,
// keep clear, safety stop or fault).
#include "flow_state.hpp"

namespace hybridcell::cell {

// Step count and current step (pick, place, then the part's finishing steps, over the current
// sequence), the instruction text and the display action; `*shown` is the part it is about.
void CellFlow::Impl::instruction_view(display::DisplayState* v, int* shown) const {
  int step = 0, count = 0;
  const int e = expected();
  for (int p : sequence) {
    const int pick = ++count, place = ++count;
    if ((human == Human::kPick || human == Human::kReturn) && p == e) step = pick;
    if ((human == Human::kPlaceFixture || human == Human::kPlaceCp2 ||
         human == Human::kAwaitRobot) &&
        p == hand)
      step = place;
    for (std::size_t i = 0; i < info(p).finishing.size(); ++i) {
      ++count;
      if (human == Human::kFinish && p == finish_part && i == finish_index) step = count;
    }
  }
  auto& ins = v->instruction;
  ins.step_count = count;
  ins.step = human == Human::kDone ? count : step;
  v->action.confirm_id = confirm_id();
  *shown = 0;
  switch (human) {
    case Human::kIdle:
      ins.step = 0;
      break;
    case Human::kPick:
      *shown = e;
      v->action.kind = "pick";
      ins.text = "Pick up " + name(e);
      ins.look_alike_hint = join_lines(info(e).pick_warnings, "; ");
      break;
    case Human::kReturn:
      *shown = hand;
      v->action.kind = "return";
      ins.text = "Return " + (hand >= 0 ? name(hand) : std::string("the part")) + " to the bin";
      break;
    case Human::kPlaceFixture:
      *shown = hand;
      v->action.kind = "place_fixture";
      ins.text = "Place " + name(hand) + " on the fixture of the ASSEMBLY TABLE";
      v->action.place = info(hand).target;
      break;
    case Human::kPlaceCp2:
      *shown = hand;
      if (cp2_part >= 0) {
        v->action.kind = "wait";
        ins.text = "Wait until the robot has taken " + name(cp2_part) + ", then place " +
                   name(hand) + " on ASSEMBLY TABLE";
      } else if (!corrections.empty()) {
        v->action.kind = "correct";
        ins.text = "Correct the pose of " + name(hand) + ": " + corrections.front();
        v->action.place = info(hand).intake;
      } else {
        v->action.kind = "place_intake";
        ins.text = "Place " + name(hand) + " on ASSEMBLY TABLE";
        v->action.place = info(hand).intake;
      }
      break;
    case Human::kAwaitRobot:
      *shown = hand;
      v->action.kind = "wait";
      ins.text = "Wait while the robot assembles " + name(hand);
      break;
    case Human::kFinish:
      *shown = finish_part;
      v->action.kind = "finish";
      ins.text = info(finish_part).finishing[finish_index];
      break;
    case Human::kDone:
      *shown = -1;
      v->action.kind = complete() ? "done" : "wait";
      ins.text = complete() ? "Assembly complete" : "Wait while the robot assembles the last part";
      break;
  }
}

// The part `shown` with its target; while a wrong pose at CP2 is corrected, the observed pose
// against the intake pose instead.
display::PartView CellFlow::Impl::part_view(int shown) const {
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
  return pv;
}

void CellFlow::Impl::alerts_view(display::DisplayState* v) const {
  if (!alarm_id.empty()) v->alerts.push_back({display::Severity::kAlarm, alarm_id, alarm_text});
  if (!robot_alarm_id.empty())
    v->alerts.push_back({display::Severity::kAlarm, robot_alarm_id, robot_alarm_text});
  if (human == Human::kPlaceCp2 && !corrections.empty()) {
    v->pose_corrections = corrections;
    v->pose_correction = join_lines(corrections, "; ");
    v->alerts.push_back({display::Severity::kWarning, "cp2-pose-" + name(hand),
                         "WRONG POSE: " + name(hand) + " at control point 2; the robot waits. " +
                             v->pose_correction});
  }
  if (keep_clear)
    v->alerts.push_back(
        {display::Severity::kWarning, "keep-clear", "Step back: the robot is moving"});
  if (safety == display::SafetyMode::kFault) {
    v->alerts.push_back({display::Severity::kAlarm, "safety-fault",
                         "SAFETY FAULT: " + safety_detail + ". Operator reset needed."});
  } else if (safety == display::SafetyMode::kStop && safety_ran) {
    v->alerts.push_back(
        {display::Severity::kWarning, "safety-stop", "ROBOT STOPPED: " + safety_detail});
  }
}

display::DisplayState CellFlow::Impl::view() const {
  display::DisplayState v;
  int shown = -1;
  instruction_view(&v, &shown);
  if (human != Human::kIdle && shown >= 0) {
    v.instruction.part_name = name(shown);
    v.part = part_view(shown);
  }
  for (int p : order) v.assembled.push_back({name(p), "", info(p).target});
  alerts_view(&v);
  return v;
}

}  // namespace hybridcell::cell
