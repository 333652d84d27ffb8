// systemd's notification protocol (sd_notify(3)), spoken directly: one AF_UNIX datagram socket
// to $NOTIFY_SOCKET, opened at start-up, carrying "READY=1" once the loop is about to run and
// "WATCHDOG=1" from the loop while it keeps its deadlines, so that systemd restarts a loop that
// hangs or keeps overrunning (WatchdogSec=, packaging/systemd/safety_mcu.service).
//
// Not started by systemd (no NOTIFY_SOCKET): every call is a no-op. open() allocates and may
// fail; ready() and watchdog() send a fixed message with MSG_DONTWAIT, never allocate, throw or
// block, and count a refused send instead of reporting it (the cyclic path calls watchdog()).
// Not thread-safe: one thread calls it.
#pragma once

#include <cstdint>
#include <string>

namespace hybridcell::safety::app {

class SystemdNotifier {
 public:
  SystemdNotifier() = default;
  ~SystemdNotifier();
  SystemdNotifier(const SystemdNotifier&) = delete;
  SystemdNotifier& operator=(const SystemdNotifier&) = delete;

  // Reads NOTIFY_SOCKET ("/path" or "@abstract"), WATCHDOG_USEC and WATCHDOG_PID (another
  // process's: no watchdog here) from the environment and connects. Returns false with `*error` on
  // a malformed variable or a socket that cannot be reached; true (and inactive) when NOTIFY_SOCKET
  // is unset.
  [[nodiscard]] bool open(std::string* error);
  bool active() const { return fd_ >= 0; }
  // systemd's watchdog period (µs), 0 when none is asked for; ping at half of it or faster.
  std::uint64_t watchdog_us() const { return watchdog_us_; }

  void ready() noexcept;     // "READY=1"
  void watchdog() noexcept;  // "WATCHDOG=1"
  std::uint64_t failed_sends() const { return failed_sends_; }

 private:
  void send(const char* message, std::size_t length) noexcept;

  int fd_ = -1;
  std::uint64_t watchdog_us_ = 0;
  std::uint64_t failed_sends_ = 0;
};

}  // namespace hybridcell::safety::app
