#include "browser_page.hpp"

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>

#include "hybridcell/model/manifest.hpp"

namespace hybridcell::display::test {
namespace {

using namespace std::chrono_literals;

// What the page shows, read in one round trip.
const char* const kReadPage = R"JS((() => {
  const el = (id) => document.getElementById(id);
  const visible = (id) => !el(id).classList.contains('hidden') && getComputedStyle(el(id)).display !== 'none';
  const count = (canvas, test) => {
    const c = document.createElement('canvas');
    c.width = canvas.width; c.height = canvas.height;
    const g = c.getContext('2d');
    g.drawImage(canvas, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (test(d[i], d[i + 1], d[i + 2])) n++;
    return n;
  };
  const gl = document.querySelector('#view3d canvas');
  return {
    step: el('step').textContent,
    instruction: el('instruction-text').textContent,
    part: el('part-name').textContent,
    hint: visible('look-alike-hint') ? el('look-alike-hint').textContent : '',
    label3d: visible('view3d-label') ? el('view3d-label').textContent : '',
    banner: visible('banner') ? el('banner').textContent : '',
    bannerClass: el('banner').className,
    bannerColour: getComputedStyle(el('banner')).backgroundColor,
    bannerWidth: el('banner').getBoundingClientRect().width,
    mode: el('safety-mode').textContent,
    modeColour: getComputedStyle(el('safety-mode')).backgroundColor,
    separation: el('separation').textContent,
    reason: el('safety-reason').textContent,
    speed: el('safety-speed').textContent,
    done: visible('done') ? el('done').textContent : '',
    tapToStart: visible('tap-to-start'),
    offline: getComputedStyle(el('offline')).display !== 'none',
    connection: el('connection').textContent,
    correction: visible('pose-correction') ? el('pose-correction-text').textContent : '',
    alerts: [...document.querySelectorAll('#alerts li')].map((li) => li.textContent),
    spoken: hcDisplay.spoken, tones: hcDisplay.tones, view3d: hcDisplay.view3d,
    humanPixels: count(el('topview'), (r, g, b) => b > 150 && r < 140 && g > 80),
    stoppedRobotPixels: count(el('topview'), (r, g, b) => r > 180 && g < 80 && b < 90),
    partPixels: gl ? count(gl, (r, g, b) => (b > 150 && r < 120) || (r > 180 && g > 100 && b < 60)) : -1,
    online: document.body.classList.contains('online'),
  };
})())JS";

}  // namespace

struct BrowserPage::Delivered {
  mutable std::mutex mutex;
  std::vector<ControlAction> actions;
};

BrowserPage::BrowserPage(const BrowserPageOptions& options)
    : delivered_(std::make_unique<Delivered>()) {
  DisplayServerConfig c;
  c.web_root = HC_DISPLAY_WEB_ROOT;
  const std::string manifest = HC_SOURCE_DIR "/data/jet_engine/manifest.json";
  model::Assembly assembly;
  std::string error;
  if (!model::load_assembly(manifest, &assembly, &error)) throw std::runtime_error(error);
  c.assembly = &assembly;
  c.allow_control = options.allow_control;
  c.log = [](std::string_view) {};
  c.on_control = [d = delivered_.get()](const ControlAction& a) {
    std::lock_guard lock(d->mutex);
    d->actions.push_back(a);
  };
  server = std::make_unique<DisplayServer>(c);
  states_ = demo_states(manifest, *server);
  browser = std::make_unique<Chromium>(kPageWidth, kPageHeight, options.autoplay);
  browser->navigate(server->url() + options.query);
  if (!browser->wait_for("window.hcDisplay && hcDisplay.connected", 15s)) {
    throw std::runtime_error("the page never connected: " + browser->log_tail());
  }
}

BrowserPage::~BrowserPage() {
  browser.reset();
  server.reset();
}

const DisplayState& BrowserPage::state(const std::string& name) const {
  for (const auto& s : states_) {
    if (s.name == name) return s.state;
  }
  throw std::runtime_error("no demo state named " + name);
}

std::vector<ControlAction> BrowserPage::actions() const {
  std::lock_guard lock(delivered_->mutex);
  return delivered_->actions;
}

nlohmann::json BrowserPage::show(const std::string& name, bool save_screenshot) {
  return show(state(name), save_screenshot ? name : std::string());
}

nlohmann::json BrowserPage::show(const DisplayState& s, const std::string& name) {
  server->publish(s);
  const std::string text = nlohmann::json(s.instruction.text).dump();
  if (!browser->wait_for("hcDisplay.state && hcDisplay.state.instruction.text === " + text, 10s)) {
    throw std::runtime_error("page never showed " + text);
  }
  const std::string part = nlohmann::json(s.part ? s.part->name : "").dump();
  if (!browser->wait_for("hcDisplay.view3d !== 'ready' || hcDisplay.partShown === " + part, 10s)) {
    throw std::runtime_error("3D part never appeared for " + text);
  }
  const int frames = browser->evaluate("hcDisplay.frames || 0").get<int>();
  browser->wait_for("(hcDisplay.frames || 0) > " + std::to_string(frames + 5), 5s);
  auto page = browser->evaluate(kReadPage);
  if (!name.empty()) browser->screenshot(screenshot_dir() / ("display_" + name + ".png"));
  return page;
}

std::filesystem::path screenshot_dir() {
  const char* env = std::getenv("HC_DISPLAY_SCREENSHOT_DIR");
  return env != nullptr ? env : HC_DISPLAY_SCREENSHOT_DIR;
}

bool has(const nlohmann::json& list, const std::string& needle) {
  for (const auto& s : list) {
    if (s.get<std::string>().find(needle) != std::string::npos) return true;
  }
  return false;
}

}  // namespace hybridcell::display::test
