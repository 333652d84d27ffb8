#include "sd_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <cstring>

namespace hybridcell::safety::app {

SystemdNotifier::~SystemdNotifier() {
  if (fd_ >= 0) ::close(fd_);
}

bool SystemdNotifier::open(std::string* error) {
  const char* path = std::getenv("NOTIFY_SOCKET");
  if (path == nullptr || path[0] == '\0') return true;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  const std::size_t len = std::strlen(path);
  if ((path[0] != '/' && path[0] != '@') || len >= sizeof addr.sun_path) {
    *error = std::string("NOTIFY_SOCKET '") + path + "' is neither a path nor an abstract name";
    return false;
  }
  std::memcpy(addr.sun_path, path, len);
  if (path[0] == '@') addr.sun_path[0] = '\0';  // the abstract namespace
  if (const char* w = std::getenv("WATCHDOG_USEC"); w != nullptr && w[0] != '\0') {
    char* end = nullptr;
    const unsigned long long us = std::strtoull(w, &end, 10);
    if (*end != '\0' || us == 0) {
      *error = std::string("WATCHDOG_USEC '") + w + "' is not a positive number of µs";
      return false;
    }
    watchdog_us_ = us;
  }
  // The watchdog is meant for the process WATCHDOG_PID names, where it names one (sd_notify(3)).
  if (const char* p = std::getenv("WATCHDOG_PID");
      p != nullptr && p[0] != '\0' && std::strtol(p, nullptr, 10) != getpid()) {
    watchdog_us_ = 0;
  }
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  const auto addr_len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + len);
  if (fd < 0 || ::connect(fd, reinterpret_cast<const sockaddr*>(&addr), addr_len) != 0) {
    *error = std::string("cannot reach NOTIFY_SOCKET '") + path + "': " + std::strerror(errno);
    if (fd >= 0) ::close(fd);
    return false;
  }
  fd_ = fd;
  return true;
}

void SystemdNotifier::send(const char* message, std::size_t length) noexcept {
  if (fd_ < 0) return;
  if (::send(fd_, message, length, MSG_DONTWAIT | MSG_NOSIGNAL) != static_cast<ssize_t>(length)) {
    ++failed_sends_;
  }
}

void SystemdNotifier::ready() noexcept {
  static constexpr char kReady[] = "READY=1";
  send(kReady, sizeof kReady - 1);
}

void SystemdNotifier::watchdog() noexcept {
  static constexpr char kWatchdog[] = "WATCHDOG=1";
  send(kWatchdog, sizeof kWatchdog - 1);
}

}  // namespace hybridcell::safety::app
