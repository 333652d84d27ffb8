#include "hybridcell/world/worker_mind.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace hybridcell::world {
namespace {

using humans::Action;
using humans::ActionKind;

constexpr double kPickS = 1.6, kPlaceS = 1.4, kCorrectS = 2.0, kReachInS = 2.5;
constexpr double kScenario3YawRad = M_PI / 2;  // "rotated 90 deg about vertical"
constexpr double kScenario3OffsetM = 0.03;     // "and 3 cm off" (away from the robot)

Action hand(ActionKind kind, const Eigen::Vector3d& target, double duration_s) {
  Action a;
  a.kind = kind;
  a.target = target;
  a.duration_s = duration_s;
  return a;
}

Eigen::Matrix3d yaw(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}

}  // namespace

bool parse_scenarios(const std::string& text, ScenarioSet* out) {
  ScenarioSet s;
  if (text == "all") s = {true, true, true, true};
  else if (text == "1") s.wrong_part = true;
  else if (text == "2") s.early_part = true;
  else if (text == "3") s.wrong_pose = true;
  else if (text == "4") s.reach_in = true;
  else if (text != "none") return false;
  *out = s;
  return true;
}

WorkerMind::WorkerMind(const WorldConfig& world, MindConfig config, ScenarioSet scenarios, PartsWorld* parts,
                       ReactiveWorker* body, Log log, Confirm confirm)
    : world_(world), config_(std::move(config)), scenarios_(scenarios), parts_(parts), body_(body), log_(std::move(log)),
      confirm_(std::move(confirm)) {
  if (!confirm_) confirm_ = [](const std::string&) {};
  scenario3_done_ = !scenarios.wrong_pose;
}

bool WorkerMind::busy(double now_s) const { return now_s < body_->busy_until() || !effects_.empty(); }

humans::Action WorkerMind::walk_to(const Eigen::Vector2d& p) const {
  Action a;
  a.kind = ActionKind::kWalk;
  a.target = Eigen::Vector3d(p.x(), p.y(), 0);
  a.duration_s = 0;
  return a;
}

Eigen::Vector3d WorkerMind::hand_target(const std::string& name) const {
  const std::optional<PartState> p = parts_->find(name);
  if (!p) return world_.cp1.surface_m;
  return parts_->centre_of(*p) + Eigen::Vector3d(0, 0, 0.03);
}

std::string WorkerMind::part_named_in(const std::string& text) const {
  // The longest name wins ("SECOND COMPRESSOR" over a shorter name inside it).
  const std::string t = upper(text);
  std::string best;
  for (const std::string& n : parts_->names()) {
    if (n.size() > best.size() && t.find(upper(n)) != std::string::npos) best = n;
  }
  return best;
}

void WorkerMind::schedule(double now_s, const std::vector<Action>& actions, const std::vector<int>& effect_index,
                          std::vector<Effect> effects, const std::string& task) {
  const std::vector<ScheduledAction> timed = body_->append(actions, now_s);
  for (std::size_t i = 0; i < effects.size() && i < effect_index.size(); ++i) {
    const ScheduledAction& a = timed[static_cast<std::size_t>(effect_index[i])];
    effects[i].at_s = 0.5 * (a.start_s + a.end_s);
    effects_.push_back(std::move(effects[i]));
  }
  std::stable_sort(effects_.begin(), effects_.end(), [](const Effect& a, const Effect& b) { return a.at_s < b.at_s; });
  log_("task " + task + " until=" + std::to_string(timed.empty() ? now_s : timed.back().end_s));
}

void WorkerMind::tick(double now_s, const std::optional<DisplayView>& view) {
  while (!effects_.empty() && effects_.front().at_s <= now_s) {
    const Effect e = effects_.front();
    effects_.erase(effects_.begin());
    e.run();
  }
  if (!view) return;
  track_robot(now_s, *view);
  sync_assembled(*view);
  // What a person reacts to: the instruction, the corrections and the alerts (not the live
  // safety and top-view numbers, which change every state).
  std::string key = view->text + "|" + view->part_name + "|" + view->pose_correction + "|" + view->confirm_id;
  for (const std::string& l : view->pose_corrections) key += "|" + l;
  for (const ViewAlert& a : view->alerts) key += "|" + a.id;
  if (key != seen_key_) {
    seen_key_ = key;
    seen_since_s_ = now_s;
  }
  // A person reads the screen before acting on what changed.
  if (busy(now_s) || now_s - seen_since_s_ < config_.reaction_s) return;
  decide(now_s, *view);
}

