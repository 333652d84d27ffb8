// The simulated worker's eyes on the operator display: a WebSocket client (Boost.Beast) on its
// own thread that connects to the display's /ws, parses every state message into a
// DisplayView and keeps the latest good one. It reconnects (every 0.5 s) when the display is
// not up yet or goes away, as the page itself does. A malformed message is counted and logged
// (throttled by the caller's log) and the last good view stays.
//
// latest() is thread-safe. The destructor closes the connection and joins the thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "hybridcell/world/display_view.hpp"

namespace hybridcell::world {

struct WsUrl {
  std::string host;
  std::uint16_t port = 0;
  std::string path = "/ws";
};

// "ws://HOST:PORT[/path]" (path defaults to /ws). False for anything else.
[[nodiscard]] bool parse_ws_url(const std::string& url, WsUrl* out);

class DisplayClient {
 public:
  DisplayClient(WsUrl url, std::function<void(const std::string&)> log);
  ~DisplayClient();
  DisplayClient(const DisplayClient&) = delete;
  DisplayClient& operator=(const DisplayClient&) = delete;

  // The newest good view and how many good messages arrived so far (0: none yet).
  [[nodiscard]] std::optional<DisplayView> latest(std::uint64_t* count = nullptr) const;
  // Queues a text message for the display (a control message: acknowledge = "Done"). Sent on
  // the client's thread within ~0.2 s while connected; dropped when not connected.
  void send(const std::string& text);
  [[nodiscard]] std::uint64_t malformed() const { return malformed_; }
  [[nodiscard]] bool connected() const { return connected_; }

 private:
  struct Impl;
  void run();

  WsUrl url_;
  std::function<void(const std::string&)> log_;
  std::unique_ptr<Impl> impl_;
  mutable std::mutex mutex_;
  std::optional<DisplayView> latest_;
  std::vector<std::string> outbox_;
  std::uint64_t count_ = 0;
  std::atomic<std::uint64_t> malformed_{0};
  std::atomic<bool> connected_{false}, stop_{false};
  std::thread thread_;
};

}  // namespace hybridcell::world
