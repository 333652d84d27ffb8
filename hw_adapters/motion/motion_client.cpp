#include "hybridcell/hw/motion_client.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>

namespace hybridcell::hw {
namespace {
using Clock = std::chrono::steady_clock;
int remaining_ms(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
  return left.count() < 0 ? 0 : static_cast<int>(left.count());
}
}  // namespace

const char* to_string(MotionStatusCode c) {
  switch (c) {
    case MotionStatusCode::kOk:
      return "ok";
    case MotionStatusCode::kTimeout:
      return "timeout";
    case MotionStatusCode::kDisconnected:
      return "disconnected";
    case MotionStatusCode::kBadMessage:
      return "bad message";
    case MotionStatusCode::kConnectFailed:
      return "connect failed";
  }
  return "?";
}

MotionClient::~MotionClient() { close(); }

void MotionClient::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  buffer_.clear();
}

MotionStatusCode MotionClient::connect(const std::string& host, std::uint16_t port,
                                       int timeout_ms) {
  close();
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1) {
    last_error_ = "not an IPv4 address: " + host;
    return MotionStatusCode::kConnectFailed;
  }
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    last_error_ = "socket failed";
    return MotionStatusCode::kConnectFailed;
  }
  int rc = ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
  if (rc != 0 && errno == EINPROGRESS) {
    pollfd p{fd_, POLLOUT, 0};
    int err = 0;
    socklen_t len = sizeof(err);
    rc = (::poll(&p, 1, timeout_ms) == 1 &&
          getsockopt(fd_, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err == 0)
             ? 0
             : -1;
  }
  if (rc != 0) {
    last_error_ = "cannot connect to " + host + ":" + std::to_string(port);
    close();
    return MotionStatusCode::kConnectFailed;
  }
  const int one = 1;
  setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  return MotionStatusCode::kOk;
}

MotionStatusCode MotionClient::send_line(const std::string& line) {
  if (fd_ < 0) return MotionStatusCode::kDisconnected;
  const std::string msg = line + "\n";
  std::size_t sent = 0;
  while (sent < msg.size()) {
    pollfd p{fd_, POLLOUT, 0};
    if (::poll(&p, 1, 1000) != 1) return MotionStatusCode::kTimeout;
    const ssize_t n = ::send(fd_, msg.data() + sent, msg.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) {
      if (n < 0 && errno == EAGAIN) continue;
      close();
      return MotionStatusCode::kDisconnected;
    }
    sent += static_cast<std::size_t>(n);
  }
  return MotionStatusCode::kOk;
}

MotionStatusCode MotionClient::send(const MotionJob& job) { return send_line(encode_job(job)); }

MotionStatusCode MotionClient::send_fault(const FaultRequest& f) {
  return send_line("<Fault kind=\"" + f.kind + "\" ms=\"" + std::to_string(f.ms) + "\"/>");
}

MotionStatusCode MotionClient::receive(int timeout_ms, MotionStatus* status) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    const std::size_t nl = message_length(buffer_);
    if (nl != std::string::npos) {
      const std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl < buffer_.size() && buffer_[nl] == '\n' ? nl + 1 : nl);
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank line
      MotionJob job;
      FaultRequest fault;
      if (parse_message(line, &job, status, &fault, &last_error_) == MessageKind::kStatus) {
        return MotionStatusCode::kOk;
      }
      if (last_error_.empty()) last_error_ = "unexpected message from controller";
      return MotionStatusCode::kBadMessage;
    }
    if (buffer_.size() > kMaxMessageBytes) {
      buffer_.clear();
      last_error_ = "status line longer than the message limit";
      return MotionStatusCode::kBadMessage;
    }
    if (fd_ < 0) return MotionStatusCode::kDisconnected;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, remaining_ms(deadline)) != 1) return MotionStatusCode::kTimeout;
    char buf[4096];
    const ssize_t n = ::recv(fd_, buf, sizeof(buf), 0);
    if (n <= 0) {
      if (n < 0 && errno == EAGAIN) continue;
      close();
      return MotionStatusCode::kDisconnected;
    }
    buffer_.append(buf, static_cast<std::size_t>(n));
  }
}

MotionStatusCode MotionClient::wait_final(std::uint32_t job_id, int timeout_ms,
                                          MotionStatus* status) {
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    const int left = remaining_ms(deadline);
    if (left == 0) return MotionStatusCode::kTimeout;
    const MotionStatusCode c = receive(left, status);
    if (c == MotionStatusCode::kBadMessage) continue;
    if (c != MotionStatusCode::kOk) return c;
    if (status->job_id == job_id &&
        (status->state == JobState::kDone || status->state == JobState::kAborted ||
         status->state == JobState::kRejected)) {
      return MotionStatusCode::kOk;
    }
  }
}

}  // namespace hybridcell::hw