void WorkerMind::track_robot(double now_s, const DisplayView& view) {
  bool moved = false;
  if (!last_links_.empty() && last_links_.size() == view.robot_links_flat.size()) {
    for (std::size_t i = 0; i < last_links_.size(); ++i) moved = moved || std::abs(last_links_[i] - view.robot_links_flat[i]) > 0.003;
  }
  last_links_ = view.robot_links_flat;
  if (moved) robot_moving_until_ = now_s + config_.robot_moving_hold_s;
  // The robot's grasp as the world sees it: the tool (last top-view vertex) comes over the part
  // waiting at control point 2 and then carries it away.
  if (view.robot_links_flat.size() < 2) return;
  const Eigen::Vector2d tool(view.robot_links_flat[view.robot_links_flat.size() - 2], view.robot_links_flat.back());
  for (const PartState& p : parts_->snapshot()) {
    if (p.where != Where::kCp2) continue;
    const double d = (tool - parts_->centre_of(p).head<2>()).norm();
    if (d < config_.grasp_radius_m) {
      tool_over_ = p.name;
    } else if (tool_over_ == p.name && d > 2 * config_.grasp_radius_m && robot_moving(now_s)) {
      std::string error;
      if (!parts_->robot_take(p.name, &error)) log_("robot_take_failed reason=\"" + error + "\"");
      tool_over_.clear();
    }
  }
}

void WorkerMind::sync_assembled(const DisplayView& view) {
  std::string error;
  for (const std::string& name : view.assembled) {
    const std::optional<PartState> p = parts_->find(name);
    if (!p) {
      if (warned_.insert("unknown:" + name).second) log_("display_inconsistent reason=\"assembled part " + name + " does not exist\"");
      continue;
    }
    if (p->where == Where::kCp2 || p->where == Where::kGripper) {
      if (!parts_->robot_assemble(name, &error)) log_("robot_assemble_failed " + error);
      if (name == "FRONT SHAFT") scenario3_done_ = true;
    } else if (p->where != Where::kFixture && warned_.insert("where:" + name).second) {
      // The world never moves a part the display merely claims: it stays where it is.
      log_("display_inconsistent reason=\"" + name + " shown as assembled but it is in the " + to_string(p->where) + "\"");
    }
  }
}

