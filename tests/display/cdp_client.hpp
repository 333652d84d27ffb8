// Headless Chromium driven over the DevTools protocol, for the display's browser tests.
// Launches /usr/bin/chromium (or $HC_CHROMIUM) with a fresh profile in its own process group,
// connects to its page target and offers the few calls the tests need. Not thread-safe.
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>

#include <sys/types.h>

#include <nlohmann/json.hpp>

#include "net_client.hpp"

namespace hybridcell::display::test {

class Chromium {
 public:
  // Throws std::runtime_error naming the problem (no chromium binary, it exited, no DevTools port).
  // `autoplay`: start with --autoplay-policy=no-user-gesture-required (sound without a touch, as
  // a kiosk would); false: the browser's default policy, which blocks sound until a gesture.
  Chromium(int width, int height, bool autoplay = true);
  ~Chromium();  // SIGTERM then SIGKILL to its process group; removes the profile
  Chromium(const Chromium&) = delete;
  Chromium& operator=(const Chromium&) = delete;

  // One DevTools command; throws on a protocol error or when no answer comes within `timeout`.
  nlohmann::json call(const std::string& method,
                      const nlohmann::json& params = nlohmann::json::object(),
                      std::chrono::milliseconds timeout = std::chrono::seconds(10));
  void navigate(const std::string& url);
  // Value of a JavaScript expression in the page (must be JSON-serialisable).
  nlohmann::json evaluate(const std::string& expression);
  // Polls the expression every 50 ms until it is true; false after `timeout`.
  bool wait_for(const std::string& expression, std::chrono::milliseconds timeout);
  // A real mouse press and release at page pixel (x, y), as a touch would give: unlike a
  // script's click() it counts as a user gesture.
  void tap(int x, int y);
  void screenshot(const std::filesystem::path& png);
  [[nodiscard]] std::string log_tail() const;  // chromium's own stderr, for failure messages

 private:
  pid_t pid_ = -1;
  std::filesystem::path profile_;
  std::unique_ptr<WsClient> page_;
  int next_id_ = 1;
};

}  // namespace hybridcell::display::test
