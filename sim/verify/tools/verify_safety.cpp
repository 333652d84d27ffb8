// verify_safety: the ground-truth safety checks after a run (safety_checks.hpp).
//
//   verify_safety --truth FILE --kuka FILE --robot FILE --base "x y z roll pitch yaw"
//                 [--reaction-s S] [--json]
//
// --base: the robot base in the cell, m and deg (as safety_mcu.conf's robot_base.*).
// --reaction-s: what the judge grants the chain from a true body to the controller's stop input
// (default 0.100 s; larger is stricter). --safety-config and --separation-config FILE are
// accepted and ignored: the judge reads nothing of safety_mcu's configuration (issue 19 §5).
// Exit 0: both checks hold; 1: a violation (each listed with its time); 2: bad input (the
// message names the file and line), or the logs do not overlap in time.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "hybridcell/verify/safety_checks.hpp"

namespace {

using namespace hybridcell;

constexpr const char* kUsage =
    "usage: verify_safety --truth FILE --kuka FILE --robot FILE --base \"x y z r p y\" "
    "[--reaction-s S] [--json]\n"
    "  judges kuka_sim's recorded motion against the true body: while the robot moves, a person\n"
    "  approaching from the true body at ISO 13855's speed must not reach the robot's motion\n"
    "  before it came to rest (or within S + the run's own slowest stop, scaled with speed);\n"
    "  and no contact while moving. --safety-config/--separation-config FILE: accepted and\n"
    "  ignored (the judge uses nothing of safety_mcu but the robot description).\n";

int bad_input(const std::string& why) {
  std::fprintf(stderr, "verify_safety: %s\n", why.c_str());
  return 2;
}

bool parse_base(const std::string& s, safety::RobotModel* robot) {
  std::istringstream in(s);
  double v[6];
  for (double& x : v) {
    if (!(in >> x) || !std::isfinite(x)) return false;
  }
  std::string rest;
  if (in >> rest) return false;
  constexpr double kDeg = M_PI / 180.0;
  robot->base_position = Eigen::Vector3d(v[0], v[1], v[2]);
  robot->base_rotation = safety::rotation_from_rpy(v[3] * kDeg, v[4] * kDeg, v[5] * kDeg);
  return true;
}

void print_text(const verify::VerifyConfig& c, const verify::VerifyResult& r) {
  std::printf(
      "verify_safety instants=%zu covered=%zu outside=%zu moving=%zu judged_a=%zu truncated=%zu "
      "stops=%zu slowest_stop_s=%.4f reaction_s=%.4f\n",
      r.instants, r.covered, r.outside, r.moving, r.judged_a, r.truncated, r.stops,
      r.slowest_stop_s, c.reaction_s);
  // Margins print as "none" when no instant qualified (robot never moving, or always stopping).
  const auto margin = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, v < 1e8 ? "%.4f" : "none", v);
    return std::string(buf);
  };
  std::printf("verify_safety check=a %s worst_margin_m=%s at_t=%.6f horizon_s=%.4f instants=%zu\n",
              r.violations_a ? "FAIL" : "ok", margin(r.worst_margin_a_m).c_str(),
              r.worst_margin_a_t_s, r.worst_margin_a_horizon_s, r.violations_a);
  std::printf(
      "verify_safety check=b %s min_distance_moving_m=%s at_t=%.6f min_distance_m=%s "
      "instants=%zu\n",
      r.violations_b ? "FAIL" : "ok", margin(r.min_distance_moving_m).c_str(),
      r.min_distance_moving_t_s, margin(r.min_distance_m).c_str(), r.violations_b);
  if (r.violations_g) std::printf("verify_safety check=truth FAIL instants=%zu\n", r.violations_g);
  for (const verify::Violation& v : r.violations) {
    std::printf(
        "violation check=%c t=%.6f until=%.6f distance_m=%.4f required_m=%.4f horizon_s=%.4f "
        "what=\"%s\"\n",
        v.check, v.t_s, v.t_end_s, v.distance_m, v.required_m, v.horizon_s, v.what.c_str());
  }
  std::printf("verify_safety result=%s violation_instants=%zu\n", r.ok() ? "pass" : "FAIL",
              r.violation_count);
}

void print_json(const verify::VerifyConfig& c, const verify::VerifyResult& r) {
  nlohmann::json v = nlohmann::json::array();
  for (const verify::Violation& x : r.violations) {
    v.push_back({{"check", std::string(1, x.check)},
                 {"t_s", x.t_s},
                 {"t_end_s", x.t_end_s},
                 {"distance_m", x.distance_m},
                 {"required_m", x.required_m},
                 {"horizon_s", x.horizon_s},
                 {"what", x.what}});
  }
  const nlohmann::json j = {{"pass", r.ok()},
                            {"instants", r.instants},
                            {"covered", r.covered},
                            {"outside", r.outside},
                            {"moving", r.moving},
                            {"judged_a", r.judged_a},
                            {"truncated", r.truncated},
                            {"stops", r.stops},
                            {"slowest_stop_s", r.slowest_stop_s},
                            {"reaction_s", c.reaction_s},
                            {"worst_margin_a_m", r.worst_margin_a_m},
                            {"worst_margin_a_t_s", r.worst_margin_a_t_s},
                            {"worst_margin_a_horizon_s", r.worst_margin_a_horizon_s},
                            {"min_distance_moving_m", r.min_distance_moving_m},
                            {"min_distance_m", r.min_distance_m},
                            {"violation_instants", r.violation_count},
                            {"violations", v}};
  std::printf("%s\n", j.dump(2).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  std::string truth_path, kuka_path, robot_path, base;
  verify::VerifyConfig config;
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      json = true;
      continue;
    }
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (i + 1 >= argc) return bad_input("option " + a + " needs a value (or is unknown)");
    const std::string v = argv[++i];
    if (a == "--truth") {
      truth_path = v;
    } else if (a == "--kuka") {
      kuka_path = v;
    } else if (a == "--robot") {
      robot_path = v;
    } else if (a == "--base") {
      base = v;
    } else if (a == "--reaction-s") {
      char* end = nullptr;
      config.reaction_s = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !std::isfinite(config.reaction_s) ||
          config.reaction_s < 0 || config.reaction_s > 10) {
        return bad_input("--reaction-s wants seconds in [0, 10]");
      }
    } else if (a == "--safety-config" || a == "--separation-config") {
      // Ignored: kept so that older command lines still run (see the usage text).
    } else {
      return bad_input("unknown option " + a);
    }
  }
  if (truth_path.empty() || kuka_path.empty() || robot_path.empty() || base.empty()) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  std::string error;
  safety::RobotModel robot;
  if (!safety::load_robot_model(robot_path, &robot, &error)) return bad_input(error);
  if (!parse_base(base, &robot))
    return bad_input("--base wants six numbers: x y z (m) roll pitch yaw (deg)");
  verify::TruthLog truth;
  if (!verify::load_truth_log(truth_path, &truth, &error)) return bad_input(error);
  verify::KukaTrace trace;
  if (!verify::load_kuka_trace(kuka_path, &trace, &error)) return bad_input(error);
  const verify::VerifyResult r = verify::verify_safety(robot, config, truth, trace);
  if (r.covered == 0 && r.violation_count == 0) {
    return bad_input("the truth log and the kuka trace do not overlap in time");
  }
  if (json)
    print_json(config, r);
  else
    print_text(config, r);
  return r.ok() ? 0 : 1;
}