bool WorkerMind::decide(double now_s, const DisplayView& view) {
  const std::optional<std::string> held = parts_->held();
  // 1. An alarm that tells the worker to return a part.
  for (const ViewAlert& a : view.alerts) {
    std::string lower = a.text;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (lower.find("return") == std::string::npos) continue;
    const std::string part = part_named_in(a.text);
    const std::optional<PartState> p = part.empty() ? std::nullopt : parts_->find(part);
    if (!p || (p->where != Where::kHand && p->where != Where::kCp2)) continue;
    if (!handled_.insert("return:" + a.id + ":" + part + ":" + std::to_string(view.sequence)).second) continue;
    give_back(now_s, part);
    return true;
  }
  // 2. A pose correction for the part at control point 2.
  const std::string correction = correction_text(view);
  if (!correction.empty()) {
    std::string part = !view.part_name.empty() ? view.part_name : part_named_in(correction);
    if (part.empty()) {
      for (const PartState& p : parts_->snapshot()) {
        if (p.where == Where::kCp2) part = p.name;
      }
    }
    const std::optional<PartState> p = part.empty() ? std::nullopt : parts_->find(part);
    if (p && p->where == Where::kCp2 &&
        (correction != last_correction_ || now_s - last_correction_s_ > config_.correction_retry_s)) {
      correct(now_s, part, view);
      return true;
    }
  }
  // 3. The scripted reach into the robot's path, while the robot moves.
  if (scenarios_.reach_in && scenario3_done_ && !held && robot_moving(now_s)) {
    scenarios_.reach_in = false;
    reach_in(now_s);
    return true;
  }
  // 4. The instruction.
  const std::string part = !view.part_name.empty() ? view.part_name : part_named_in(view.text);
  switch (view.kind) {
    case StepKind::kPick: {
      if (held || part.empty()) return false;
      std::string take = part;
      const auto in_bin = [&](const std::string& n) {
        const std::optional<PartState> p = parts_->find(n);
        return p && p->where == Where::kBin;
      };
      if (scenarios_.wrong_part && part == "EXHAUST TURBINE") {
        for (const std::string& n : parts_->names()) {
          if (n.find("COMPRESSOR") != std::string::npos && in_bin(n)) take = n;
        }
        if (take != part) {
          scenarios_.wrong_part = false;
          log_("scenario 1: takes " + take + " instead of " + part);
        }
      } else if (scenarios_.early_part && part == "FRONT SHAFT" && in_bin("FIRST COMPRESSOR")) {
        take = "FIRST COMPRESSOR";
        scenarios_.early_part = false;
        log_("scenario 2: brings FIRST COMPRESSOR before FRONT SHAFT");
      }
      if (!in_bin(take)) return false;
      fetch(now_s, take);
      return true;
    }
    case StepKind::kReturn: {
      if (!held) return false;
      give_back(now_s, *held);
      return true;
    }
    case StepKind::kPlace: {
      if (part.empty()) return false;
      const std::optional<PartState> p = parts_->find(part);
      if (!p) return false;
      if (held && *held == part) {
        const bool fixture = view.destination == "fixture" || (view.destination.empty() && part == config_.base_part);
        deliver(now_s, part, view, fixture);
        return true;
      }
      if (p->where == Where::kFixture && !view.confirm_id.empty()) {  // placed: confirm on the screen
        confirm_once(now_s, view.confirm_id);
        return false;
      }
      if (!held && p->where == Where::kBin) {  // the pick step went by unseen: fetch first
        fetch(now_s, part);
        return true;
      }
      return false;
    }
    case StepKind::kFinish: {
      if (held) return false;
      if (!handled_.insert("finish:" + std::to_string(view.step) + ":" + view.text).second) {
        if (!view.confirm_id.empty()) confirm_once(now_s, view.confirm_id);
        return false;
      }
      finish(now_s, view.text, view.confirm_id);
      return true;
    }
    default:
      return false;
  }
}

Eigen::Vector2d WorkerMind::behind_bin(const Eigen::Vector3d& target) const {
  // The worker works the bin from its far side, as seen from the CP1 sensors, so the body does not
  // stand between a sensor and the parts.
  Eigen::Vector2d away = (target - world_.cp1.sensors_centre()).head<2>();
  away = away.norm() > 1e-6 ? away.normalized() : Eigen::Vector2d(0, 1);
  return target.head<2>() + config_.bin_far_side_m * away;
}

Eigen::Vector2d WorkerMind::bin_detour(const Eigen::Vector3d& target) const {
  // Round the bin's +x end, outside the CP1 sensor's view, on the way to and from its far side.
  return {world_.cp1.region_max_m.x() + config_.bin_detour_m, behind_bin(target).y()};
}

void WorkerMind::fetch(double now_s, const std::string& part) {
  const Eigen::Vector3d at = hand_target(part);
  // After the pick the worker steps back out of the bin sensor's view and waits for the screen.
  const Eigen::Vector2d bin = world_.cp1.surface_m.head<2>();
  const Eigen::Vector2d wait = bin + config_.bin_wait_fraction * (config_.standby_m - bin);
  std::vector<Effect> effects;
  effects.push_back({0, [this, part] {
                       std::string error;
                       if (!parts_->take(part, &error)) log_("take_failed part=\"" + part + "\" reason=\"" + error + "\"");
                     }, "take"});
  schedule(now_s,
           {walk_to(bin_detour(at)), walk_to(behind_bin(at)), walk_to(at.head<2>()), hand(ActionKind::kPick, at, kPickS),
            walk_to(behind_bin(at)), walk_to(bin_detour(at)), walk_to(wait)},
           {3}, std::move(effects), "fetch part=\"" + part + "\"");
}

