// Small blocking clients for the display tests: HTTP GET, raw bytes, and a WebSocket client whose
// receive waits at most a given time. Each runs its own io_context; not thread-safe.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

namespace hybridcell::display::test {

struct HttpReply {
  unsigned status = 0;  // 0 = no reply (connection failed or closed first)
  std::string body;
  std::map<std::string, std::string> headers;  // lower-case names
};

HttpReply http_get(std::uint16_t port, const std::string& target,
                   const std::string& method = "GET");

// Sends `bytes` as they are, then returns everything the server sent until it closed the
// connection or `timeout` passed.
std::string raw_exchange(std::uint16_t port, const std::string& bytes,
                         std::chrono::milliseconds timeout = std::chrono::milliseconds(3000));

class WsClient {
 public:
  // Throws std::runtime_error when the handshake fails (the message names the HTTP status).
  WsClient(std::uint16_t port, const std::string& target, const std::string& origin = "");
  ~WsClient();
  void send(const std::string& text);
  // nullopt when nothing arrived in time (the connection stays usable: the read goes on in the
  // next call) or the connection closed (closed() is then true).
  std::optional<std::string> receive(std::chrono::milliseconds timeout);
  [[nodiscard]] bool closed() const { return closed_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool closed_ = false;
};

}  // namespace hybridcell::display::test
