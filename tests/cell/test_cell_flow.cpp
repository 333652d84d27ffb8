#include <algorithm>
#include <string>
#include <vector>

#include "hybridcell/cell/cell_flow.hpp"
#include "jet_plan.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::cell;
using namespace hybridcell::cell::test;

namespace {

// Drives a CellFlow with inputs at increasing times and keeps every decision and robot request.
struct Driver {
  CellFlow flow;
  double t = 100.0;
  std::vector<Decision> all;
  std::vector<RobotRequest> requests;
  explicit Driver(FlowConfig fc = {}) : flow(jet_plan(), fc) {}

  std::vector<Decision> feed(CellInput in) {
    t += 0.5;
    in.t_s = t;
    auto ds = flow.step(in, &requests);
    all.insert(all.end(), ds.begin(), ds.end());
    return ds;
  }
  std::vector<Decision> feed(InputKind k, const std::string& part = "") {
    CellInput in;
    in.kind = k;
    in.part = part;
    return feed(in);
  }
  std::vector<Decision> cp2(const std::string& part, bool ok, std::vector<std::string> corrections = {}) {
    CellInput in;
    in.kind = InputKind::kCp2Placed;
    in.part = part;
    in.pose_ok = ok;
    in.corrections = std::move(corrections);
    return feed(in);
  }
  std::vector<Decision> confirm() {
    CellInput in;
    in.kind = InputKind::kConfirm;
    in.confirm_id = flow.pending_confirm_id();
    return feed(in);
  }
  // The human brings `part` as planned and the robot assembles it.
  void robot_part(const std::string& part) {
    feed(InputKind::kCp1Taken, part);
    cp2(part, true);
    feed(InputKind::kRobotPicked, part);
    feed(InputKind::kRobotDone, part);
    if (!flow.pending_confirm_id().empty()) confirm();
  }
  void start_and_base() {
    feed(InputKind::kStart);
    feed(InputKind::kCp1Taken, "FRONT SHROUD SAFETY");
    confirm();
  }
  static bool has(const std::vector<Decision>& ds, const std::string& kind, const std::string& part = "") {
    return std::any_of(ds.begin(), ds.end(),
                       [&](const Decision& d) { return d.kind == kind && (part.empty() || d.part == part); });
  }
};

std::string alarm_text(const hybridcell::display::DisplayState& v) {
  for (const auto& a : v.alerts) {
    if (a.severity == hybridcell::display::Severity::kAlarm) return a.text;
  }
  return "";
}

}  // namespace

TEST_GROUP(CellFlow){};

TEST(CellFlow, StartsWithThePickOfTheBase) {
  Driver d;
  const auto ds = d.feed(InputKind::kStart);
  CHECK(Driver::has(ds, "instruct", "FRONT SHROUD SAFETY"));
  const auto v = d.flow.view();
  STRCMP_EQUAL("Pick up FRONT SHROUD SAFETY", v.instruction.text.c_str());
  STRCMP_EQUAL("pick", v.action.kind.c_str());
  LONGS_EQUAL(1, v.instruction.step);
  LONGS_EQUAL(23, v.instruction.step_count);  // 11 picks, 11 places, 1 finishing step
  CHECK(d.flow.awaiting() == Awaiting::kCp1Pick);
}

TEST(CellFlow, PutsTheBaseOnTheFixtureAsTheHumansOwnStep) {
  Driver d;
  d.feed(InputKind::kStart);
  d.feed(InputKind::kCp1Taken, "FRONT SHROUD SAFETY");
  auto v = d.flow.view();
  STRCMP_EQUAL("place_fixture", v.action.kind.c_str());
  CHECK(v.action.place.has_value());
  CHECK(!d.flow.pending_confirm_id().empty());
  CHECK(d.flow.awaiting() == Awaiting::kNothing);  // no scan at the fixture: the human confirms
  const auto ds = d.confirm();
  CHECK(Driver::has(ds, "assembled", "FRONT SHROUD SAFETY"));
  CHECK(d.requests.empty());  // the robot does not handle the base
  STRCMP_EQUAL("Pick up MAIN FAN", d.flow.view().instruction.text.c_str());
}

