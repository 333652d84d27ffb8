#include "control_socket.hpp"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string_view>

namespace hybridcell::safety::app {
namespace {

bool make_address(const std::string& path, sockaddr_un* a, std::string* error) {
  *a = sockaddr_un{};
  a->sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(a->sun_path)) {
    *error = "control socket path '" + path + "' is empty or longer than " +
             std::to_string(sizeof(a->sun_path) - 1) + " bytes";
    return false;
  }
  std::memcpy(a->sun_path, path.c_str(), path.size() + 1);
  return true;
}

std::string_view trimmed(const char* data, std::size_t n) {
  std::string_view v(data, n);
  while (!v.empty() && (v.back() == '\n' || v.back() == '\r')) v.remove_suffix(1);
  return v;
}

}  // namespace

ControlSocket::~ControlSocket() {
  if (fd_ < 0) return;
  ::close(fd_);
  ::unlink(path_.c_str());
}

bool ControlSocket::open(const std::string& path, std::uint32_t uid, std::string* error) {
  sockaddr_un a{};
  if (!make_address(path, &a, error)) return false;
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    *error = std::string("control socket: socket(): ") + std::strerror(errno);
    return false;
  }
  const int one = 1;
  struct stat st {};
  // Only a leftover socket is replaced; any other file at the path is a configuration error.
  if (::lstat(path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      ::close(fd);
      *error = "control socket: '" + path + "' exists and is not a socket";
      return false;
    }
    ::unlink(path.c_str());
  }
  const mode_t old_mask = ::umask(0117);  // the file is created 0660
  const int bound = ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof(a));
  ::umask(old_mask);
  if (bound != 0 || ::setsockopt(fd, SOL_SOCKET, SO_PASSCRED, &one, sizeof(one)) != 0) {
    *error = "control socket: cannot bind '" + path + "': " + std::strerror(errno);
    ::close(fd);
    return false;
  }
  fd_ = fd;
  uid_ = uid;
  path_ = path;
  return true;
}

ControlCommands ControlSocket::poll() {
  ControlCommands out;
  if (fd_ < 0) return out;
  for (std::size_t i = 0; i < kMaxCommandsPerPoll; ++i) {
    char data[32];
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(ucred))];
    iovec io{data, sizeof(data)};
    msghdr m{};
    m.msg_iov = &io;
    m.msg_iovlen = 1;
    m.msg_control = control;
    m.msg_controllen = sizeof(control);
    const ssize_t n = ::recvmsg(fd_, &m, MSG_DONTWAIT);
    if (n < 0) break;  // EAGAIN: nothing more; any other error: try again next cycle
    bool authorised = false;
    for (cmsghdr* c = CMSG_FIRSTHDR(&m); c != nullptr; c = CMSG_NXTHDR(&m, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_CREDENTIALS &&
          c->cmsg_len == CMSG_LEN(sizeof(ucred))) {
        ucred cred{};
        std::memcpy(&cred, CMSG_DATA(c), sizeof(cred));
        authorised = cred.uid == uid_;
      }
    }
    if (!authorised) {
      ++counters_.refused_user;
      continue;
    }
    const std::string_view word =
        (m.msg_flags & MSG_TRUNC) != 0 ? std::string_view() : trimmed(data, static_cast<std::size_t>(n));
    if (word == "reset") {
      out.reset = true;
    } else if (word == "start") {
      out.start = true;
    } else {
      ++counters_.refused_command;
      continue;
    }
    ++counters_.accepted;
  }
  return out;
}

bool send_control_command(const std::string& path, const std::string& command,
                          std::string* error) {
  sockaddr_un a{};
  if (!make_address(path, &a, error)) return false;
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    *error = std::string("socket(): ") + std::strerror(errno);
    return false;
  }
  const ssize_t n = ::sendto(fd, command.data(), command.size(), 0,
                             reinterpret_cast<const sockaddr*>(&a), sizeof(a));
  const int err = errno;
  ::close(fd);
  if (n != static_cast<ssize_t>(command.size())) {
    *error = "cannot send to '" + path + "': " + std::strerror(err);
    return false;
  }
  return true;
}

}  // namespace hybridcell::safety::app