void WorkerMind::deliver(double now_s, const std::string& part, const DisplayView& view, bool to_fixture) {
  std::vector<Effect> effects;
  Eigen::Vector3d at;
  if (to_fixture) {
    at = world_.fixture_m + Eigen::Vector3d(0, 0, 0.1);
    const std::optional<parts::Similarity> shown = view.place_pose;
    const std::string confirm = view.confirm_id;
    effects.push_back({0, [this, part, shown, confirm] {
                         std::string error;
                         if (!parts_->put_on_fixture(part, shown ? &*shown : nullptr, &error)) {
                           log_("place_failed part=\"" + part + "\" reason=\"" + error + "\"");
                         } else if (!confirm.empty()) {
                           confirm_(confirm);
                         }
                       }, "place"});
  } else {
    parts::Similarity pose = *parts_->cp2_default_pose(part);
    if (view.place_pose) pose = *view.place_pose;
    if (scenarios_.wrong_pose && part == "FRONT SHAFT") {
      // Scenario 3: turned about the vertical through the part and pushed away from the robot.
      const std::optional<PartState> p = parts_->find(part);
      const Eigen::Vector3d c = pose.apply(parts::bounding_box(p->mesh->vertices).center());
      Eigen::Vector3d toward = world_.robot_base_m - world_.cp2.surface_m;
      toward.z() = 0;
      parts::Similarity off;
      off.rotation = yaw(kScenario3YawRad);
      off.translation = c - off.rotation * c - kScenario3OffsetM * toward.normalized();
      pose = off.compose(pose);
      scenarios_.wrong_pose = false;
      log_("scenario 3: places FRONT SHAFT turned 90 deg about the vertical and 3 cm away from the robot");
    }
    at = pose.translation + Eigen::Vector3d(0, 0, 0.1);
    effects.push_back({0, [this, part, pose] {
                         std::string error;
                         if (!parts_->put_at_cp2(part, pose, &error)) log_("place_failed part=\"" + part + "\" reason=\"" + error + "\"");
                       }, "place"});
  }
  schedule(now_s, {walk_to(at.head<2>()), hand(ActionKind::kPlace, at, kPlaceS), walk_to(config_.standby_m)}, {1},
           std::move(effects), std::string("deliver part=\"") + part + "\" to=" + (to_fixture ? "fixture" : "cp2"));
}

void WorkerMind::give_back(double now_s, const std::string& part) {
  const std::optional<PartState> p = parts_->find(part);
  const Eigen::Vector3d slot = p->bin_pose.apply(parts::bounding_box(p->mesh->vertices).center()) + Eigen::Vector3d(0, 0, 0.03);
  std::vector<Action> actions;
  std::vector<int> index;
  std::vector<Effect> effects;
  if (p->where == Where::kCp2) {
    const Eigen::Vector3d at = hand_target(part);
    actions = {walk_to(at.head<2>()), hand(ActionKind::kPick, at, kPickS)};
    index.push_back(1);
    effects.push_back({0, [this, part] {
                         std::string error;
                         if (!parts_->take(part, &error)) log_("take_failed part=\"" + part + "\" reason=\"" + error + "\"");
                       }, "take"});
  }
  actions.push_back(walk_to(bin_detour(slot)));
  actions.push_back(walk_to(behind_bin(slot)));
  actions.push_back(walk_to(slot.head<2>()));
  actions.push_back(hand(ActionKind::kPlace, slot, kPlaceS));
  index.push_back(static_cast<int>(actions.size()) - 1);
  actions.push_back(walk_to(behind_bin(slot)));
  actions.push_back(walk_to(bin_detour(slot)));
  effects.push_back({0, [this, part] {
                       std::string error;
                       if (!parts_->return_to_bin(part, &error)) log_("return_failed part=\"" + part + "\" reason=\"" + error + "\"");
                     }, "return"});
  actions.push_back(walk_to(config_.standby_m));
  schedule(now_s, actions, index, std::move(effects), "return part=\"" + part + "\"");
}