TEST(CellFlow, SendsThePartToTheRobotWhenControlPoint2SeesTheRightPose) {
  Driver d;
  d.start_and_base();
  d.feed(InputKind::kCp1Taken, "MAIN FAN");
  STRCMP_EQUAL("place_intake", d.flow.view().action.kind.c_str());
  CHECK(d.flow.awaiting() == Awaiting::kCp2Placement);
  STRCMP_EQUAL("MAIN FAN", d.flow.awaited_cp2_part().c_str());
  const auto ds = d.cp2("MAIN FAN", true);
  CHECK(Driver::has(ds, "robot_request", "MAIN FAN"));
  LONGS_EQUAL(1, d.requests.size());
  STRCMP_EQUAL("MAIN FAN", d.requests[0].part.c_str());
  LONGS_EQUAL(1, d.requests[0].assembled.size());
  CHECK(d.flow.robot_busy());
}

TEST(CellFlow, LetsTheHumanFetchTheNextPartWhileTheRobotAssembles) {
  Driver d;
  d.start_and_base();
  d.feed(InputKind::kCp1Taken, "MAIN FAN");
  d.cp2("MAIN FAN", true);
  STRCMP_EQUAL("Pick up SHROUD", d.flow.view().instruction.text.c_str());
  d.feed(InputKind::kCp1Taken, "SHROUD");
  // The intake still holds MAIN FAN: the human waits, CP2 is not scanned.
  STRCMP_EQUAL("wait", d.flow.view().action.kind.c_str());
  CHECK(d.flow.awaiting() == Awaiting::kNothing);
  d.feed(InputKind::kRobotPicked, "MAIN FAN");
  STRCMP_EQUAL("place_intake", d.flow.view().action.kind.c_str());
  d.cp2("SHROUD", true);
  LONGS_EQUAL(1, d.requests.size());  // the robot still assembles MAIN FAN
  d.feed(InputKind::kRobotDone, "MAIN FAN");
  LONGS_EQUAL(2, d.requests.size());
  STRCMP_EQUAL("SHROUD", d.requests[1].part.c_str());
  LONGS_EQUAL(2, d.requests[1].assembled.size());
}

TEST(CellFlow, RaisesAnAlarmWhenThePartCannotGoNext) {
  Driver d;
  d.start_and_base();
  for (const char* p : {"MAIN FAN", "SHROUD", "FRONT SHAFT", "FIRST COMPRESSOR", "SECOND COMPRESSOR", "REAR SHAFT",
                        "SHELL", "REAR BEARING"}) {
    d.robot_part(p);
  }
  const auto before = d.flow.sequence();
  STRCMP_EQUAL("Pick up EXHAUST TURBINE", d.flow.view().instruction.text.c_str());
  const auto ds = d.feed(InputKind::kCp1Taken, "SECOND COMPRESSOR");
  CHECK(Driver::has(ds, "alarm", "SECOND COMPRESSOR"));
  const auto v = d.flow.view();
  STRCMP_EQUAL("return", v.action.kind.c_str());
  STRCMP_CONTAINS("Return SECOND COMPRESSOR to the bin", v.instruction.text.c_str());
  STRCMP_CONTAINS("pick up EXHAUST TURBINE", alarm_text(v).c_str());
  CHECK(d.flow.awaiting() == Awaiting::kCp1Return);
  CHECK(before == d.flow.sequence());  // the plan stands
  CHECK(d.requests.size() == 8);       // nothing for the robot
  d.feed(InputKind::kCp1Restored);
  CHECK(alarm_text(d.flow.view()).empty());
  STRCMP_EQUAL("Pick up EXHAUST TURBINE", d.flow.view().instruction.text.c_str());
  LONGS_EQUAL(1, d.flow.stats().deviations_error);
}

TEST(CellFlow, RaisesAnAlarmForAPartThatIsNotInTheProduct) {
  Driver d;
  d.start_and_base();
  const auto ds = d.feed(InputKind::kCp1Taken, "THIRD COMPRESSOR");
  CHECK(Driver::has(ds, "alarm"));
  STRCMP_CONTAINS("not part of this product", alarm_text(d.flow.view()).c_str());
}

TEST(CellFlow, AcceptsAnotherFeasiblePartAndReplansTheRest) {
  Driver d;
  d.start_and_base();
  d.robot_part("MAIN FAN");
  d.robot_part("SHROUD");
  STRCMP_EQUAL("Pick up FRONT SHAFT", d.flow.view().instruction.text.c_str());
  const auto ds = d.feed(InputKind::kCp1Taken, "FIRST COMPRESSOR");
  CHECK(Driver::has(ds, "improvement", "FIRST COMPRESSOR"));
  const auto seq = d.flow.sequence();
  STRCMP_EQUAL("FIRST COMPRESSOR", seq[3].c_str());
  STRCMP_EQUAL("FRONT SHAFT", seq[4].c_str());
  d.cp2("FIRST COMPRESSOR", true);
  STRCMP_EQUAL("FIRST COMPRESSOR", d.requests.back().part.c_str());  // the robot's motion follows
  CHECK(alarm_text(d.flow.view()).empty());
  LONGS_EQUAL(1, d.flow.stats().deviations_improvement);
}

