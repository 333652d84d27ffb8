#include "hybridcell/world/scan_server.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sstream>

namespace hybridcell::world {
namespace {

constexpr int kPollMs = 100;  // how often a blocked thread looks at the stop flag

// Sends all of `data`; false when the peer is gone or stop was requested.
bool send_all(int fd, const char* data, std::size_t size, const std::atomic<bool>& stop) {
  while (size > 0) {
    pollfd p{fd, POLLOUT, 0};
    const int r = ::poll(&p, 1, kPollMs);
    if (stop) return false;
    if (r < 0 && errno != EINTR) return false;
    if (r <= 0) continue;
    const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) return false;
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

bool send_text(int fd, const std::string& s, const std::atomic<bool>& stop) {
  return send_all(fd, s.data(), s.size(), stop);
}

std::string printable(const std::string& s) {
  std::string out;
  for (char c : s.substr(0, 60)) out += (c >= 32 && c < 127 && c != '"') ? c : '?';
  return out;
}

}  // namespace

bool parse_scan_request(const std::string& line, std::string* cp, int* frames, std::string* error) {
  std::istringstream in(line);
  std::string verb, which, count, extra;
  in >> verb >> which >> count;
  if (verb != "SCAN") {
    *error = "unknown request \"" + printable(line) + "\" (expected SCAN <cp1|cp2> <frames>)";
    return false;
  }
  if (which != "cp1" && which != "cp2") {
    *error = "unknown control point \"" + printable(which) + "\" (cp1 or cp2)";
    return false;
  }
  char* end = nullptr;
  const long n = std::strtol(count.c_str(), &end, 10);
  if (count.empty() || *end != '\0' || n < 1 || n > kMaxScanFrames) {
    *error = "frames must be an integer 1.." + std::to_string(kMaxScanFrames) + ", got \"" + printable(count) + "\"";
    return false;
  }
  if (in >> extra) {
    *error = "trailing text after the frame count";
    return false;
  }
  *cp = which;
  *frames = static_cast<int>(n);
  return true;
}

ScanServer::ScanServer(ScanRenderer renderer, std::function<void(const std::string&)> log)
    : renderer_(std::move(renderer)), log_(std::move(log)) {}

ScanServer::~ScanServer() { stop(); }

bool ScanServer::start(const std::string& address, std::uint16_t port, std::string* error) {
  listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
  if (listen_fd_ < 0) {
    *error = std::string("socket: ") + std::strerror(errno);
    return false;
  }
  const int one = 1;
  ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (::inet_pton(AF_INET, address.c_str(), &a.sin_addr) != 1) {
    *error = "scan server: bad IPv4 address " + address;
    ::close(listen_fd_);
    listen_fd_ = -1;
    return false;
  }
  if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(listen_fd_, 8) != 0) {
    *error = "scan server: cannot listen on " + address + ":" + std::to_string(port) + ": " + std::strerror(errno);
    ::close(listen_fd_);
    listen_fd_ = -1;
    return false;
  }
  socklen_t len = sizeof a;
  ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
  port_ = ntohs(a.sin_port);
  acceptor_ = std::thread([this] { accept_loop(); });
  return true;
}

void ScanServer::stop() {
  stop_ = true;
  if (acceptor_.joinable()) acceptor_.join();
  for (Client& c : clients_list_) c.thread.join();
  clients_list_.clear();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  listen_fd_ = -1;
}

void ScanServer::accept_loop() {
  while (!stop_) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, kPollMs) <= 0) continue;
    const int fd = ::accept(listen_fd_, nullptr, nullptr);
    if (fd < 0) continue;
    if (clients_ >= kMaxClients) {
      send_text(fd, "ERR busy: at most " + std::to_string(kMaxClients) + " clients\n", stop_);
      ::close(fd);
      ++errors_;
      continue;
    }
    // Finished clients are joined here, so a client that reconnects per scan costs nothing.
    for (auto it = clients_list_.begin(); it != clients_list_.end();) {
      if (*it->done) {
        it->thread.join();
        it = clients_list_.erase(it);
      } else {
        ++it;
      }
    }
    ++clients_;
    auto done = std::make_shared<std::atomic<bool>>(false);
    clients_list_.push_back({std::thread([this, fd, done] {
                               serve(fd);
                               ::close(fd);
                               --clients_;
                               *done = true;
                             }),
                             done});
  }
}

void ScanServer::serve(int fd) {
  std::string buffer;
  char chunk[512];
  while (!stop_) {
    const std::size_t nl = buffer.find('\n');
    if (nl == std::string::npos) {
      if (buffer.size() > kMaxRequestLine) {
        ++errors_;
        send_text(fd, "ERR request line longer than " + std::to_string(kMaxRequestLine) + " bytes\n", stop_);
        log_("scan_refused reason=line_too_long");
        return;
      }
      pollfd p{fd, POLLIN, 0};
      const int r = ::poll(&p, 1, kPollMs);
      if (r <= 0) continue;
      const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
      if (n <= 0) return;  // peer closed
      buffer.append(chunk, static_cast<std::size_t>(n));
      continue;
    }
    std::string line = buffer.substr(0, nl);
    buffer.erase(0, nl + 1);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    ++requests_;
    std::string cp, error;
    int frames = 0;
    std::vector<ScanFrame> out;
    if (!parse_scan_request(line, &cp, &frames, &error) || !renderer_(cp, frames, &out, &error)) {
      ++errors_;
      std::string quoted = error;
      for (char& ch : quoted) ch = ch == '"' ? '\'' : ch;
      log_("scan_refused reason=\"" + quoted + "\"");
      if (!send_text(fd, "ERR " + error + "\n", stop_)) return;
      continue;
    }
    if (!send_text(fd, "OK " + std::to_string(out.size()) + "\n", stop_)) return;
    for (const ScanFrame& f : out) {
      if (!send_text(fd, "PCD " + std::to_string(f.pcd.size()) + "\n", stop_)) return;
      if (!send_all(fd, f.pcd.data(), f.pcd.size(), stop_)) return;
    }
    log_("scan cp=" + cp + " frames=" + std::to_string(frames) + " points=" + std::to_string(out.empty() ? 0 : out[0].points));
  }
}

}  // namespace hybridcell::world
