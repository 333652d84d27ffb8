#include "hybridcell/cell/event_log.hpp"

#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace hybridcell::cell {
namespace {

using nlohmann::json;

const InputKind kKinds[] = {InputKind::kStart,       InputKind::kCp1Taken,  InputKind::kCp1Restored,
                            InputKind::kCp2Placed,   InputKind::kRobotPicked, InputKind::kRobotDone,
                            InputKind::kRobotFailed, InputKind::kSafety,    InputKind::kHumans,
                            InputKind::kConfirm,     InputKind::kTick};

display::SafetyMode mode_from(const std::string& s) {
  if (s == "RUN") return display::SafetyMode::kRun;
  if (s == "SLOW") return display::SafetyMode::kSlow;
  if (s == "STOP") return display::SafetyMode::kStop;
  if (s == "FAULT") return display::SafetyMode::kFault;
  throw std::invalid_argument("input.mode: unknown safety mode \"" + s + "\"");
}

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

}  // namespace

std::string input_to_json(const CellInput& in) {
  json j = {{"kind", to_string(in.kind)}, {"t", in.t_s}};
  if (!in.part.empty()) j["part"] = in.part;
  if (!in.detail.empty()) j["detail"] = in.detail;
  switch (in.kind) {
    case InputKind::kCp2Placed:
      j["pose_ok"] = in.pose_ok;
      j["corrections"] = in.corrections;
      j["measured"] = {{"p", in.measured.position_m}, {"q", in.measured.quaternion_wxyz}};
      break;
    case InputKind::kSafety: j["mode"] = display::to_string(in.mode); break;
    case InputKind::kHumans:
      j["humans"] = in.humans;
      j["in_robot_zone"] = in.human_in_robot_zone;
      break;
    case InputKind::kConfirm: j["confirm_id"] = in.confirm_id; break;
    default: break;
  }
  return dump(j);
}

CellInput input_from_json(const std::string& text) {
  CellInput in;
  try {
    const json j = json::parse(text);
    const std::string kind = j.at("kind").get<std::string>();
    bool found = false;
    for (InputKind k : kKinds) {
      if (kind == to_string(k)) {
        in.kind = k;
        found = true;
      }
    }
    if (!found) throw std::invalid_argument("input.kind: unknown \"" + kind + "\"");
    in.t_s = j.at("t").get<double>();
    in.part = j.value("part", "");
    in.detail = j.value("detail", "");
    if (in.kind == InputKind::kCp2Placed) {
      in.pose_ok = j.at("pose_ok").get<bool>();
      in.corrections = j.at("corrections").get<std::vector<std::string>>();
      in.measured.position_m = j.at("measured").at("p").get<std::array<double, 3>>();
      in.measured.quaternion_wxyz = j.at("measured").at("q").get<std::array<double, 4>>();
    }
    if (in.kind == InputKind::kSafety) in.mode = mode_from(j.at("mode").get<std::string>());
    if (in.kind == InputKind::kHumans) {
      // Whole number checked first: get<int>() of a float beyond int's range is undefined
      // behaviour (fuzz/regressions/event_log/huge_float_humans.jsonl).
      const json& h = j.at("humans");
      if (!h.is_number_integer() || h.get<std::int64_t>() < 0 || h.get<std::int64_t>() > 1000) {
        throw std::invalid_argument("input.humans: not a count of people (whole number 0..1000)");
      }
      in.humans = static_cast<int>(h.get<std::int64_t>());
      in.human_in_robot_zone = j.at("in_robot_zone").get<bool>();
    }
    if (in.kind == InputKind::kConfirm) in.confirm_id = j.at("confirm_id").get<std::string>();
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("input: ") + e.what());
  }
  return in;
}

std::string decision_to_json(const Decision& d) {
  return dump({{"type", "decision"}, {"t", d.t_s}, {"kind", d.kind}, {"part", d.part}, {"text", d.text}});
}

