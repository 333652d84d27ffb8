// Issue 8's scenarios, one test each, with the real processes (cell_run.hpp). Each starts late in
// the assembly (--start-after) to stay short on CI's 2 cores. Across all of them the ground truth
// must hold: verify_safety on kuka_sim's trace and the simulated worker's true body.
#include <string>
#include <vector>

#include "cell_run.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::cell::test;

namespace {

bool any_state_contains(const CellRunResult& r, const std::string& text) {
  for (const auto& s : r.display_states) {
    if (s.find(text) != std::string::npos) return true;
  }
  return false;
}

// Position of the first decision of `kind` mentioning `part` in the log, or npos.
std::size_t first(const CellRunResult& r, const std::string& kind, const std::string& part) {
  const std::string k = "\"kind\":\"" + kind + "\",\"part\":\"" + part + "\"";
  return r.event_log.find(k);
}

void check_common(const CellRunResult& r) {
  CHECK_TEXT(r.verify_exit == 0, ("ground truth violated\n" + r.describe()).c_str());
  CHECK_TEXT(r.replay_exit == 0, ("replay differs\n" + r.describe()).c_str());
  CHECK_TEXT(r.host_out.find("summary ") != std::string::npos, r.describe().c_str());
}

}  // namespace

TEST_GROUP(CellScenario){};

TEST(CellScenario, AWrongPartAfterTheRearBearingRaisesAnAlarmAndThePlanStands) {
  const CellRunResult r = run_cell("1", "SHELL", 200);  // 94 s measured on 2 cores
  check_common(r);
  CHECK_TEXT(!decisions(r, "alarm").empty(), r.describe().c_str());
  CHECK_TEXT(any_state_contains(r, "WRONG PART"), r.describe().c_str());
  CHECK_TEXT(any_state_contains(r, "to the bin"), r.describe().c_str());
  CHECK_TEXT(decisions(r, "improvement").empty(), r.describe().c_str());
  // The plan stood: the robot took EXHAUST TURBINE after the part went back, and nothing else.
  CHECK_TEXT(!decisions(r, "alarm_cleared").empty(), r.describe().c_str());
  CHECK_TEXT(first(r, "robot_request", "EXHAUST TURBINE") != std::string::npos, r.describe().c_str());
  CHECK_TEXT(decisions(r, "robot_request").size() == 3, r.describe().c_str());  // REAR BEARING, EXHAUST TURBINE, COVER
  LONGS_EQUAL_TEXT(0, r.host_exit, r.describe().c_str());  // the product is complete
}

TEST(CellScenario, TheFirstCompressorBeforeTheFrontShaftIsAcceptedAndTheRobotFollows) {
  const CellRunResult r = run_cell("2", "SHROUD", 120);
  check_common(r);
  CHECK_TEXT(first(r, "improvement", "FIRST COMPRESSOR") != std::string::npos, r.describe().c_str());
  CHECK_TEXT(decisions(r, "alarm").empty(), r.describe().c_str());
  const std::size_t fc = first(r, "robot_request", "FIRST COMPRESSOR");
  const std::size_t fs = first(r, "robot_request", "FRONT SHAFT");
  CHECK_TEXT(fc != std::string::npos, r.describe().c_str());
  CHECK_TEXT(fs == std::string::npos || fc < fs, r.describe().c_str());
  CHECK_TEXT(first(r, "assembled", "FIRST COMPRESSOR") != std::string::npos, r.describe().c_str());
}

TEST(CellScenario, AWrongPoseAtControlPoint2MakesTheRobotWaitUntilTheHumanCorrectsIt) {
  const CellRunResult r = run_cell("3", "SHROUD", 120);
  check_common(r);
  const std::size_t wait = first(r, "wait_pose", "FRONT SHAFT");
  const std::size_t go = first(r, "robot_request", "FRONT SHAFT");
  CHECK_TEXT(wait != std::string::npos, r.describe().c_str());
  CHECK_TEXT(go != std::string::npos && wait < go, r.describe().c_str());
  CHECK_TEXT(any_state_contains(r, "\"kind\":\"correct\""), r.describe().c_str());
  CHECK_TEXT(any_state_contains(r, "WRONG POSE"), r.describe().c_str());
  CHECK_TEXT(first(r, "assembled", "FRONT SHAFT") != std::string::npos, r.describe().c_str());
}

TEST(CellScenario, AHumanReachingIntoThePathStopsTheRobotBeforeContactAndItResumes) {
  const CellRunResult r = run_cell("4", "SHELL", 120);
  check_common(r);
  CHECK_TEXT(!decisions(r, "safety_stop").empty(), r.describe().c_str());
  CHECK_TEXT(!decisions(r, "safety_resume").empty(), r.describe().c_str());
  CHECK_TEXT(any_state_contains(r, "\"safety_mode\":\"STOP\""), r.describe().c_str());
  CHECK_TEXT(first(r, "assembled", "REAR BEARING") != std::string::npos, r.describe().c_str());
}
