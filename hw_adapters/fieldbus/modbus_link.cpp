#include "hybridcell/hw/modbus_link.hpp"

#include <arpa/inet.h>
#include <modbus/modbus.h>

#include <algorithm>
#include <cerrno>
#include <chrono>

namespace hybridcell::hw {
namespace {

constexpr std::uint32_t kMaxResponseTimeoutUs = 2000;  // half of the 4 ms safety cycle

void set_timeout_us(modbus_t* ctx, std::uint32_t us) {
  modbus_set_response_timeout(ctx, us / 1000000U, us % 1000000U);
  modbus_set_byte_timeout(ctx, us / 1000000U, us % 1000000U);
}

void close_and_free(modbus_t* ctx) {
  if (ctx == nullptr) return;
  modbus_close(ctx);
  modbus_free(ctx);
}

}  // namespace

ModbusLink::ModbusLink(const ModbusLinkConfig& config) : config_(config) {}

ModbusLink::~ModbusLink() { (void)finalize(); }

LinkStatus ModbusLink::configure() {
  if (state_ != LinkState::kUnconfigured && state_ != LinkState::kInactive) {
    return LinkStatus::kWrongState;
  }
  in_addr addr{};
  const bool ok =
      inet_pton(AF_INET, config_.host.c_str(), &addr) == 1 && config_.port != 0 &&
      config_.response_timeout_us >= 100 && config_.response_timeout_us < kMaxResponseTimeoutUs &&
      config_.connect_timeout_ms > 0 && config_.backoff_initial_ms > 0 &&
      config_.backoff_max_ms >= config_.backoff_initial_ms && config_.unit_id >= 0 &&
      config_.unit_id <= 247 && config_.max_consecutive_timeouts > 0 && config_.stale_after_us > 0;
  if (!ok) return LinkStatus::kConfigError;
  state_ = LinkState::kInactive;
  return LinkStatus::kOk;
}

LinkStatus ModbusLink::activate() {
  if (state_ != LinkState::kInactive) return LinkStatus::kWrongState;
  have_heartbeat_ = false;
  consecutive_timeouts_ = 0;
  want_connection_.store(true);
  running_.store(true);
  try {
    connector_ = std::thread([this] { connector_loop(); });
  } catch (const std::system_error&) {
    running_.store(false);
    state_ = LinkState::kError;
    return LinkStatus::kConfigError;
  }
  state_ = LinkState::kActive;
  return LinkStatus::kOk;
}

LinkStatus ModbusLink::deactivate() {
  if (state_ != LinkState::kActive && state_ != LinkState::kError) return LinkStatus::kWrongState;
  stop_connector();
  state_ = LinkState::kInactive;
  return LinkStatus::kOk;
}

LinkStatus ModbusLink::finalize() {
  if (state_ == LinkState::kFinalized) return LinkStatus::kOk;
  stop_connector();
  state_ = LinkState::kFinalized;
  return LinkStatus::kOk;
}

void ModbusLink::stop_connector() {
  running_.store(false);
  wake_.notify_all();
  if (connector_.joinable()) connector_.join();
  close_and_free(ctx_);
  ctx_ = nullptr;
  close_and_free(ready_.exchange(nullptr));
  close_and_free(dead_.exchange(nullptr));
}

void ModbusLink::connector_loop() {
  std::uint32_t backoff_ms = config_.backoff_initial_ms;
  while (running_.load()) {
    close_and_free(dead_.exchange(nullptr));
    if (want_connection_.load() && ready_.load() == nullptr) {
      modbus_t* ctx = modbus_new_tcp(config_.host.c_str(), config_.port);
      bool connected = false;
      if (ctx != nullptr) {
        modbus_set_slave(ctx, config_.unit_id);
        set_timeout_us(ctx, config_.connect_timeout_ms * 1000U);
        connected = modbus_connect(ctx) == 0;
        set_timeout_us(ctx, config_.response_timeout_us);
      }
      if (connected) {
        want_connection_.store(false);
        ready_.store(ctx);
        connects_.fetch_add(1);
        backoff_ms = config_.backoff_initial_ms;
      } else {
        if (ctx != nullptr) modbus_free(ctx);
        std::unique_lock lock(wake_mutex_);
        wake_.wait_for(lock, std::chrono::milliseconds(backoff_ms),
                       [this] { return !running_.load(); });
        backoff_ms = std::min(backoff_ms * 2, config_.backoff_max_ms);
        continue;
      }
    }
    std::unique_lock lock(wake_mutex_);
    wake_.wait_for(lock, std::chrono::milliseconds(10), [this] {
      return !running_.load() || dead_.load() != nullptr ||
             (want_connection_.load() && ready_.load() == nullptr);
    });
  }
}

bool ModbusLink::adopt_connection() {
  if (ctx_ != nullptr) return true;
  ctx_ = ready_.exchange(nullptr);
  if (ctx_ == nullptr) return false;
  const std::uint32_t n = connects_.load();
  if (connects_seen_ != 0) counters_.reconnects += n - connects_seen_;
  connects_seen_ = n;
  have_heartbeat_ = false;  // a (re)started controller may start its heartbeat anywhere
  consecutive_timeouts_ = 0;
  flush_before_next_ = false;
  return true;
}

void ModbusLink::drop_connection() {
  // Closing and freeing belong to the connector; this side only hands the context over.
  dead_.store(ctx_);
  ctx_ = nullptr;
  want_connection_.store(true);
  ++counters_.disconnects;
  wake_.notify_one();
}

LinkStatus ModbusLink::on_error(bool /*is_read*/) {
  const int err = errno;
  if (err == ETIMEDOUT) {
    ++counters_.timeouts;
    if (++consecutive_timeouts_ >= config_.max_consecutive_timeouts) {
      drop_connection();
    } else {
      // The late answer usually arrives within the cycle: discard it before the next request
      // rather than now, so it is not taken for that request's answer.
      flush_before_next_ = true;
    }
    return LinkStatus::kTimeout;
  }
  if (err == EMBBADDATA && (consecutive_timeouts_ > 0 || consecutive_late_answers_ > 0) &&
      consecutive_late_answers_ < kMaxConsecutiveLateAnswers) {
    // After a timeout the answer read is usually the late answer to an earlier request:
    // libmodbus has read it whole and rejected its transaction id, so the stream is still in
    // step and this request's answer is the one now late. Discard it before the next request
    // instead of reconnecting (several cycles); a longer run of them drops the connection.
    ++counters_.late_answers;
    ++consecutive_late_answers_;
    flush_before_next_ = true;
    return LinkStatus::kTimeout;
  }
  if (err == EMBBADDATA || err == EMBMDATA || err == EMBBADSLAVE) {
    // An answer to another request (transaction id mismatch) or garbage: the stream is out of
    // step, and only a new connection puts it back.
    ++counters_.protocol_errors;
    drop_connection();
    return LinkStatus::kProtocolError;
  }
  if (err >= MODBUS_ENOBASE && err < MODBUS_ENOBASE + 64) {
    ++counters_.protocol_errors;  // a Modbus exception response: the stream is still in step
    return LinkStatus::kProtocolError;
  }
  drop_connection();  // ECONNRESET, EPIPE, EBADF, ...
  return LinkStatus::kDisconnected;
}

bool ModbusLink::ready_for_request() {
  if (!adopt_connection()) return false;
  if (flush_before_next_) {
    modbus_flush(ctx_);  // non-blocking on TCP: drops what has arrived so far
    flush_before_next_ = false;
  }
  return true;
}

LinkStatus ModbusLink::read(std::uint64_t now_us, safety::RobotState* state) {
  if (state_ != LinkState::kActive) return LinkStatus::kWrongState;
  if (!ready_for_request()) return LinkStatus::kDisconnected;
  modbus_map::StateBlock block{};
  const int n = modbus_read_input_registers(ctx_, modbus_map::kStateAddress,
                                            modbus_map::kStateCount, block.data());
  if (n != modbus_map::kStateCount) {
    if (n >= 0) {
      ++counters_.protocol_errors;
      return LinkStatus::kProtocolError;
    }
    return on_error(true);
  }
  consecutive_timeouts_ = 0;
  ControllerReport report;
  const MapStatus m = modbus_map::decode_state(block, &report);
  if (m == MapStatus::kCrcError) {
    ++counters_.crc_errors;
    return LinkStatus::kCrcError;
  }
  if (m != MapStatus::kOk) {
    ++counters_.protocol_errors;
    return LinkStatus::kProtocolError;
  }
  const std::uint16_t hb = report.robot.controller_heartbeat;
  if (!have_heartbeat_) {
    have_heartbeat_ = true;
    last_heartbeat_ = hb;
    last_heartbeat_change_us_ = now_us;
  } else if (hb != last_heartbeat_) {
    const auto step = static_cast<std::uint16_t>(hb - last_heartbeat_);
    last_heartbeat_ = hb;
    last_heartbeat_change_us_ = now_us;
    if (step > config_.max_heartbeat_step) {
      ++counters_.counter_errors;
      return LinkStatus::kCounterError;
    }
  } else if (now_us - last_heartbeat_change_us_ > config_.stale_after_us) {
    return LinkStatus::kStaleData;
  }
  ++counters_.reads;
  report_ = report;
  *state = report.robot;
  state->command_echo = report.command_echo;
  state->command_error = (report.flags & kFlagCommandCrcError) != 0;
  state->age_us = now_us - last_heartbeat_change_us_;
  return LinkStatus::kOk;
}

LinkStatus ModbusLink::write(std::uint64_t /*now_us*/, const safety::StopCommand& cmd) {
  if (state_ != LinkState::kActive) return LinkStatus::kWrongState;
  if (!ready_for_request()) return LinkStatus::kDisconnected;
  modbus_map::CommandBlock block{};
  modbus_map::encode_command(cmd, &block);
  const int n = modbus_write_registers(ctx_, modbus_map::kCommandAddress, modbus_map::kCommandCount,
                                       block.data());
  if (n != modbus_map::kCommandCount) {
    if (n >= 0) {
      ++counters_.protocol_errors;
      return LinkStatus::kProtocolError;
    }
    return on_error(false);
  }
  consecutive_timeouts_ = 0;
  consecutive_late_answers_ = 0;
  ++counters_.writes;
  return LinkStatus::kOk;
}

}  // namespace hybridcell::hw
