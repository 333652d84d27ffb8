// The real page in headless Chromium: the display server serves it, a state is published, and the
// test reads back what the page shows (DOM text, colours, canvas pixels, sound and speech it
// requested) and saves a screenshot of each state.
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cdp_client.hpp"
#include "demo_states.hpp"
#include "hybridcell/display/display_server.hpp"
#include "hybridcell/model/manifest.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::display;
using test::Chromium;
using namespace std::chrono_literals;

namespace {

constexpr int kWidth = 1280;
constexpr int kHeight = 720;

std::filesystem::path screenshot_dir() {
  const char* env = std::getenv("HC_DISPLAY_SCREENSHOT_DIR");
  return env != nullptr ? env : HC_DISPLAY_SCREENSHOT_DIR;
}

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

TEST_GROUP(DisplayBrowser) {
  std::unique_ptr<DisplayServer> server;
  std::unique_ptr<Chromium> browser;
  std::vector<NamedState> states;

  void setup() override {
    DisplayServerConfig c;
    c.web_root = HC_DISPLAY_WEB_ROOT;
    const std::string manifest = HC_SOURCE_DIR "/data/jet_engine/manifest.json";
    hybridcell::model::Assembly assembly;
    std::string error;
    CHECK_TEXT(hybridcell::model::load_assembly(manifest, &assembly, &error), error.c_str());
    c.assembly = &assembly;
    c.log = [](std::string_view) {};
    server = std::make_unique<DisplayServer>(c);
    states = demo_states(manifest, *server);
    browser = std::make_unique<Chromium>(kWidth, kHeight);
    browser->navigate(server->url());
    CHECK_TRUE_TEXT(browser->wait_for("window.hcDisplay && hcDisplay.connected", 15s),
                    browser->log_tail().c_str());
  }
  void teardown() override {
    browser.reset();
    server.reset();
  }

  // Publishes the named demo state, waits until the page shows it (3D part included), reads the
  // page and saves its screenshot.
  nlohmann::json show(const std::string& name, bool save_screenshot = true) {
    const NamedState* named = nullptr;
    for (const auto& s : states) {
      if (s.name == name) named = &s;
    }
    CHECK_TRUE(named != nullptr);
    server->publish(named->state);
    const std::string text = nlohmann::json(named->state.instruction.text).dump();
    CHECK_TRUE_TEXT(
        browser->wait_for("hcDisplay.state && hcDisplay.state.instruction.text === " + text, 10s),
        ("page never showed " + name).c_str());
    const std::string part =
        nlohmann::json(named->state.part ? named->state.part->name : "").dump();
    CHECK_TRUE_TEXT(
        browser->wait_for("hcDisplay.view3d !== 'ready' || hcDisplay.partShown === " + part, 10s),
        "3D part never appeared");
    const int frames = browser->evaluate("hcDisplay.frames || 0").get<int>();
    browser->wait_for("(hcDisplay.frames || 0) > " + std::to_string(frames + 5), 5s);
    const auto page = browser->evaluate(kReadPage);
    if (save_screenshot) browser->screenshot(screenshot_dir() / ("display_" + name + ".png"));
    return page;
  }
};

static bool has(const nlohmann::json& list, const std::string& needle) {
  for (const auto& s : list) {
    if (s.get<std::string>().find(needle) != std::string::npos) return true;
  }
  return false;
}

TEST(DisplayBrowser, ShowsTheInstructionWithItsLookAlikeHintAndThePartIn3d) {
  const auto p = show("instruction");
  STRCMP_EQUAL("Step 9 of 22", p["step"].get<std::string>().c_str());
  STRCMP_EQUAL("Place FIRST COMPRESSOR on FRONT SHAFT",
               p["instruction"].get<std::string>().c_str());
  STRCMP_CONTAINS("Looks like SECOND COMPRESSOR", p["hint"].get<std::string>().c_str());
  STRCMP_CONTAINS("SECOND COMPRESSOR", p["label3d"].get<std::string>().c_str());
  STRCMP_EQUAL("RUN", p["mode"].get<std::string>().c_str());
  STRCMP_EQUAL("rgb(31, 157, 85)", p["modeColour"].get<std::string>().c_str());
  STRCMP_EQUAL("", p["banner"].get<std::string>().c_str());  // nothing to warn about
  CHECK_TRUE(has(p["spoken"], "Place FIRST COMPRESSOR on FRONT SHAFT"));
  STRCMP_EQUAL("ready", p["view3d"].get<std::string>().c_str());
  CHECK_TRUE_TEXT(p["partPixels"].get<int>() > 500, p.dump().c_str());  // the part is drawn
  CHECK_TRUE(p["humanPixels"].get<int>() > 200);
}

TEST(DisplayBrowser, ShowsAWrongPartAlarmInAFullWidthRedBannerWithToneAndSpeech) {
  show("instruction");
  const auto p = show("alarm");
  STRCMP_CONTAINS("WRONG PART: THIRD COMPRESSOR cannot go next",
                  p["banner"].get<std::string>().c_str());
  STRCMP_EQUAL("banner alarm", p["bannerClass"].get<std::string>().c_str());
  CHECK_TRUE(p["bannerWidth"].get<double>() >= kWidth - 1);
  STRCMP_CONTAINS("rgb(", p["bannerColour"].get<std::string>().c_str());
  CHECK_TRUE(has(p["alerts"], "ALARM: WRONG PART"));
  CHECK_TRUE(has(p["tones"], "alarm"));
  CHECK_TRUE(has(p["spoken"], "WRONG PART: THIRD COMPRESSOR cannot go next"));
  STRCMP_EQUAL("Pick up EXHAUST TURBINE", p["instruction"].get<std::string>().c_str());
}

TEST(DisplayBrowser, ShowsThePoseCorrectionTheHumanMustMake) {
  const auto p = show("pose_correction");
  STRCMP_CONTAINS("Stand FRONT SHAFT upright", p["correction"].get<std::string>().c_str());
  STRCMP_EQUAL("banner warning", p["bannerClass"].get<std::string>().c_str());
  STRCMP_CONTAINS("Robot waits", p["banner"].get<std::string>().c_str());
  STRCMP_EQUAL("SLOW", p["mode"].get<std::string>().c_str());
  CHECK_TRUE(has(p["spoken"], "Stand FRONT SHAFT upright"));
  CHECK_TRUE(has(p["tones"], "warning"));
}

TEST(DisplayBrowser, ShowsASafetyStopWithTheSeparationAndTheHumanAtTheRobot) {
  const auto p = show("safety_stop");
  STRCMP_EQUAL("STOP", p["mode"].get<std::string>().c_str());
  STRCMP_EQUAL("rgb(215, 38, 61)", p["modeColour"].get<std::string>().c_str());
  STRCMP_EQUAL("separation 0.21 m, needs 0.62 m", p["separation"].get<std::string>().c_str());
  STRCMP_CONTAINS("human inside the required separation", p["reason"].get<std::string>().c_str());
  STRCMP_CONTAINS("ROBOT STOPPED", p["banner"].get<std::string>().c_str());
  CHECK_TRUE(has(p["spoken"], "Robot stopped"));
  CHECK_TRUE(p["stoppedRobotPixels"].get<int>() > 200);  // the robot is drawn red in the top view
  CHECK_TRUE(p["humanPixels"].get<int>() > 200);
}

TEST(DisplayBrowser, SaysItIsNotConnectedWhenTheServerGoesAway) {
  show("instruction");
  server.reset();
  CHECK_TRUE(browser->wait_for(
      "!hcDisplay.connected && !document.body.classList.contains('online')", 10s));
  STRCMP_CONTAINS(
      "DISPLAY NOT CONNECTED",
      browser->evaluate("document.getElementById('offline').innerText").get<std::string>().c_str());
  STRCMP_EQUAL("flex",
               browser->evaluate("getComputedStyle(document.getElementById('offline')).display")
                   .get<std::string>()
                   .c_str());
}

TEST(DisplayBrowser, GetsARefusalWhenTheOperatorPressesAcknowledgeOnAReadOnlyDisplay) {
  browser->navigate(server->url() + "?controls");
  CHECK_TRUE(browser->wait_for("window.hcDisplay && hcDisplay.connected", 15s));
  show("alarm", false);
  CHECK_TRUE(browser->evaluate("!document.getElementById('controls').classList.contains('hidden')")
                 .get<bool>());
  browser->evaluate("document.getElementById('acknowledge').click(), true");
  CHECK_TRUE(browser->wait_for("hcDisplay.replies.length > 0", 5s));
  STRCMP_EQUAL("control_refused",
               browser->evaluate("hcDisplay.replies[0].type").get<std::string>().c_str());
  LONGS_EQUAL(1, server->counters().control_refused);
}
