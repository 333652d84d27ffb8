// Turns safety_mcu's SafetyStatus (protocol message) into what the display shows. Pure, cheap
// (no allocation beyond the reason text), never throws.
#pragma once

#include <string>

#include "hybridcell/display/display_state.hpp"
#include "hybridcell/protocol/messages.hpp"

namespace hybridcell::display {

// Mode mapped one to one; an out-of-range mode byte becomes FAULT. Separations copied (m).
// `reason` lists the active SafetyReason bits in words, most urgent first, joined by "; ".
[[nodiscard]] SafetyView to_safety_view(const protocol::SafetyStatus& status);

// Words for the SafetyReason bits set in `reasons`, e.g. "human inside the required separation".
[[nodiscard]] std::string describe_reasons(std::uint32_t reasons);

}  // namespace hybridcell::display
