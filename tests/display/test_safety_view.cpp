// safety_mcu's status as the display shows it.
#include <cmath>
#include <cstring>
#include <string>

#include <nlohmann/json.hpp>

#include "hybridcell/display/safety_view.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::display;
namespace p = hybridcell::protocol;

TEST_GROUP(SafetyView){};

TEST(SafetyView, ShowsAStopForAHumanInsideTheSeparationWithBothDistances) {
  p::SafetyStatus s;
  s.mode = p::SafetyMode::kStop;
  s.reasons = p::kReasonSeparation;
  s.min_separation_m = 0.21f;
  s.required_separation_m = 0.62f;
  const auto v = to_safety_view(s);
  CHECK_TRUE(v.mode == SafetyMode::kStop);
  DOUBLES_EQUAL(0.21, v.min_separation_m, 1e-6);
  DOUBLES_EQUAL(0.62, v.required_separation_m, 1e-6);
  STRCMP_EQUAL("human inside the required separation", v.reason.c_str());
}

TEST(SafetyView, ListsEveryActiveReasonMostUrgentFirst) {
  STRCMP_EQUAL(
      "human tracking lost; robot link failed; fault latched: reset required",
      describe_reasons(p::kReasonResetRequired | p::kReasonFieldbus | p::kReasonTrackingLost)
          .c_str());
  STRCMP_EQUAL("", describe_reasons(p::kReasonNone).c_str());
}

TEST(SafetyView, ShowsAnOutOfRangeModeByteAsFault) {
  p::SafetyStatus s;
  const unsigned char bad = 200;
  std::memcpy(&s.mode, &bad, 1);  // as if a newer or corrupted peer sent it
  CHECK_TRUE(to_safety_view(s).mode == SafetyMode::kFault);
  s.mode = p::SafetyMode::kRun;
  s.reasons = 0;
  CHECK_TRUE(to_safety_view(s).mode == SafetyMode::kRun);
  STRCMP_EQUAL("", to_safety_view(s).reason.c_str());
}

TEST(SafetyView, NeverShowsANegativeSeparationButHowFarInsideThePersonIs) {
  SafetyView v;
  v.min_separation_m = -0.91;  // a sphere reaching into the robot's swept volume
  v.required_separation_m = 0.60;
  STRCMP_EQUAL("inside the separation by 1.51 m (needs 0.60 m)", separation_text(v).c_str());
  v.min_separation_m = 0.21;
  v.required_separation_m = 0.62;
  STRCMP_EQUAL("inside the separation by 0.41 m (needs 0.62 m)", separation_text(v).c_str());
  v.min_separation_m = 1.34;
  STRCMP_EQUAL("separation 1.34 m, needs 0.62 m", separation_text(v).c_str());
  v.min_separation_m = std::nan("");
  STRCMP_EQUAL("separation: no data", separation_text(v).c_str());
}

TEST(SafetyView, ShowsTheSpeedFractionAndThatAPersonNearbySlowsTheRobot) {
  p::SafetyStatus s;
  s.mode = p::SafetyMode::kSlow;
  s.reasons = p::kReasonSeparation;
  s.speed_override_pct = 40;
  const auto v = to_safety_view(s);
  LONGS_EQUAL(40, v.speed_pct);
  STRCMP_EQUAL("speed 40 %: slowed", speed_text(v).c_str());
  STRCMP_EQUAL("a person is near the robot", v.reason.c_str());
  STRCMP_EQUAL("", v.action.c_str());  // slow motion asks nothing of the worker
  s.mode = p::SafetyMode::kRun;
  s.reasons = 0;
  s.speed_override_pct = 250;  // out of range on the wire: never more than full speed
  STRCMP_EQUAL("speed 100 %", speed_text(to_safety_view(s)).c_str());
  s.mode = p::SafetyMode::kStop;
  s.reasons = p::kReasonHoldTime;
  s.speed_override_pct = 0;
  STRCMP_EQUAL("speed 0 %: stopped", speed_text(to_safety_view(s)).c_str());
  STRCMP_EQUAL("", speed_text(SafetyView{}).c_str());  // no status: no speed claimed
}

TEST(SafetyView, AsksTheWorkerToActOnlyWhenTheyCanEndTheStop) {
  STRCMP_EQUAL("Step back from the robot",
               worker_action(SafetyMode::kStop, p::kReasonSeparation | p::kReasonHoldTime).c_str());
  STRCMP_CONTAINS("Press start", worker_action(SafetyMode::kStop, p::kReasonStartRequired).c_str());
  STRCMP_CONTAINS("supervisor", worker_action(SafetyMode::kFault, p::kReasonFieldbus).c_str());
  STRCMP_EQUAL("", worker_action(SafetyMode::kStop, p::kReasonHoldTime).c_str());
  STRCMP_EQUAL("", worker_action(SafetyMode::kStop, p::kReasonStartup).c_str());
  STRCMP_EQUAL("", worker_action(SafetyMode::kSlow, p::kReasonSeparation).c_str());
}

