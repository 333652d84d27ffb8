#include "hybridcell/display/confirm_button.hpp"

#include <modbus.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace hybridcell::display {

struct ConfirmButton::Impl {
  ConfirmButtonConfig config;
  mutable std::mutex mutex;
  std::condition_variable wake;
  bool stop = false;
  ConfirmButtonCounters counters;
  std::thread thread;

  void log(const std::string& line) const {
    if (config.log) {
      config.log(line);
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
  }
  // Sleeps until `until` or stop; returns false on stop.
  bool wait_until(std::chrono::steady_clock::time_point until) {
    std::unique_lock lock(mutex);
    return !wake.wait_until(lock, until, [this] { return stop; });
  }
  void count(std::uint64_t ConfirmButtonCounters::*field) {
    std::lock_guard lock(mutex);
    ++(counters.*field);
  }
  void set_connected(bool c) {
    std::lock_guard lock(mutex);
    counters.connected = c;
  }

  modbus_t* connect(bool* outage_logged) {
    const std::string port = std::to_string(config.port);
    modbus_t* ctx = modbus_new_tcp_pi(config.host.c_str(), port.c_str());
    if (ctx == nullptr) return nullptr;
    const double t = config.response_timeout_s;
    const auto sec = static_cast<std::uint32_t>(t);
    const auto usec = static_cast<std::uint32_t>(std::lround((t - sec) * 1e6));
    modbus_set_response_timeout(ctx, sec, usec);
    if (modbus_set_slave(ctx, config.unit_id) == 0 && modbus_connect(ctx) == 0) return ctx;
    if (!*outage_logged) {
      log("confirm_button level=warn event=connect_failed module=" + config.host + ":" + port +
          " error=\"" + modbus_strerror(errno) +
          "\" retry_s=" + std::to_string(config.reconnect_period_s));
      *outage_logged = true;
    }
    modbus_free(ctx);
    return nullptr;
  }

  // Polls one connection until it fails or stop; reports rising edges.
  void poll(modbus_t* ctx, bool* outage_logged) {
    using clock = std::chrono::steady_clock;
    const auto period = std::chrono::duration_cast<clock::duration>(
        std::chrono::duration<double>(config.poll_period_s));
    int last = -1;  // unknown: the first reading only sets the level
    auto next = clock::now();
    while (true) {
      std::uint8_t bit = 0;
      if (modbus_read_input_bits(ctx, config.discrete_input, 1, &bit) != 1) {
        count(&ConfirmButtonCounters::errors);
        log("confirm_button level=warn event=read_failed input=" +
            std::to_string(config.discrete_input) + " error=\"" + modbus_strerror(errno) + "\"");
        *outage_logged = true;
        return;
      }
      count(&ConfirmButtonCounters::reads);
      if (last == 0 && bit != 0) {
        count(&ConfirmButtonCounters::presses);
        if (config.on_press) config.on_press();
      }
      last = bit != 0 ? 1 : 0;
      next += period;
      const auto now = clock::now();
      if (next < now) next = now;  // a slow module: no burst of catch-up reads
      if (!wait_until(next)) return;
    }
  }

  void run() {
    bool outage_logged = false;
    while (true) {
      if (modbus_t* ctx = connect(&outage_logged)) {
        count(&ConfirmButtonCounters::connects);
        set_connected(true);
        log("confirm_button level=info event=connected module=" + config.host + ":" +
            std::to_string(config.port) + " input=" + std::to_string(config.discrete_input));
        outage_logged = false;
        poll(ctx, &outage_logged);
        set_connected(false);
        modbus_close(ctx);
        modbus_free(ctx);
      } else {
        count(&ConfirmButtonCounters::errors);
      }
      const auto retry = std::chrono::steady_clock::now() +
                         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(config.reconnect_period_s));
      if (!wait_until(retry)) return;
    }
  }
};

ConfirmButton::ConfirmButton(ConfirmButtonConfig config) : impl_(std::make_unique<Impl>()) {
  if (config.host.empty()) throw std::invalid_argument("confirm_button: no module address");
  if (config.unit_id < 1 || config.unit_id > 247)
    throw std::invalid_argument("confirm_button: unit_id must be within 1..247");
  if (config.discrete_input < 0 || config.discrete_input > 65535)
    throw std::invalid_argument("confirm_button: discrete_input must be within 0..65535");
  if (!(config.poll_period_s > 0) || !(config.response_timeout_s > 0) ||
      !(config.reconnect_period_s > 0))
    throw std::invalid_argument("confirm_button: periods and timeouts must be positive");
  impl_->config = std::move(config);
  impl_->thread = std::thread([this] { impl_->run(); });
}

ConfirmButton::~ConfirmButton() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stop = true;
  }
  impl_->wake.notify_all();
  impl_->thread.join();
}

ConfirmButtonCounters ConfirmButton::counters() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->counters;
}

}  // namespace hybridcell::display
