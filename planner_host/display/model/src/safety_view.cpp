#include "hybridcell/display/safety_view.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <utility>

namespace hybridcell::display {
namespace {

namespace p = hybridcell::protocol;

// Ordered by what the operator must act on first.
constexpr std::array<std::pair<std::uint32_t, const char*>, 15> kReasonText{{
    {p::kReasonSeparation, "human inside the required separation"},
    {p::kReasonTrackingLost, "human tracking lost"},
    {p::kReasonHumanImplausible, "human data implausible for a body"},
    {p::kReasonHumanDataStale, "human data too old"},
    {p::kReasonNoHumanData, "no human data yet"},
    {p::kReasonRejectedFrames, "repeated corrupt or forged frames"},
    {p::kReasonFieldbus, "robot link failed"},
    {p::kReasonRobotState, "robot state implausible"},
    {p::kReasonSpeedNotReduced, "robot did not slow down to the commanded speed"},
    {p::kReasonOverrun, "safety cycle overruns"},
    {p::kReasonResetRequired, "fault latched: reset required"},
    {p::kReasonStartRequired, "reset done: press start"},
    {p::kReasonHoldTime, "clear, waiting for the hold time"},
    {p::kReasonStartup, "starting up"},
    {p::kReasonControllerStopped, "robot controller stopped on its own: reset required"},
}};

// Callers pass finite values only (separation_text checks), so the text always fits.
std::string metres(double v) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.2f m", v);
  return n > 0 && static_cast<std::size_t>(n) < sizeof buf
             ? std::string(buf, static_cast<std::size_t>(n))
             : std::string("? m");
}

}  // namespace

std::string describe_reasons(std::uint32_t reasons) {
  std::string out;
  for (const auto& [bit, text] : kReasonText) {
    if ((reasons & bit) == 0) continue;
    if (!out.empty()) out += "; ";
    out += text;
  }
  return out;
}

SafetyView to_safety_view(const protocol::SafetyStatus& status) {
  SafetyView v;
  switch (status.mode) {
    case p::SafetyMode::kRun:
      v.mode = SafetyMode::kRun;
      break;
    case p::SafetyMode::kSlow:
      v.mode = SafetyMode::kSlow;
      break;
    case p::SafetyMode::kStop:
      v.mode = SafetyMode::kStop;
      break;
    default:
      v.mode = SafetyMode::kFault;
      break;  // kFault and any out-of-range byte
  }
  v.min_separation_m = status.min_separation_m;
  v.required_separation_m = status.required_separation_m;
  // In SLOW the separation holds: the bit means "near", not "inside" (safety_monitor.cpp sets
  // only it while scaling the speed).
  v.reason = v.mode == SafetyMode::kSlow && status.reasons == p::kReasonSeparation
                 ? "a person is near the robot"
                 : describe_reasons(status.reasons);
  v.reasons = status.reasons;
  v.speed_pct = std::min<int>(status.speed_override_pct, 100);
  v.action = worker_action(v.mode, status.reasons);
  return v;
}

std::string worker_action(SafetyMode mode, std::uint32_t reasons) {
  if (mode == SafetyMode::kFault) return "Call the supervisor: the safety system needs a reset";
  if (mode != SafetyMode::kStop) return "";
  if ((reasons & p::kReasonSeparation) != 0) return "Step back from the robot";
  if ((reasons & p::kReasonStartRequired) != 0) return "Press start to let the robot resume";
  return "";
}

std::string separation_text(const SafetyView& v) {
  const double have = v.min_separation_m, need = v.required_separation_m;
  if (!std::isfinite(have) || !std::isfinite(need)) return "separation: no data";
  if (have >= need) return "separation " + metres(have) + ", needs " + metres(need);
  return "inside the separation by " + metres(need - have) + " (needs " + metres(need) + ")";
}

std::string speed_text(const SafetyView& v) {
  if (v.speed_pct < 0) return "";
  const std::string out = "speed " + std::to_string(v.speed_pct) + " %";
  if (v.mode == SafetyMode::kStop || v.mode == SafetyMode::kFault) return out + ": stopped";
  return v.speed_pct >= 100 ? out : out + ": slowed";  // why: `reason`, on the line below it
}

void show_safety(const SafetyView& view, DisplayState* state) {
  state->safety = view;
  const bool fault = view.mode == SafetyMode::kFault;
  // After the last step the robot has no job left: a stop for the separation asks nothing of the
  // worker (the panel still shows it). A FAULT still wants its reset.
  const bool complete = state->action.kind == "done";
  for (Alert& a : state->alerts) {
    if (a.id.rfind("safety-", 0) != 0) continue;
    a.text = (fault ? "SAFETY FAULT: " : "ROBOT STOPPED: ") + view.reason;
    if (!view.action.empty() && !(complete && !fault)) a.text += ". " + view.action;
    a.severity = view.action.empty() || (complete && !fault) ? Severity::kInfo
                 : fault                                     ? Severity::kAlarm
                                                             : Severity::kWarning;
  }
}

}  // namespace hybridcell::display