TEST(SafetyView, GivesTheBannerTheSameStopReasonAsThePanel) {
  DisplayState s;
  s.alerts = {{Severity::kWarning, "safety-stop", "ROBOT STOPPED: human tracking lost"},
              {Severity::kAlarm, "cp1-wrong-part-3", "WRONG PART"}};
  p::SafetyStatus st;
  st.mode = p::SafetyMode::kStop;
  st.reasons = p::kReasonSeparation;
  show_safety(to_safety_view(st), &s);
  LONGS_EQUAL(2, s.alerts.size());
  STRCMP_EQUAL("ROBOT STOPPED: human inside the required separation. Step back from the robot",
               s.alerts[0].text.c_str());  // the stale reason is gone
  CHECK_TRUE(s.alerts[0].severity == Severity::kWarning);
  STRCMP_EQUAL("WRONG PART", s.alerts[1].text.c_str());  // other alerts stay as they are
  STRCMP_EQUAL(s.safety.reason.c_str(), "human inside the required separation");
}

TEST(SafetyView, ListsAStopTheWorkerNeedNotActOnWithoutRaisingTheBanner) {
  DisplayState s;
  s.alerts = {{Severity::kWarning, "safety-stop", "ROBOT STOPPED: human inside the separation"}};
  p::SafetyStatus st;
  st.mode = p::SafetyMode::kStop;
  st.reasons = p::kReasonHoldTime;
  show_safety(to_safety_view(st), &s);
  LONGS_EQUAL(1, s.alerts.size());
  CHECK_TRUE(s.alerts[0].severity == Severity::kInfo);  // info: list only, no banner, no tone
  STRCMP_EQUAL("ROBOT STOPPED: clear, waiting for the hold time", s.alerts[0].text.c_str());
  s.alerts = {{Severity::kAlarm, "safety-fault", "SAFETY FAULT: ..."}};
  st.mode = p::SafetyMode::kFault;
  st.reasons = p::kReasonFieldbus | p::kReasonResetRequired;
  show_safety(to_safety_view(st), &s);
  CHECK_TRUE(s.alerts[0].severity == Severity::kAlarm);
  STRCMP_CONTAINS("SAFETY FAULT: robot link failed", s.alerts[0].text.c_str());
  STRCMP_CONTAINS("supervisor", s.alerts[0].text.c_str());
}

TEST(SafetyView, RaisesNoBannerForAStopAfterTheAssemblyIsCompleteButStillForAFault) {
  DisplayState s;
  s.action.kind = "done";  // the last step: the robot has no job left
  s.alerts = {{Severity::kWarning, "safety-stop", "ROBOT STOPPED: ..."}};
  p::SafetyStatus st;
  st.mode = p::SafetyMode::kStop;
  st.reasons = p::kReasonSeparation;
  show_safety(to_safety_view(st), &s);
  CHECK_TRUE(s.alerts[0].severity == Severity::kInfo);
  STRCMP_EQUAL("ROBOT STOPPED: human inside the required separation", s.alerts[0].text.c_str());
  STRCMP_EQUAL("Step back from the robot", s.safety.action.c_str());  // the panel still says it
  s.alerts = {{Severity::kAlarm, "safety-fault", "SAFETY FAULT: ..."}};
  st.mode = p::SafetyMode::kFault;
  st.reasons = p::kReasonFieldbus | p::kReasonResetRequired;
  show_safety(to_safety_view(st), &s);
  CHECK_TRUE(s.alerts[0].severity == Severity::kAlarm);
}

TEST(SafetyView, WritesTheTextsAndTheSpeedIntoThePagesJson) {
  DisplayState s;
  p::SafetyStatus st;
  st.mode = p::SafetyMode::kStop;
  st.reasons = p::kReasonSeparation;
  st.min_separation_m = -0.5f;
  st.required_separation_m = 0.5f;
  show_safety(to_safety_view(st), &s);
  const auto j = nlohmann::json::parse(to_json(s))["safety"];
  STRCMP_EQUAL("inside the separation by 1.00 m (needs 0.50 m)",
               j["separation_text"].get<std::string>().c_str());
  LONGS_EQUAL(0, j["speed_pct"].get<int>());
  STRCMP_EQUAL("speed 0 %: stopped", j["speed_text"].get<std::string>().c_str());
  LONGS_EQUAL(p::kReasonSeparation, j["reasons"].get<std::uint32_t>());
  STRCMP_EQUAL("Step back from the robot", j["action"].get<std::string>().c_str());
  CHECK_TRUE(nlohmann::json::parse(to_json(DisplayState{}))["safety"]["speed_pct"].is_null());
}
