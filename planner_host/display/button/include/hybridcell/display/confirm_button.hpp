// The physical "Done" button at the cell: a digital input of a Modbus TCP I/O module (e.g. a
// fieldbus coupler with a DI card), read by planner_host as a Modbus client (libmodbus). A press
// confirms the human's current step like a tap on the display's "Done".
//
// One thread polls the input (function 02, read discrete inputs) every `poll_period_s` and calls
// `on_press` on each rising edge, 0 -> 1. The first reading after every (re)connect only sets the
// level: a button held down, or wired inverted, while the link comes up confirms nothing. A
// press shorter than the poll period may be missed; the worker presses again (the step stays).
//
// Failure modes: the module unreachable, a Modbus exception or a timeout: logged once per outage,
// the link is closed and retried every `reconnect_period_s`; no press is reported meanwhile (the
// safe direction: the cell waits). Never throws after construction.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace hybridcell::display {

struct ConfirmButtonConfig {
  std::string host;                 // the I/O module's address (IPv4, IPv6 or a name)
  std::uint16_t port = 502;         // Modbus TCP
  int unit_id = 1;                  // 1..247; most TCP couplers ignore it
  int discrete_input = 0;           // 0-based input address (function 02)
  double poll_period_s = 0.02;      // 20 ms: a deliberate press lasts well over 100 ms
  double response_timeout_s = 0.2;  // per request
  double reconnect_period_s = 1.0;  // after a failed connect or request
  std::function<void()> on_press;   // on the button's thread, once per rising edge
  std::function<void(std::string_view line)> log;  // default: one line to stderr
};

struct ConfirmButtonCounters {
  std::uint64_t presses = 0;   // rising edges reported
  std::uint64_t reads = 0;     // successful polls
  std::uint64_t errors = 0;    // failed connects and requests
  std::uint64_t connects = 0;  // successful connects
  bool connected = false;
};

class ConfirmButton {
 public:
  // Starts the polling thread; it connects in the background. Throws std::invalid_argument for a
  // config that cannot work (empty host, unit id or input out of range, non-positive periods).
  explicit ConfirmButton(ConfirmButtonConfig config);
  ~ConfirmButton();  // stops and joins the thread within about one response timeout
  ConfirmButton(const ConfirmButton&) = delete;
  ConfirmButton& operator=(const ConfirmButton&) = delete;

  [[nodiscard]] ConfirmButtonCounters counters() const;  // thread-safe snapshot

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hybridcell::display
