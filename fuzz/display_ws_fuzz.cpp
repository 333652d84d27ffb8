// libFuzzer target: a text message from a browser on the display's WebSocket, through
// handle_client_message, with control allowed and refused. The read-only rule must hold for
// every input, the reply must be valid JSON, and the log line must stay one line (a hostile
// message cannot forge log lines).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <nlohmann/json.hpp>

#include "client_message.hpp"

using namespace hybridcell::display::detail;

namespace {

void check(const ClientMessageResult& r, bool allow_control) {
  if (r.log.empty()) __builtin_trap();
  for (char c : r.log) {
    if (static_cast<unsigned char>(c) < 0x20) __builtin_trap();
  }
  if (r.action.has_value() != (r.kind == ClientMessageKind::kAccepted)) __builtin_trap();
  if (!allow_control && r.kind == ClientMessageKind::kAccepted) __builtin_trap();
  if (r.kind == ClientMessageKind::kMalformed && !r.reply.empty()) __builtin_trap();
  if (!r.reply.empty() && !nlohmann::json::accept(r.reply)) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  for (bool allow : {false, true}) check(handle_client_message(text, allow, "127.0.0.1:1"), allow);
  return 0;
}
