#include "scan_client.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>

namespace hybridcell::cell {
namespace {

class Connection {
 public:
  ~Connection() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool open(const std::string& host, unsigned port, std::string* error) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    if (fd_ < 0 || inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1 ||
        ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      *error = "cannot connect to the scan server " + host + ":" + std::to_string(port);
      return false;
    }
    return true;
  }
  bool write_all(const std::string& s) {
    std::size_t off = 0;
    while (off < s.size()) {
      const ssize_t n = ::send(fd_, s.data() + off, s.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return false;
      off += static_cast<std::size_t>(n);
    }
    return true;
  }
  // Reads until `buffer_` holds `want` bytes or the deadline passes.
  bool fill(std::size_t want, std::chrono::steady_clock::time_point deadline) {
    char chunk[65536];
    while (buffer_.size() < want) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return false;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return false;
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n <= 0) return false;
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
    return true;
  }
  bool line(std::string* out, std::chrono::steady_clock::time_point deadline) {
    for (;;) {
      const auto nl = buffer_.find('\n');
      if (nl != std::string::npos) {
        *out = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        return true;
      }
      if (buffer_.size() > 4096 || !fill(buffer_.size() + 1, deadline)) return false;
    }
  }
  std::string take(std::size_t n) {
    std::string out = buffer_.substr(0, n);
    buffer_.erase(0, n);
    return out;
  }

 private:
  int fd_ = -1;
  std::string buffer_;
};

bool parse_count(const std::string& s, std::size_t max, std::size_t* out) {
  if (s.empty() || s.size() > 12) return false;
  std::size_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::size_t>(c - '0');
  }
  *out = v;
  return v <= max;
}

}  // namespace

ScanResult request_scan(const std::string& host, unsigned port, const std::string& cp, int frames, int timeout_ms,
                        const std::string& temp_dir) {
  ScanResult r;
  const std::string where = cp + " scan from " + host + ":" + std::to_string(port);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  Connection c;
  if (!c.open(host, port, &r.error)) return r;
  if (!c.write_all("SCAN " + cp + " " + std::to_string(frames) + "\n")) {
    r.error = where + ": the request could not be sent";
    return r;
  }
  std::string l;
  if (!c.line(&l, deadline)) {
    r.error = where + ": no answer within " + std::to_string(timeout_ms) + " ms";
    return r;
  }
  if (l.rfind("ERR", 0) == 0) {
    r.error = where + ": the server refused: " + l.substr(l.size() > 4 ? 4 : l.size());
    return r;
  }
  std::size_t n = 0;
  if (l.rfind("OK ", 0) != 0 || !parse_count(l.substr(3), kMaxFramesPerAnswer, &n) || n == 0) {
    r.error = where + ": malformed answer \"" + l.substr(0, 80) + "\"";
    return r;
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t bytes = 0;
    if (!c.line(&l, deadline) || l.rfind("PCD ", 0) != 0 || !parse_count(l.substr(4), kMaxPcdBytes, &bytes)) {
      r.error = where + ": frame " + std::to_string(i) + ": expected \"PCD <bytes>\" (at most " +
                std::to_string(kMaxPcdBytes) + "), got \"" + l.substr(0, 80) + "\"";
      return r;
    }
    if (!c.fill(bytes, deadline)) {
      r.error = where + ": frame " + std::to_string(i) + ": connection ended before " + std::to_string(bytes) + " bytes";
      return r;
    }
    // PCL's reader takes a file: the frame goes through a private temporary file.
    const std::string path = temp_dir + "/scan-" + cp + "-" + std::to_string(i) + ".pcd";
    {
      std::ofstream out(path, std::ios::binary | std::ios::trunc);
      const std::string data = c.take(bytes);
      out.write(data.data(), static_cast<std::streamsize>(data.size()));
      if (!out) {
        r.error = where + ": cannot write " + path;
        return r;
      }
    }
    parts::ScanFile f = parts::load_scan(path);
    std::remove(path.c_str());
    if (!f.ok()) {
      r.error = where + ": frame " + std::to_string(i) + ": " + f.error;
      return r;
    }
    r.frames.push_back(std::move(f));
  }
  return r;
}

}  // namespace hybridcell::cell
