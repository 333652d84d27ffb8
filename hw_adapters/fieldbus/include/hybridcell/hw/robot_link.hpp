// The robot-link contract: one interface for every fieldbus to the robot controller
// (Modbus TCP, SocketCAN) and for the test doubles.
//
// Lifecycle (as ros2_control's hardware components):
//   kUnconfigured --configure--> kInactive --activate--> kActive --deactivate--> kInactive
//   any --finalize--> kFinalized;  a failed transition or an I/O error in kActive --> kError,
//   from which only deactivate (to try again) or finalize lead out.
// Only in kActive may read/write be called, and only then may the robot move.
// Transient bus trouble (timeout, disconnect, CRC, counter, stale data, bus-off) is the
// LinkStatus of the call that met it; the link stays kActive and recovers by itself (Modbus
// reconnects off the cyclic path, CAN resumes with the next good frames). The caller decides
// what an error means (safety_mcu: stop or fault). kError is for a link that cannot go on.
//
// read/write never allocate, never throw and never block longer than the link's configured
// response timeout (shorter than the safety cycle). configure/activate may allocate and block.
#pragma once

#include <cstdint>

#include "hybridcell/safety/robot_io.hpp"

namespace hybridcell::hw {

enum class LinkState : std::uint8_t { kUnconfigured, kInactive, kActive, kError, kFinalized };

enum class LinkStatus : std::uint8_t {
  kOk = 0,
  kWrongState,      // called in a lifecycle state that does not allow it
  kTimeout,         // no response within the response timeout
  kDisconnected,    // peer closed or unreachable; reconnection happens off the cyclic path
  kProtocolError,   // malformed response, Modbus exception, wrong CAN id or length
  kCrcError,        // CRC over the command/state block does not match
  kCounterError,    // the peer's rolling counter or heartbeat jumped or froze
  kBusOff,          // CAN controller is bus-off
  kStaleData,       // no new state since the last read
  kConfigError,     // configure() rejected its parameters
};

const char* to_string(LinkStatus s);

struct LinkCounters {
  std::uint32_t reads = 0;
  std::uint32_t writes = 0;
  std::uint32_t timeouts = 0;
  std::uint32_t late_answers = 0;  // Modbus: an earlier request's answer read and discarded
  std::uint32_t disconnects = 0;
  std::uint32_t protocol_errors = 0;
  std::uint32_t crc_errors = 0;
  std::uint32_t counter_errors = 0;
  std::uint32_t bus_errors = 0;
  std::uint32_t reconnects = 0;
};

class RobotLink {
 public:
  virtual ~RobotLink() = default;

  [[nodiscard]] virtual LinkStatus configure() = 0;
  [[nodiscard]] virtual LinkStatus activate() = 0;
  [[nodiscard]] virtual LinkStatus deactivate() = 0;
  [[nodiscard]] virtual LinkStatus finalize() = 0;

  // Latest robot state; `now_us` is the caller's monotonic time (µs), used for staleness.
  [[nodiscard]] virtual LinkStatus read(std::uint64_t now_us, safety::RobotState* state) = 0;
  // Sends this cycle's command.
  [[nodiscard]] virtual LinkStatus write(std::uint64_t now_us, const safety::StopCommand& cmd) = 0;

  virtual LinkState state() const = 0;
  virtual const LinkCounters& counters() const = 0;
};

}  // namespace hybridcell::hw