TEST(CellFlow, MakesTheRobotWaitForAWrongPoseUntilTheHumanCorrectsIt) {
  Driver d;
  d.start_and_base();
  d.robot_part("MAIN FAN");
  d.robot_part("SHROUD");
  d.feed(InputKind::kCp1Taken, "FRONT SHAFT");
  const std::size_t before = d.requests.size();
  const auto ds = d.cp2("FRONT SHAFT", false, {"rotate 90 degrees about the vertical axis", "move 3 cm toward the robot"});
  CHECK(Driver::has(ds, "wait_pose", "FRONT SHAFT"));
  LONGS_EQUAL(before, d.requests.size());
  const auto v = d.flow.view();
  STRCMP_EQUAL("correct", v.action.kind.c_str());
  STRCMP_EQUAL("rotate 90 degrees about the vertical axis; move 3 cm toward the robot", v.pose_correction.c_str());
  LONGS_EQUAL(2, v.pose_corrections.size());
  CHECK(v.part.has_value() && v.part->observed.has_value());
  CHECK(d.flow.awaiting() == Awaiting::kCp2Placement);  // CP2 keeps checking
  d.cp2("FRONT SHAFT", true);
  LONGS_EQUAL(before + 1, d.requests.size());
  CHECK(d.flow.view().pose_correction.empty());
  LONGS_EQUAL(1, d.flow.stats().deviations_adjustment);
}

TEST(CellFlow, TheRobotWaitsForTheHumansFinishingSteps) {
  Driver d;
  d.start_and_base();
  for (const char* p : {"MAIN FAN", "SHROUD", "FRONT SHAFT", "FIRST COMPRESSOR", "SECOND COMPRESSOR", "REAR SHAFT",
                        "SHELL"}) {
    d.robot_part(p);
  }
  d.feed(InputKind::kCp1Taken, "REAR BEARING");
  d.cp2("REAR BEARING", true);
  STRCMP_EQUAL("Wait while the robot assembles REAR BEARING", d.flow.view().instruction.text.c_str());
  d.feed(InputKind::kRobotPicked, "REAR BEARING");
  d.feed(InputKind::kRobotDone, "REAR BEARING");
  auto v = d.flow.view();
  STRCMP_EQUAL("finish", v.action.kind.c_str());
  STRCMP_EQUAL("Secure REAR BEARING on the REAR SHAFT by hand", v.instruction.text.c_str());
  CHECK(!v.action.confirm_id.empty());
  d.confirm();
  STRCMP_EQUAL("Pick up EXHAUST TURBINE", d.flow.view().instruction.text.c_str());
}

TEST(CellFlow, ATimerConfirmsTheHumansOwnStepsInSimulation) {
  FlowConfig fc;
  fc.human_step_confirm_s = 3;
  Driver d(fc);
  d.feed(InputKind::kStart);
  d.feed(InputKind::kCp1Taken, "FRONT SHROUD SAFETY");
  CHECK(!Driver::has(d.feed(InputKind::kTick), "confirm"));  // 0.5 s later: not yet
  d.t += 3;
  CHECK(Driver::has(d.feed(InputKind::kTick), "assembled", "FRONT SHROUD SAFETY"));
}

TEST(CellFlow, RunsTheWholeAssemblyToCompletion) {
  Driver d;
  d.start_and_base();
  for (const char* p : {"MAIN FAN", "SHROUD", "FRONT SHAFT", "FIRST COMPRESSOR", "SECOND COMPRESSOR", "REAR SHAFT",
                        "SHELL", "REAR BEARING", "EXHAUST TURBINE", "COVER"}) {
    d.robot_part(p);
  }
  CHECK(d.flow.complete());
  CHECK(Driver::has(d.all, "complete"));
  STRCMP_EQUAL("done", d.flow.view().action.kind.c_str());
  LONGS_EQUAL(11, d.flow.assembled().size());
  LONGS_EQUAL(10, d.requests.size());
}

TEST(CellFlow, StartsAfterAGivenPartWithTheEarlierPartsAssembled) {
  Driver d;
  CellInput in;
  in.kind = InputKind::kStart;
  in.part = "SHELL";
  d.feed(in);
  LONGS_EQUAL(8, d.flow.assembled().size());
  STRCMP_EQUAL("Pick up REAR BEARING", d.flow.view().instruction.text.c_str());
}