void WorkerMind::correct(double now_s, const std::string& part, const DisplayView& view) {
  last_correction_s_ = now_s;
  Eigen::Vector3d toward = world_.robot_base_m - world_.cp2.surface_m;
  toward.z() = 0;
  Correction c;
  const std::string text = correction_text(view);
  last_correction_ = text;
  if (!parse_corrections(text, toward.normalized(), &c)) {
    log_("correction_not_understood text=\"" + text.substr(0, 160) + "\"");
    return;
  }
  const std::optional<PartState> p = parts_->find(part);
  Eigen::Matrix3d rotation = yaw(c.yaw_rad);
  if (c.flip) rotation = Eigen::AngleAxisd(M_PI, toward.normalized().cross(Eigen::Vector3d::UnitZ())).toRotationMatrix() * rotation;
  if (c.tilt_deg > 0 && view.place_pose) rotation = view.place_pose->rotation * p->pose.rotation.transpose();
  const Eigen::Vector3d shift = c.shift_m;
  std::string said;
  for (const std::string& s : c.understood) said += (said.empty() ? "" : "; ") + s;
  const Eigen::Vector3d at = hand_target(part);
  std::vector<Effect> effects;
  effects.push_back({0, [this, part, rotation, shift] {
                       std::string error;
                       if (!parts_->adjust_at_cp2(part, rotation, shift, &error)) log_("correct_failed part=\"" + part + "\" reason=\"" + error + "\"");
                     }, "correct"});
  if (part == "FRONT SHAFT") scenario3_done_ = true;
  schedule(now_s, {walk_to(at.head<2>()), hand(ActionKind::kPlace, at, kCorrectS), walk_to(config_.standby_m)}, {1},
           std::move(effects), "correct part=\"" + part + "\" as=\"" + said + "\"");
}

void WorkerMind::finish(double now_s, const std::string& text, const std::string& confirm_id) {
  const Eigen::Vector3d at = world_.fixture_m + Eigen::Vector3d(0, 0, 0.3);
  std::vector<Effect> effects;
  // Done with the hands: the worker taps "Done" on the screen as the reach ends.
  if (!confirm_id.empty()) effects.push_back({0, [this, confirm_id] { confirm_(confirm_id); }, "confirm"});
  schedule(now_s, {walk_to(at.head<2>()), hand(ActionKind::kReach, at, config_.finish_hold_s), walk_to(config_.standby_m)},
           {1}, std::move(effects), "finish step=\"" + text.substr(0, 80) + "\"");
}

void WorkerMind::confirm_once(double now_s, const std::string& id) {
  auto it = confirmed_.find(id);
  if (it != confirmed_.end() && now_s - it->second < config_.confirm_retry_s) return;
  confirmed_[id] = now_s;
  confirm_(id);
}

std::string WorkerMind::correction_text(const DisplayView& view) const {
  if (!view.pose_corrections.empty()) {
    std::string out;
    for (const std::string& l : view.pose_corrections) out += (out.empty() ? "" : "\n") + l;
    return out;
  }
  if (!view.pose_correction.empty()) return view.pose_correction;
  if (view.kind == StepKind::kCorrect) {
    const std::size_t colon = view.text.find(':');
    return colon == std::string::npos ? view.text : view.text.substr(colon + 1);
  }
  return "";
}

void WorkerMind::reach_in(double now_s) {
  // Into the space between control point 2 and the fixture, where the robot carries parts.
  const Eigen::Vector3d at(0.5 * (world_.cp2.surface_m.x() + world_.fixture_m.x()),
                           0.5 * (world_.cp2.surface_m.y() + world_.fixture_m.y()), world_.fixture_m.z() + 0.25);
  log_("scenario 4: reaches into the robot's path");
  schedule(now_s, {walk_to(at.head<2>()), hand(ActionKind::kReach, at, kReachInS), walk_to(config_.standby_m)}, {}, {},
           "reach_in");
}

}  // namespace hybridcell::world
