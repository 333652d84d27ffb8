// Turns safety_mcu's SafetyStatus (protocol message) into what the display shows, and puts it into
// a DisplayState so the safety panel and the banner tell the same reason. Pure, never throws;
// allocates only the texts.
#pragma once

#include <cstdint>
#include <string>

#include "hybridcell/display/display_state.hpp"
#include "hybridcell/protocol/messages.hpp"

namespace hybridcell::display {

// Mode mapped one to one; an out-of-range mode byte becomes FAULT. Separations copied (m), the
// override copied (a value above 100 reads 100). `reason` lists the active SafetyReason bits in
// words, most urgent first, joined by "; " (in SLOW for the separation alone: "a person is near
// the robot"); `action` is what the worker must do (see below).
[[nodiscard]] SafetyView to_safety_view(const protocol::SafetyStatus& status);

// Words for the SafetyReason bits set in `reasons`, e.g. "human inside the required separation".
[[nodiscard]] std::string describe_reasons(std::uint32_t reasons);

// What the worker must do in this mode for these reasons, "" when nothing: FAULT -> call the
// supervisor; STOP for the separation -> step back; STOP waiting for start -> press start.
// A hold time, start-up, stale data or SLOW ask nothing of the worker.
[[nodiscard]] std::string worker_action(SafetyMode mode, std::uint32_t reasons);

// The separation in words, never negative: "separation 1.34 m, needs 0.62 m" when clear,
// "inside the separation by 0.41 m (needs 0.62 m)" when not (by required - measured),
// "separation: no data" for a non-finite value.
[[nodiscard]] std::string separation_text(const SafetyView& view);

// The commanded speed: "speed 100 %", "speed 40 %: slowed", "speed 0 %: stopped"; "" when the
// override is unknown (speed_pct < 0). Why it is slow is `reason` ("a person is near the robot"
// in SLOW), shown under it.
[[nodiscard]] std::string speed_text(const SafetyView& view);

// Sets state->safety and words the cell's safety alerts (those whose id starts "safety-", which
// the cell raises while it is stopped) from this view, so the banner gives the panel's reason:
// "ROBOT STOPPED: <reason>[. <action>]". Such an alert is an alarm (FAULT) or a warning (STOP)
// only when the worker must act (`action` set), otherwise an info line: the banner is up only
// when the worker must act; after the assembly (state->action.kind "done") a STOP asks nothing of
// the worker, a FAULT still does. Other alerts are left as they are.
void show_safety(const SafetyView& view, DisplayState* state);

}  // namespace hybridcell::display
