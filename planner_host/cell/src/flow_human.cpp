// CellFlow, the human's track: picks at CP1 (deviations classified by the oracle), placements
// at CP2 or on the fixture, returns, confirmations and finishing steps.
#include <algorithm>

#include "flow_state.hpp"

namespace hybridcell::cell {

void CellFlow::Impl::next_human(double t) {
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

void CellFlow::Impl::on_start(const CellInput& in, std::vector<Decision>& out) {
  if (human != Human::kIdle) {
    emit(out, in.t_s, "ignored", -1, "start while running");
    return;
  }
  if (!in.part.empty()) {
    const int last = plan.index_of(in.part);
    const auto it = std::find(sequence.begin(), sequence.end(), last);
    if (last < 0 || it == sequence.end()) {
      emit(out, in.t_s, "ignored", -1,
           "start after " + in.part + ": not in the sequence; starting from the beginning");
    } else {
      for (auto s = sequence.begin(); s != it + 1; ++s) {
        assembled |= bit(*s);
        committed |= bit(*s);
        order.push_back(*s);
      }
      emit(out, in.t_s, "start", last,
           "starting with " + std::to_string(order.size()) + " parts assembled, up to " + in.part);
    }
  }
  next_human(in.t_s);
  if (complete())
    emit(out, in.t_s, "complete", -1,
         "Assembly complete: " + std::to_string(order.size()) + " parts");
}

void CellFlow::Impl::on_cp1(const CellInput& in, std::vector<Decision>& out) {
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
    const std::string what = p < 0
                                 ? "The part you took was not recognised (" + in.detail + ")"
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
    emit(
        out, in.t_s, "improvement", p,
        name(p) + " instead of " + name(e) + ": accepted, new sequence " + join_lines(names, ", "));
  } else {
    emit(out, in.t_s, "accept", p, name(p) + " as planned");
  }
  human = p == plan.base ? Human::kPlaceFixture : Human::kPlaceCp2;
  step_since = in.t_s;
}

void CellFlow::Impl::on_restored(const CellInput& in, std::vector<Decision>& out) {
  if (human != Human::kReturn) {
    emit(out, in.t_s, "ignored", -1, "CP1 restored while no part was to be returned");
    return;
  }
  emit(out, in.t_s, "alarm_cleared", hand, "the part is back in the bin");
  alarm_id.clear();
  next_human(in.t_s);
}

void CellFlow::Impl::on_cp2(const CellInput& in, std::vector<Decision>& out,
                            std::vector<RobotRequest>* requests) {
  if (human != Human::kPlaceCp2 || cp2_part >= 0 || in.part != name(hand)) {
    emit(out, in.t_s, "ignored", -1,
         "CP2 reported " + in.part + " while it waits for " +
             (human == Human::kPlaceCp2 && cp2_part < 0 ? name(hand) : "nothing"));
    return;
  }
  if (!in.pose_ok) {
    const Deviation d = oracle.classify(committed & ~bit(hand), hand, hand, false);
    ++stats.deviations_adjustment;
    corrections = in.corrections;
    observed = in.measured;
    emit(
        out, in.t_s, "wait_pose", hand,
        std::string(planning::to_string(d)) + ": robot waits; " + join_lines(in.corrections, "; "));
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

void CellFlow::Impl::finish_confirmed(std::vector<Decision>& out,
                                      std::vector<RobotRequest>* requests, double t) {
  emit(out, t, "confirm", finish_part, info(finish_part).finishing[finish_index]);
  if (++finish_index >= info(finish_part).finishing.size()) {
    finish_part = -1;
    next_human(t);
    dispatch_robot(out, requests, t);
  } else {
    step_since = t;
  }
}

std::string CellFlow::Impl::confirm_id() const {
  if (human == Human::kPlaceFixture) return "fixture-" + std::to_string(hand);
  if (human == Human::kFinish)
    return "finish-" + std::to_string(finish_part) + "-" + std::to_string(finish_index);
  return "";
}

void CellFlow::Impl::on_confirm(const std::string& id, std::vector<Decision>& out,
                                std::vector<RobotRequest>* requests, double t) {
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
    if (complete())
      emit(out, t, "complete", -1, "Assembly complete: " + std::to_string(order.size()) + " parts");
    return;
  }
  finish_confirmed(out, requests, t);
  if (complete()) {
    human = Human::kDone;
    emit(out, t, "complete", -1, "Assembly complete: " + std::to_string(order.size()) + " parts");
  }
}

void CellFlow::Impl::on_tick(double t, std::vector<Decision>& out,
                             std::vector<RobotRequest>* requests) {
  const double wait = config.human_step_confirm_s;
  if (wait <= 0) return;
  if (!confirm_id().empty() && t - step_since >= wait) on_confirm(confirm_id(), out, requests, t);
  if (robot_failed_part >= 0 && t - robot_failed_since >= wait) retry_robot(out, requests, t);
}

}  // namespace hybridcell::cell