EventLog::~EventLog() {
  if (file_ != nullptr) std::fclose(file_);
}

bool EventLog::open(const std::string& path, std::string* error) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) {
    *error = "cannot write the event log " + path;
    return false;
  }
  return true;
}

void EventLog::line(const std::string& text) {
  if (sink_) sink_(text);
  if (file_ == nullptr) return;
  if (std::fputs(text.c_str(), file_) < 0 || std::fputc('\n', file_) == EOF || std::fflush(file_) != 0) failed_ = true;
}

void EventLog::header(const CellPlan& plan, const FlowConfig& flow, const std::string& config_file) {
  line(dump({{"type", "header"},
             {"format", "hybridcell-cell-log/1"},
             {"config", config_file},
             {"flow", {{"human_step_confirm_s", flow.human_step_confirm_s}}},
             {"plan", json::parse(plan_to_json(plan))}}));
}

void EventLog::input(const CellInput& in) {
  line(dump({{"type", "input"}, {"t", in.t_s}, {"input", json::parse(input_to_json(in))}}));
}

void EventLog::decisions(const std::vector<Decision>& ds) {
  for (const Decision& d : ds) line(decision_to_json(d));
}

ReplayResult replay_log(const std::string& path) {
  ReplayResult r;
  std::ifstream in(path);
  if (!in) {
    r.error = "cannot open the event log " + path;
    return r;
  }
  std::string text;
  std::size_t line_no = 0;
  std::unique_ptr<CellFlow> flow;
  std::vector<Decision> pending;  // replayed decisions not yet matched with logged ones
  const auto same = [](const Decision& a, const json& b) {
    return a.kind == b.value("kind", "") && a.part == b.value("part", "") && a.text == b.value("text", "");
  };
  try {
    while (std::getline(in, text)) {
      ++line_no;
      if (text.empty()) continue;
      const json j = json::parse(text);
      const std::string type = j.at("type").get<std::string>();
      // The first record, not line 1: blank lines before it used to let an input reach a
      // flow that did not exist yet (fuzz/regressions/event_log/input_before_header.jsonl).
      if (!flow) {
        if (type != "header" || j.value("format", "") != "hybridcell-cell-log/1") {
          r.error = path + ": line " + std::to_string(line_no) + ": the first record is not a hybridcell-cell-log/1 header";
          return r;
        }
        FlowConfig fc;
        fc.human_step_confirm_s = j.at("flow").at("human_step_confirm_s").get<double>();
        flow = std::make_unique<CellFlow>(plan_from_json(j.at("plan").dump()), fc);
        continue;
      }
      if (type == "input") {
        if (!pending.empty()) {
          r.first_difference = "line " + std::to_string(line_no) + ": replay decided " + decision_to_json(pending.front()) +
                               " which the log does not have";
          return r;
        }
        pending = flow->step(input_from_json(j.at("input").dump()));
        ++r.inputs;
      } else if (type == "decision") {
        ++r.decisions;
        if (pending.empty()) {
          r.first_difference = "line " + std::to_string(line_no) + ": logged " + text + ", replay decided nothing";
          return r;
        }
        if (!same(pending.front(), j)) {
          r.first_difference = "line " + std::to_string(line_no) + ": logged " + text + ", replayed " +
                               decision_to_json(pending.front());
          return r;
        }
        pending.erase(pending.begin());
      } else {
        r.error = path + ": line " + std::to_string(line_no) + ": unknown record type \"" + type + "\"";
        return r;
      }
    }
  } catch (const std::exception& e) {
    r.error = path + ": line " + std::to_string(line_no) + ": " + e.what();
    return r;
  }
  if (!flow) {
    r.error = path + ": empty log";
    return r;
  }
  if (!pending.empty()) {
    r.first_difference = "end of log: replay decided " + decision_to_json(pending.front()) + " which the log does not have";
    return r;
  }
  r.same = true;
  return r;
}

}  // namespace hybridcell::cell