namespace {

CellInput safety_input(hybridcell::display::SafetyMode mode, const char* detail = "") {
  CellInput s;
  s.kind = InputKind::kSafety;
  s.mode = mode;
  s.detail = detail;
  return s;
}

constexpr const char* kInside = "human inside the required separation";

}  // namespace

TEST(CellFlow, CountsASafetyStopAfterTheRobotRanAndItsResume) {
  using hybridcell::display::SafetyMode;
  Driver d;
  d.start_and_base();
  // The start-up STOP is no stop of the cell.
  CHECK(!Driver::has(d.feed(safety_input(SafetyMode::kStop)), "safety_stop"));
  d.feed(safety_input(SafetyMode::kRun));
  CHECK(Driver::has(d.feed(safety_input(SafetyMode::kStop, kInside)), "safety_stop"));
  STRCMP_EQUAL("safety-stop", d.flow.view().alerts.back().id.c_str());
  CHECK(Driver::has(d.feed(safety_input(SafetyMode::kRun)), "safety_resume"));
  LONGS_EQUAL(1, d.flow.stats().safety_stops);
  LONGS_EQUAL(0, d.flow.stats().safety_stops_robot_pending);  // the robot had nothing to do
}

TEST(CellFlow, CountsAStopWhileARobotJobIsPendingApart) {
  using hybridcell::display::SafetyMode;
  Driver d;
  d.start_and_base();
  d.feed(safety_input(SafetyMode::kRun));
  d.feed(InputKind::kCp1Taken, "MAIN FAN");
  d.cp2("MAIN FAN", true);
  CHECK(d.flow.robot_busy());
  CHECK(Driver::has(d.feed(safety_input(SafetyMode::kStop, kInside)), "safety_stop"));
  LONGS_EQUAL(1, d.flow.stats().safety_stops);
  LONGS_EQUAL(1, d.flow.stats().safety_stops_robot_pending);
}

TEST(CellFlow, WarnsAHumanInTheRobotsZoneWhileItMoves) {
  Driver d;
  d.start_and_base();
  d.feed(InputKind::kCp1Taken, "MAIN FAN");
  d.cp2("MAIN FAN", true);
  CellInput h;
  h.kind = InputKind::kHumans;
  h.humans = 1;
  h.human_in_robot_zone = true;
  CHECK(Driver::has(d.feed(h), "keep_clear"));
  CHECK(!Driver::has(d.feed(h), "keep_clear"));  // once per entry
}

TEST(CellFlow, IgnoresEventsThatDoNotFitTheState) {
  Driver d;
  d.start_and_base();
  CHECK(Driver::has(d.cp2("MAIN FAN", true), "ignored"));             // nothing expected at CP2
  CHECK(Driver::has(d.feed(InputKind::kRobotDone, "SHELL"), "ignored"));  // no such robot job
  CHECK(Driver::has(d.feed(InputKind::kCp1Restored), "ignored"));
  CellInput c;
  c.kind = InputKind::kConfirm;
  c.confirm_id = "forged";
  CHECK(Driver::has(d.feed(c), "ignored"));
  CHECK(d.requests.empty());
  STRCMP_EQUAL("Pick up MAIN FAN", d.flow.view().instruction.text.c_str());
}

TEST(CellFlow, AnUnrecognisedPartMustGoBackToTheBin) {
  Driver d;
  d.start_and_base();
  CellInput in;
  in.kind = InputKind::kCp1Taken;
  in.part = "unknown";
  in.detail = "margin too small";
  CHECK(Driver::has(d.feed(in), "alarm"));
  CHECK(d.flow.awaiting() == Awaiting::kCp1Return);
}

TEST(CellFlow, AFailedRobotJobRaisesAnAlarmAndIsRetriedOnConfirmation) {
  Driver d;
  d.start_and_base();
  d.feed(InputKind::kCp1Taken, "MAIN FAN");
  d.cp2("MAIN FAN", true);
  CellInput f;
  f.kind = InputKind::kRobotFailed;
  f.part = "MAIN FAN";
  f.detail = "aborted";
  CHECK(Driver::has(d.feed(f), "robot_failed"));
  CHECK(!alarm_text(d.flow.view()).empty());
  d.confirm();
  LONGS_EQUAL(2, d.requests.size());
  STRCMP_EQUAL("MAIN FAN", d.requests.back().part.c_str());
}

TEST(CellFlow, RefusesAPlanWithACycle) {
  CellPlan p = jet_plan();
  p.before.emplace_back(kCover, kBase);
  CHECK_THROWS(std::invalid_argument, CellFlow(p, {}));
}
