// What the person at the cell does on the real page (headless Chromium, browser_page.hpp): confirm
// their own step with the large "Done" button or Acknowledge, turn the sound on with the one tap
// the browser insists on, and still read the end of the run after planner_host has exited.
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "browser_page.hpp"
#include "hybridcell/display/safety_view.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::display;
using test::BrowserPage;
using test::BrowserPageOptions;
namespace protocol = hybridcell::protocol;
using namespace std::chrono_literals;

namespace {

BrowserPageOptions with_control(const std::string& query) {
  BrowserPageOptions o;
  o.allow_control = true;
  o.query = query;
  return o;
}

// Centre of an element in page pixels, for a real tap.
std::pair<int, int> centre_of(BrowserPage& page, const std::string& id) {
  const auto r = page.browser->evaluate("(() => { const b = document.getElementById('" + id +
                                        "').getBoundingClientRect();"
                                        " return [b.x + b.width / 2, b.y + b.height / 2]; })()");
  return {static_cast<int>(r[0].get<double>()), static_cast<int>(r[1].get<double>())};
}

bool delivered(const BrowserPage& page, const std::string& id) {
  for (const auto& a : page.actions()) {
    if (a.kind == ControlKind::kAcknowledge && a.alert_id == id) return true;
  }
  return false;
}

bool wait_delivered(const BrowserPage& page, const std::string& id) {
  for (int i = 0; i < 100; ++i) {
    if (delivered(page, id)) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

}  // namespace

TEST_GROUP(DisplayOperator){};

TEST(DisplayOperator, ConfirmsTheCurrentStepWhenTheWorkerTapsTheLargeDoneButton) {
  BrowserPage page(with_control(""));
  const auto p = page.show("human_step");
  STRCMP_CONTAINS("Done", p["done"].get<std::string>().c_str());
  const auto [x, y] = centre_of(page, "done");
  CHECK_TRUE(
      page.browser->evaluate("document.getElementById('done').getBoundingClientRect().height")
          .get<double>() >= 60);  // large enough to hit with a gloved hand
  page.browser->tap(x, y);
  CHECK_TRUE_TEXT(wait_delivered(page, "finish-8-0"), "the step's confirm_id never arrived");
  // Sent once; the button waits for the cell to move on instead of confirming twice.
  CHECK_TRUE(page.browser->wait_for("document.getElementById('done').disabled", 5s));
  LONGS_EQUAL(1, page.actions().size());
  // Steps without a confirmation show no button.
  STRCMP_EQUAL("", page.show("instruction", false)["done"].get<std::string>().c_str());
}

TEST(DisplayOperator, AcknowledgeConfirmsTheStepEvenWhenNoAlertIsShown) {
  BrowserPage page(with_control("?controls"));
  page.show("human_step", false);
  page.browser->evaluate("document.getElementById('acknowledge').click(), true");
  CHECK_TRUE_TEXT(wait_delivered(page, "finish-8-0"), "Acknowledge sent no confirm_id");
}

TEST(DisplayOperator, AcknowledgeConfirmsTheStepRatherThanAnAlarmShownWithIt) {
  BrowserPage page(with_control("?controls"));
  DisplayState s = page.state("human_step");
  s.alerts = {{Severity::kAlarm, "cp1-wrong-part-19", "WRONG PART: put it back"}};
  page.show(s, "");
  page.browser->evaluate("document.getElementById('acknowledge').click(), true");
  CHECK_TRUE(wait_delivered(page, "finish-8-0"));
  CHECK_FALSE(delivered(page, "cp1-wrong-part-19"));
}

TEST(DisplayOperator, AsksForATapBeforeItCanSoundAndSpeaksAfterTheTap) {
  BrowserPageOptions o;
  o.autoplay = false;
  BrowserPage page(o);
  auto p = page.show("instruction", false);
  CHECK_TRUE_TEXT(p["tapToStart"].get<bool>(), p.dump().c_str());
  STRCMP_EQUAL("blocked", page.browser->evaluate("hcDisplay.sound").get<std::string>().c_str());
  // What the browser does to speech before the tap: it refuses it.
  CHECK_TRUE_TEXT(
      page.browser->wait_for("hcDisplay.speechResults.includes('error:not-allowed')", 10s),
      page.browser->evaluate("hcDisplay.speechResults").dump().c_str());
  page.browser->screenshot(test::screenshot_dir() / "display_tap_to_start.png");
  CHECK_EQUAL(0, page.browser->evaluate("hcDisplay.tonesPlayed || 0").get<int>());
  const int before = page.browser->evaluate("hcDisplay.speechResults.length").get<int>();
  const auto [x, y] = centre_of(page, "tap-to-start");
  page.browser->tap(x, y);
  CHECK_TRUE(page.browser->wait_for("hcDisplay.sound === 'running'", 10s));
  p = page.show("safety_stop", false);
  CHECK_FALSE(p["tapToStart"].get<bool>());
  // The stop's tones play on the running context, and speech is no longer refused: "Sound on"
  // and the stop's words reach the speech engine ("end", or "synthesis-failed" on a machine
  // without a voice, as this headless one).
  CHECK_TRUE(page.browser->wait_for("hcDisplay.tonesPlayed > 0", 10s));
  CHECK_TRUE(page.browser->wait_for(
      "hcDisplay.speechResults.length >= " + std::to_string(before + 2), 10s));
  const auto results =
      page.browser->evaluate("hcDisplay.speechResults.slice(" + std::to_string(before) + ")");
  for (const auto& r : results) {
    CHECK_TEXT(r.get<std::string>() != "error:not-allowed", results.dump().c_str());
  }
}

TEST(DisplayOperator, KeepsTheFinalStateMarkedRunFinishedWhenTheCellStopsAfterTheAssembly) {
  BrowserPage page;
  // The last state as a real run ends: safety_mcu stopped (the worker near the finished product)
  // with the stop's warning still listed; once the server is gone the banner says the run is over.
  DisplayState s = page.state("complete");
  s.alerts.push_back(
      {Severity::kWarning, "safety-stop", "ROBOT STOPPED: human inside the required separation"});
  page.show(s, "");
  page.server.reset();
  CHECK_TRUE(page.browser->wait_for("!hcDisplay.connected", 10s));
  CHECK_TRUE(page.browser->wait_for("hcDisplay.finished === true", 5s));
  const auto p = page.browser->evaluate(
      "({ text: document.getElementById('instruction-text').textContent,"
      "   banner: document.getElementById('banner').textContent,"
      "   offline: getComputedStyle(document.getElementById('offline')).display,"
      "   connection: document.getElementById('connection').textContent })");
  STRCMP_EQUAL("Assembly complete", p["text"].get<std::string>().c_str());
  STRCMP_CONTAINS("RUN FINISHED", p["banner"].get<std::string>().c_str());
  STRCMP_EQUAL("none", p["offline"].get<std::string>().c_str());
  STRCMP_CONTAINS("run finished", p["connection"].get<std::string>().c_str());
  page.browser->screenshot(test::screenshot_dir() / "display_run_finished.png");
}

TEST(DisplayOperator, RaisesNoBannerForAStopTheWorkerNeedNotActOn) {
  BrowserPage page;
  protocol::SafetyStatus st;
  st.mode = protocol::SafetyMode::kStop;
  st.reasons = protocol::kReasonHoldTime;
  st.min_separation_m = 0.9f;
  st.required_separation_m = 0.6f;
  DisplayState s = page.state("instruction");
  s.alerts.push_back({Severity::kWarning, "safety-stop", "ROBOT STOPPED: an older reason"});
  show_safety(to_safety_view(st), &s);
  const auto p = page.show(s, "");
  STRCMP_EQUAL("STOP", p["mode"].get<std::string>().c_str());
  STRCMP_EQUAL("", p["banner"].get<std::string>().c_str());
  STRCMP_EQUAL("clear, waiting for the hold time", p["reason"].get<std::string>().c_str());
  CHECK_TRUE(test::has(p["alerts"], "ROBOT STOPPED: clear, waiting for the hold time"));
}
