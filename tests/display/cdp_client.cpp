#include "cdp_client.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

namespace hybridcell::display::test {
namespace {

using namespace std::chrono_literals;

std::string base64_decode(const std::string& in) {
  std::string out;
  unsigned value = 0;
  int bits = 0;
  for (char c : in) {
    int d = -1;
    if (c >= 'A' && c <= 'Z')
      d = c - 'A';
    else if (c >= 'a' && c <= 'z')
      d = c - 'a' + 26;
    else if (c >= '0' && c <= '9')
      d = c - '0' + 52;
    else if (c == '+')
      d = 62;
    else if (c == '/')
      d = 63;
    if (d < 0) continue;  // '=' padding and line breaks
    value = (value << 6) | static_cast<unsigned>(d);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((value >> bits) & 0xffu));
    }
  }
  return out;
}

}  // namespace

Chromium::Chromium(int width, int height, bool autoplay) {
  const char* env = std::getenv("HC_CHROMIUM");
  const std::string exe = env != nullptr ? env : "/usr/bin/chromium";
  if (access(exe.c_str(), X_OK) != 0) {
    throw std::runtime_error("no chromium at " + exe +
                             " (install Debian's chromium, or set HC_CHROMIUM)");
  }
  char tmpl[] = "/tmp/hc_display_chromium_XXXXXX";
  if (mkdtemp(tmpl) == nullptr)
    throw std::runtime_error("cannot create a chromium profile directory");
  profile_ = tmpl;
  std::vector<std::string> args = {
      exe, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
      "--disable-component-update", "--disable-sync", "--no-first-run",
      "--no-default-browser-check", "--user-data-dir=" + profile_.string(),
      "--remote-debugging-port=0",
      "--window-size=" + std::to_string(width) + "," + std::to_string(height),
      // Software WebGL for three.js.
      "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--hide-scrollbars"};
  // Sound without a user gesture, as the cell's kiosk browser is started (docs/display.md).
  if (autoplay) args.emplace_back("--autoplay-policy=no-user-gesture-required");
  args.emplace_back("about:blank");
  const std::string log = (profile_ / "chromium.log").string();
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    setpgid(0, 0);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
    }
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  setpgid(pid_, pid_);
  // Chromium writes the port it chose into the profile once DevTools listens.
  std::uint16_t port = 0;
  for (int i = 0; i < 600 && port == 0; ++i) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      throw std::runtime_error("chromium exited during start: " + log_tail());
    }
    std::ifstream in(profile_ / "DevToolsActivePort");
    unsigned p = 0;
    if (in >> p && p > 0 && p < 65536) port = static_cast<std::uint16_t>(p);
    if (port == 0) std::this_thread::sleep_for(50ms);
  }
  if (port == 0)
    throw std::runtime_error("chromium opened no DevTools port in 30 s: " + log_tail());
  std::string page_path;
  for (int i = 0; i < 100 && page_path.empty(); ++i) {
    const auto list = http_get(port, "/json/list");
    const auto targets = nlohmann::json::parse(list.body, nullptr, false);
    if (targets.is_array()) {
      for (const auto& t : targets) {
        if (t.value("type", "") == "page") {
          const auto url = t.value("webSocketDebuggerUrl", "");
          const auto at = url.find("/devtools/");
          if (at != std::string::npos) page_path = url.substr(at);
        }
      }
    }
    if (page_path.empty()) std::this_thread::sleep_for(100ms);
  }
  if (page_path.empty()) throw std::runtime_error("chromium shows no page target");
  page_ = std::make_unique<WsClient>(port, page_path);
  call("Emulation.setDeviceMetricsOverride",
       {{"width", width}, {"height", height}, {"deviceScaleFactor", 1}, {"mobile", false}});
}

Chromium::~Chromium() {
  page_.reset();
  if (pid_ > 0) {
    kill(-pid_, SIGTERM);
    int status = 0;
    bool reaped = false;
    for (int i = 0; i < 100 && !reaped; ++i) {
      reaped = waitpid(pid_, &status, WNOHANG) == pid_;
      if (!reaped) std::this_thread::sleep_for(20ms);
    }
    if (!reaped) {
      kill(-pid_, SIGKILL);
      waitpid(pid_, &status, 0);
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(profile_, ec);
}

nlohmann::json Chromium::call(const std::string& method, const nlohmann::json& params,
                              std::chrono::milliseconds timeout) {
  const int id = next_id_++;
  page_->send(nlohmann::json{{"id", id}, {"method", method}, {"params", params}}.dump());
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    const auto text = page_->receive(std::max(left, 1ms));
    if (!text) break;
    const auto msg = nlohmann::json::parse(*text, nullptr, false);
    if (!msg.is_object() || !msg.contains("id") || msg["id"] != id)
      continue;  // events, other replies
    if (msg.contains("error")) throw std::runtime_error(method + " failed: " + msg["error"].dump());
    return msg.value("result", nlohmann::json::object());
  }
  throw std::runtime_error(method + ": no answer from chromium in time");
}

void Chromium::navigate(const std::string& url) { call("Page.navigate", {{"url", url}}); }

nlohmann::json Chromium::evaluate(const std::string& expression) {
  const auto r = call("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}});
  if (r.contains("exceptionDetails"))
    throw std::runtime_error("page threw on: " + expression + ": " + r["exceptionDetails"].dump());
  return r["result"].value("value", nlohmann::json());
}

bool Chromium::wait_for(const std::string& expression, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (evaluate("!!(" + expression + ")") == true) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

void Chromium::tap(int x, int y) {
  for (const char* type : {"mousePressed", "mouseReleased"}) {
    call("Input.dispatchMouseEvent",
         {{"type", type}, {"x", x}, {"y", y}, {"button", "left"}, {"clickCount", 1}});
  }
}

void Chromium::screenshot(const std::filesystem::path& png) {
  const auto r = call("Page.captureScreenshot", {{"format", "png"}}, 20s);
  std::filesystem::create_directories(png.parent_path());
  std::ofstream(png, std::ios::binary) << base64_decode(r.value("data", ""));
}

std::string Chromium::log_tail() const {
  std::ifstream in(profile_ / "chromium.log");
  std::stringstream ss;
  ss << in.rdbuf();
  const auto s = ss.str();
  return s.size() > 2000 ? s.substr(s.size() - 2000) : s;
}

}  // namespace hybridcell::display::test
