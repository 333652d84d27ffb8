#include "hybridcell/display/safety_view.hpp"

#include <array>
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
  v.reason = describe_reasons(status.reasons);
  return v;
}

}  // namespace hybridcell::display
