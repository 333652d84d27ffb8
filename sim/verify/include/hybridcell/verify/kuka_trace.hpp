// kuka_sim's per-cycle trace (kuka_sim --trace FILE), one line per controller cycle:
//
//   kuka t=<CLOCK_MONOTONIC s> requested=<0|1|2> stop=<state> drives=<on|off> q=<rad,...>
//   qd=<rad/s,...>
//
// requested: the stop category the controller was asked for (0 none); stop: the controller's own
// stop state (none, stop2_ramping, stop2_holding, stop1_braking, stop1_off, stop0). '#' lines and
// blank lines are ignored; anything else is an error naming the line. Parsing allocates.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "hybridcell/safety/robot_io.hpp"
#include "hybridcell/safety/robot_model.hpp"

namespace hybridcell::verify {

struct KukaSample {
  double t_s = 0;
  int requested = 0;
  safety::StopState stop = safety::StopState::kNone;
  bool drives_on = false;
  std::size_t joint_count = 0;
  safety::JointVector q{};
  safety::JointVector qd{};
};

struct KukaTrace {
  std::vector<KukaSample> samples;  // strictly increasing t
};

// The controller is stopping or stopped by its own account (any stop state but none).
bool controller_stopping(const KukaSample& s);
// Every joint speed at or below `rest_speed_rad_s`.
bool at_rest(const KukaSample& s, double rest_speed_rad_s);

[[nodiscard]] bool parse_kuka_line(std::string_view line, KukaSample* out, std::string* error);
// False with "line N: ..." for a bad line, a time that does not increase, a joint count that
// changes, or a trace without samples.
[[nodiscard]] bool parse_kuka_trace(std::string_view text, KukaTrace* out, std::string* error);
[[nodiscard]] bool load_kuka_trace(const std::string& path, KukaTrace* out, std::string* error);

}  // namespace hybridcell::verify
