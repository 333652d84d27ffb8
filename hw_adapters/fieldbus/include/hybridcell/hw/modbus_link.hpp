// Modbus TCP robot link (libmodbus client) speaking the map in fieldbus_map.hpp.
//
// One read() is one FC04 transaction (30 input registers), one write() one FC16 transaction
// (5 holding registers). Each waits at most `response_timeout_us` for the answer, which
// configure() requires to be shorter than half a 4 ms safety cycle so read + write fit in one.
//
// Connection handling is off the cyclic path: activate() starts a connector thread that opens
// the TCP connection (blocking connect, backoff doubling from backoff_initial_ms to
// backoff_max_ms) and hands the ready libmodbus context over through an atomic slot. read/write
// only adopt a ready context, and on a dead connection give it back to that thread to close and
// free. So read/write never allocate, never connect, and never free.
//
// While connected-or-not, the link stays kActive: timeouts, disconnects, exceptions and CRC
// errors are LinkStatus values of the call that met them, and the safety loop stops on them.
// Thread-safety: configure/activate/deactivate/finalize/read/write from one thread only.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

#include "hybridcell/hw/fieldbus_map.hpp"
#include "hybridcell/hw/robot_link.hpp"

// libmodbus' context type, kept out of this header; the reserved name is libmodbus' own.
// NOLINTNEXTLINE(bugprone-reserved-identifier,cert-dcl37-c,cert-dcl51-cpp)
struct _modbus;

namespace hybridcell::hw {

struct ModbusLinkConfig {
  std::string host = "127.0.0.1";            // IPv4 address of the controller's Modbus server
  std::uint16_t port = 1502;                 // kuka_sim's default; 502 on a real cell
  int unit_id = 1;                           // Modbus unit identifier
  std::uint32_t response_timeout_us = 1500;  // per transaction; must be < 2000
  std::uint32_t connect_timeout_ms = 200;
  std::uint32_t backoff_initial_ms = 10;
  std::uint32_t backoff_max_ms = 1000;
  std::uint32_t stale_after_us = 12000;   // controller heartbeat unchanged this long => kStaleData
  std::uint16_t max_heartbeat_step = 16;  // larger jump between two reads => kCounterError
  std::uint32_t max_consecutive_timeouts = 3;  // then the connection is dropped and reopened
};

class ModbusLink final : public RobotLink {
 public:
  explicit ModbusLink(const ModbusLinkConfig& config);
  ~ModbusLink() override;
  ModbusLink(const ModbusLink&) = delete;
  ModbusLink& operator=(const ModbusLink&) = delete;

  // kConfigError if the config is unusable (empty/non-IPv4 host, port 0, timeouts out of range).
  [[nodiscard]] LinkStatus configure() override;
  // Starts the connector; returns at once (kOk) even while the server is still unreachable.
  [[nodiscard]] LinkStatus activate() override;
  // Stops the connector and closes the connection.
  [[nodiscard]] LinkStatus deactivate() override;
  [[nodiscard]] LinkStatus finalize() override;

  // kOk, kWrongState, kDisconnected, kTimeout, kProtocolError (Modbus exception or malformed
  // answer, or a field out of range), kCrcError, kCounterError, kStaleData.
  [[nodiscard]] LinkStatus read(std::uint64_t now_us, safety::RobotState* state) override;
  // kOk, kWrongState, kDisconnected, kTimeout, kProtocolError.
  [[nodiscard]] LinkStatus write(std::uint64_t now_us, const safety::StopCommand& cmd) override;

  LinkState state() const override { return state_; }
  const LinkCounters& counters() const override { return counters_; }
  bool connected() const { return ctx_ != nullptr; }
  // The controller's extra fields from the last good read (command echo, flags).
  const ControllerReport& last_report() const { return report_; }

 private:
  LinkStatus on_error(bool is_read);
  void drop_connection();
  bool adopt_connection();
  bool ready_for_request();
  void connector_loop();
  void stop_connector();

  ModbusLinkConfig config_;
  LinkState state_ = LinkState::kUnconfigured;
  LinkCounters counters_;
  ControllerReport report_;
  _modbus* ctx_ = nullptr;  // owned by the cyclic side while non-null

  std::atomic<_modbus*> ready_{nullptr};  // connector -> cyclic side
  std::atomic<_modbus*> dead_{nullptr};   // cyclic side -> connector, to close and free
  std::atomic<bool> want_connection_{false};
  std::atomic<bool> running_{false};
  std::atomic<std::uint32_t> connects_{0};
  std::uint32_t connects_seen_ = 0;
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  std::thread connector_;

  bool have_heartbeat_ = false;
  std::uint16_t last_heartbeat_ = 0;
  std::uint64_t last_heartbeat_change_us_ = 0;
  std::uint32_t consecutive_timeouts_ = 0;
  // Late answers read after a timeout (transaction id mismatch) in a row; each is discarded
  // and the next request's answer is then late in turn, until a quiet moment flushes it.
  static constexpr std::uint32_t kMaxConsecutiveLateAnswers = 4;
  std::uint32_t consecutive_late_answers_ = 0;
  bool flush_before_next_ = false;
};

}  // namespace hybridcell::hw
