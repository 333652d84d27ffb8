#include "hybridcell/world/display_view.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <regex>

#include <nlohmann/json.hpp>

namespace hybridcell::world {
namespace {

using nlohmann::json;

std::string str(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
}

bool pose_from(const json& j, parts::Similarity* out) {
  if (!j.is_object() || !j.contains("position_m") || !j.contains("quaternion_wxyz")) return false;
  const json& p = j["position_m"];
  const json& q = j["quaternion_wxyz"];
  if (!p.is_array() || p.size() != 3 || !q.is_array() || q.size() != 4) return false;
  for (const auto& v : p) if (!v.is_number()) return false;
  for (const auto& v : q) if (!v.is_number()) return false;
  Eigen::Quaterniond quat(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>());
  if (!(quat.norm() > 0.5 && quat.norm() < 1.5)) return false;
  out->rotation = quat.normalized().toRotationMatrix();
  out->translation = Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  // An absurd pose (outside any cell) is not acted on.
  return out->translation.allFinite() && out->translation.norm() < 50;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

StepKind kind_from_text(const std::string& text) {
  const std::string t = lower(text);
  if (t.empty()) return StepKind::kNone;
  if (t.rfind("pick", 0) == 0 || t.rfind("fetch", 0) == 0) return StepKind::kPick;
  if (t.rfind("place", 0) == 0 || t.rfind("put", 0) == 0) return StepKind::kPlace;
  if (t.rfind("robot", 0) == 0 || t.rfind("wait", 0) == 0 || t.rfind("assembly complete", 0) == 0) return StepKind::kWait;
  if (t.rfind("return", 0) == 0) return StepKind::kReturn;
  if (t.rfind("correct", 0) == 0) return StepKind::kCorrect;
  return StepKind::kFinish;
}

StepKind kind_from_field(const std::string& k, std::string* destination) {
  destination->clear();
  if (k == "pick") return StepKind::kPick;
  if (k == "place_intake") {
    *destination = "cp2";
    return StepKind::kPlace;
  }
  if (k == "place_fixture") {
    *destination = "fixture";
    return StepKind::kPlace;
  }
  if (k == "return") return StepKind::kReturn;
  if (k == "correct") return StepKind::kCorrect;
  if (k == "finish") return StepKind::kFinish;
  if (k == "wait" || k == "done") return StepKind::kWait;
  return k.empty() ? StepKind::kNone : StepKind::kOther;
}

bool parse_display_view(const std::string& text, DisplayView* out, std::string* error) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    *error = std::string("not JSON: ") + e.what();
    return false;
  }
  if (!j.is_object()) {
    *error = "not a JSON object";
    return false;
  }
  if (str(j, "type") != "state") {
    *error = "not a state message (type \"" + str(j, "type") + "\")";
    return false;
  }
  if (str(j, "schema") != "hybridcell-display/1") {
    *error = "unknown schema \"" + str(j, "schema") + "\"";
    return false;
  }
  try {
    DisplayView v;
    v.sequence = j.value("sequence", std::uint64_t{0});
    const json& ins = j.contains("instruction") ? j["instruction"] : json::object();
    if (!ins.is_object()) throw std::runtime_error("instruction is not an object");
    v.step = ins.value("step", 0);
    v.text = str(ins, "text");
    v.part_name = str(ins, "part_name");
    v.kind = kind_from_field(str(ins, "kind"), &v.destination);
    if (v.kind == StepKind::kNone) v.kind = kind_from_text(v.text);
    parts::Similarity place;
    if (ins.contains("place") && pose_from(ins["place"], &place)) v.place_pose = place;
    v.confirm_id = str(ins, "confirm_id");
    v.pose_correction = str(j, "pose_correction");
    if (j.contains("pose_corrections") && j["pose_corrections"].is_array()) {
      for (const json& l : j["pose_corrections"]) {
        if (l.is_string()) v.pose_corrections.push_back(l.get<std::string>());
      }
    }
    if (j.contains("alerts") && j["alerts"].is_array()) {
      for (const json& a : j["alerts"]) v.alerts.push_back({str(a, "severity"), str(a, "id"), str(a, "text")});
    }
    if (j.contains("assembled") && j["assembled"].is_array()) {
      for (const json& a : j["assembled"]) {
        if (!str(a, "name").empty()) v.assembled.push_back(str(a, "name"));
      }
    }
    if (j.contains("safety") && j["safety"].is_object()) v.safety_mode = str(j["safety"], "mode");
    if (j.contains("top_view") && j["top_view"].is_object() && j["top_view"].contains("robot_links") &&
        j["top_view"]["robot_links"].is_array()) {
      for (const json& link : j["top_view"]["robot_links"]) {
        if (!link.is_array()) continue;
        for (const json& pt : link) {
          if (pt.is_array() && pt.size() == 2 && pt[0].is_number() && pt[1].is_number()) {
            v.robot_links_flat.push_back(pt[0].get<double>());
            v.robot_links_flat.push_back(pt[1].get<double>());
          }
        }
      }
    }
    *out = std::move(v);
    return true;
  } catch (const std::exception& e) {
    *error = std::string("unexpected field type: ") + e.what();
    return false;
  }
}

bool parse_corrections(const std::string& text, const Eigen::Vector3d& toward_robot, Correction* out) {
  Correction c;
  const std::string t = lower(text);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d toward = (toward_robot - toward_robot.dot(up) * up).normalized();
  const Eigen::Vector3d left = up.cross(toward);
  static const std::regex rotate(R"(rotate\D{0,40}?(\d+(?:\.\d+)?)\s*(?:degrees|deg))");
  static const std::regex move(R"(move\D{0,40}?(\d+(?:\.\d+)?)\s*(cm|mm)\s+(toward the robot|towards the robot|away from the robot|to the left|to the right))");
  static const std::regex tilt(R"(tilt\D{0,40}?(\d+(?:\.\d+)?)\s*(?:degrees|deg))");
  for (std::sregex_iterator it(t.begin(), t.end(), rotate), end; it != end; ++it) {
    const double deg = std::stod((*it)[1].str());
    // The sense is stated after the angle, before the next phrase.
    const std::size_t from = static_cast<std::size_t>(it->position() + it->length());
    std::size_t to = t.size();
    for (const char* next : {"rotate", "move", "tilt", "turn"}) to = std::min(to, t.find(next, from));
    const std::string rest = t.substr(from, to - from);
    const bool cw = rest.find("clockwise") != std::string::npos && rest.find("counter-clockwise") == std::string::npos &&
                    rest.find("counterclockwise") == std::string::npos && rest.find("anticlockwise") == std::string::npos;
    c.yaw_rad += (cw ? -1.0 : 1.0) * deg * M_PI / 180.0;
    c.understood.push_back(it->str() + (cw ? " clockwise" : " counter-clockwise"));
  }
  for (std::sregex_iterator it(t.begin(), t.end(), move), end; it != end; ++it) {
    const double d = std::stod((*it)[1].str()) * ((*it)[2].str() == "mm" ? 0.001 : 0.01);
    const std::string dir = (*it)[3].str();
    if (dir == "away from the robot") c.shift_m -= d * toward;
    else if (dir == "to the left") c.shift_m += d * left;
    else if (dir == "to the right") c.shift_m -= d * left;
    else c.shift_m += d * toward;
    c.understood.push_back(it->str());
  }
  if (t.find("upside down") != std::string::npos) {
    c.flip = true;
    c.understood.push_back("turn the part upside down");
  }
  std::smatch m;
  if (std::regex_search(t, m, tilt)) {
    c.tilt_deg = std::stod(m[1].str());
    c.understood.push_back(m.str());
  }
  if (c.understood.empty()) return false;
  *out = std::move(c);
  return true;
}

}  // namespace hybridcell::world
