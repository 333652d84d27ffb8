// The real page in headless Chromium: the display server serves it, a state is published, and the
// test reads back what the page shows (DOM text, colours, canvas pixels, sound and speech it
// requested) and saves a screenshot of each state (browser_page.hpp).
#include <string>

#include <nlohmann/json.hpp>

#include "browser_page.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::display;
using test::BrowserPage;
using test::has;
using test::kPageWidth;
using namespace std::chrono_literals;

TEST_GROUP(DisplayBrowser) {
  std::unique_ptr<BrowserPage> page;
  void setup() override { page = std::make_unique<BrowserPage>(); }
  void teardown() override { page.reset(); }
  nlohmann::json show(const std::string& name, bool save_screenshot = true) {
    return page->show(name, save_screenshot);
  }
};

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
  CHECK_TRUE(p["bannerWidth"].get<double>() >= kPageWidth - 1);
  STRCMP_CONTAINS("rgb(", p["bannerColour"].get<std::string>().c_str());
  CHECK_TRUE(has(p["alerts"], "ALARM: WRONG PART"));
  CHECK_TRUE(has(p["tones"], "alarm"));
  CHECK_TRUE(has(p["spoken"], "WRONG PART: THIRD COMPRESSOR cannot go next"));
  STRCMP_EQUAL("Pick up EXHAUST TURBINE", p["instruction"].get<std::string>().c_str());
}

TEST(DisplayBrowser, ShowsThePoseCorrectionTheHumanMustMakeAndHowFastTheRobotMayGo) {
  const auto p = show("pose_correction");
  STRCMP_CONTAINS("Stand FRONT SHAFT upright", p["correction"].get<std::string>().c_str());
  STRCMP_EQUAL("banner warning", p["bannerClass"].get<std::string>().c_str());
  STRCMP_CONTAINS("Robot waits", p["banner"].get<std::string>().c_str());
  STRCMP_EQUAL("SLOW", p["mode"].get<std::string>().c_str());
  STRCMP_EQUAL("speed 40 %: slowed", p["speed"].get<std::string>().c_str());           // issue 21:
  STRCMP_EQUAL("a person is near the robot", p["reason"].get<std::string>().c_str());  // and why
  CHECK_TRUE(has(p["spoken"], "Stand FRONT SHAFT upright"));
  CHECK_TRUE(has(p["tones"], "warning"));
}

TEST(DisplayBrowser, ShowsASafetyStopWithTheSeparationAndTheHumanAtTheRobot) {
  const auto p = show("safety_stop");
  STRCMP_EQUAL("STOP", p["mode"].get<std::string>().c_str());
  STRCMP_EQUAL("rgb(215, 38, 61)", p["modeColour"].get<std::string>().c_str());
  STRCMP_EQUAL("inside the separation by 0.41 m (needs 0.62 m)",
               p["separation"].get<std::string>().c_str());
  STRCMP_EQUAL("speed 0 %: stopped", p["speed"].get<std::string>().c_str());
  STRCMP_CONTAINS("human inside the required separation", p["reason"].get<std::string>().c_str());
  STRCMP_CONTAINS("ROBOT STOPPED", p["banner"].get<std::string>().c_str());
  CHECK_TRUE(has(p["spoken"], "Robot stopped"));
  CHECK_TRUE(p["stoppedRobotPixels"].get<int>() > 200);  // the robot is drawn red in the top view
  CHECK_TRUE(p["humanPixels"].get<int>() > 200);
}

TEST(DisplayBrowser, SaysItIsNotConnectedWhenTheServerGoesAway) {
  show("instruction");
  page->server.reset();
  CHECK_TRUE(page->browser->wait_for(
      "!hcDisplay.connected && !document.body.classList.contains('online')", 10s));
  STRCMP_CONTAINS("DISPLAY NOT CONNECTED",
                  page->browser->evaluate("document.getElementById('offline').innerText")
                      .get<std::string>()
                      .c_str());
  STRCMP_EQUAL(
      "flex",
      page->browser->evaluate("getComputedStyle(document.getElementById('offline')).display")
          .get<std::string>()
          .c_str());
}

TEST(DisplayBrowser, GetsARefusalWhenTheOperatorPressesAcknowledgeOnAReadOnlyDisplay) {
  page->browser->navigate(page->server->url() + "?controls");
  CHECK_TRUE(page->browser->wait_for("window.hcDisplay && hcDisplay.connected", 15s));
  show("alarm", false);
  CHECK_TRUE(
      page->browser->evaluate("!document.getElementById('controls').classList.contains('hidden')")
          .get<bool>());
  page->browser->evaluate("document.getElementById('acknowledge').click(), true");
  CHECK_TRUE(page->browser->wait_for("hcDisplay.replies.length > 0", 5s));
  STRCMP_EQUAL("control_refused",
               page->browser->evaluate("hcDisplay.replies[0].type").get<std::string>().c_str());
  LONGS_EQUAL(1, page->server->counters().control_refused);
}
