#include "hybridcell/verify/kuka_trace.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include "text_fields.hpp"

namespace hybridcell::verify {
namespace {

using safety::StopState;

constexpr std::pair<const char*, StopState> kStops[] = {
    {"none", StopState::kNone},
    {"stop2_ramping", StopState::kStop2Ramping},
    {"stop2_holding", StopState::kStop2Holding},
    {"stop1_braking", StopState::kStop1Braking},
    {"stop1_off", StopState::kStop1Off},
    {"stop0", StopState::kStop0},
};

// A comma list of 1..kMaxRobotJoints finite numbers.
bool parse_joint_list(std::string_view s, safety::JointVector* out, std::size_t* count) {
  *count = 0;
  while (true) {
    if (*count == safety::kMaxRobotJoints) return false;
    const std::size_t comma = s.find(',');
    double v = 0;
    if (!parse_double(s.substr(0, comma), &v) || !std::isfinite(v)) return false;
    (*out)[(*count)++] = v;
    if (comma == std::string_view::npos) return true;
    s.remove_prefix(comma + 1);
  }
}

}  // namespace

bool controller_stopping(const KukaSample& s) { return s.stop != StopState::kNone; }

bool at_rest(const KukaSample& s, double rest_speed_rad_s) {
  for (std::size_t j = 0; j < s.joint_count; ++j) {
    if (std::fabs(s.qd[j]) > rest_speed_rad_s) return false;
  }
  return true;
}

bool parse_kuka_line(std::string_view line, KukaSample* out, std::string* error) {
  Fields f;
  if (!split_fields(line, "kuka", {"t", "requested", "stop", "drives", "q", "qd"}, &f, error)) {
    return false;
  }
  if (!parse_double(f.value("t"), &out->t_s) || !std::isfinite(out->t_s) || out->t_s < 0) {
    *error = "t is not a non-negative number";
    return false;
  }
  const std::string_view req = f.value("requested");
  if (req != "0" && req != "1" && req != "2") {
    *error = "requested is not 0, 1 or 2: '" + std::string(req) + "'";
    return false;
  }
  out->requested = req[0] - '0';
  bool known = false;
  for (const auto& [name, state] : kStops) {
    if (f.value("stop") == name) {
      out->stop = state;
      known = true;
    }
  }
  if (!known) {
    *error = "unknown stop state '" + std::string(f.value("stop")) + "'";
    return false;
  }
  const std::string_view drives = f.value("drives");
  if (drives != "on" && drives != "off") {
    *error = "drives is not on or off";
    return false;
  }
  out->drives_on = drives == "on";
  std::size_t nq = 0, nqd = 0;
  if (!parse_joint_list(f.value("q"), &out->q, &nq) ||
      !parse_joint_list(f.value("qd"), &out->qd, &nqd)) {
    *error = "q or qd is not a list of 1..7 finite numbers";
    return false;
  }
  if (nq != nqd) {
    *error = "q has " + std::to_string(nq) + " joints, qd " + std::to_string(nqd);
    return false;
  }
  out->joint_count = nq;
  return true;
}

bool parse_kuka_trace(std::string_view text, KukaTrace* out, std::string* error) {
  out->samples.clear();
  error->clear();
  std::size_t line_no = 0;
  std::string why;
  for_each_line(text, [&](std::string_view line) {
    ++line_no;
    if (!error->empty() || line.empty() || line.front() == '#') return;
    KukaSample s;
    if (!parse_kuka_line(line, &s, &why)) {
      *error = "line " + std::to_string(line_no) + ": " + why;
    } else if (!out->samples.empty() && !(s.t_s > out->samples.back().t_s)) {
      *error = "line " + std::to_string(line_no) + ": time does not increase";
    } else if (!out->samples.empty() && s.joint_count != out->samples.back().joint_count) {
      *error = "line " + std::to_string(line_no) + ": joint count changes";
    } else {
      out->samples.push_back(s);
    }
  });
  if (!error->empty()) return false;
  if (out->samples.empty()) {
    *error = "no kuka samples";
    return false;
  }
  return true;
}

bool load_kuka_trace(const std::string& path, KukaTrace* out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  if (!parse_kuka_trace(ss.str(), out, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

}  // namespace hybridcell::verify
