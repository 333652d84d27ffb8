// The display's browser-test bench: a DisplayServer with the jet-engine demo states (demo_states)
// and the real page in headless Chromium, with one call to show a named state and read back what
// the page shows. Used by the browser suites; not thread-safe.
#pragma once

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cdp_client.hpp"
#include "demo_states.hpp"
#include "hybridcell/display/display_server.hpp"

namespace hybridcell::display::test {

inline constexpr int kPageWidth = 1280;
inline constexpr int kPageHeight = 720;

struct BrowserPageOptions {
  bool allow_control = false;  // DisplayServerConfig::allow_control
  bool autoplay = true;        // Chromium's autoplay flag (see Chromium)
  std::string query;           // appended to the page URL, e.g. "?controls"
};

class BrowserPage {
 public:
  // Starts the server and Chromium, opens the page and waits (15 s) until it is connected.
  // Throws std::runtime_error naming what did not come up.
  explicit BrowserPage(const BrowserPageOptions& options = {});
  ~BrowserPage();

  // Publishes the named demo state, waits until the page shows it (3D part included), reads the
  // page (kReadPage's fields) and saves its screenshot as display_<name>.png unless told not to.
  nlohmann::json show(const std::string& name, bool save_screenshot = true);
  // The same for any state; `screenshot_name` empty: no screenshot.
  nlohmann::json show(const DisplayState& s, const std::string& screenshot_name);
  [[nodiscard]] const DisplayState& state(const std::string& name) const;
  // Control actions the server delivered (allow_control only), oldest first; thread-safe.
  [[nodiscard]] std::vector<ControlAction> actions() const;

  std::unique_ptr<DisplayServer> server;
  std::unique_ptr<Chromium> browser;

 private:
  struct Delivered;
  std::unique_ptr<Delivered> delivered_;
  std::vector<NamedState> states_;
};

// Where screenshots go: $HC_DISPLAY_SCREENSHOT_DIR, else build/display_screenshots.
[[nodiscard]] std::filesystem::path screenshot_dir();

// True when one of the strings in the JSON array `list` contains `needle`.
[[nodiscard]] bool has(const nlohmann::json& list, const std::string& needle);

}  // namespace hybridcell::display::test
