#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "hybridcell/cell/event_log.hpp"
#include "jet_plan.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::cell;
using namespace hybridcell::cell::test;

namespace {

std::string temp_path(const char* name) {
  return "/tmp/hc_cell_test_" + std::to_string(getpid()) + "_" + name;
}

// Runs a short session with every deviation through a logged CellFlow, as planner_host does.
void write_session(const std::string& path) {
  FlowConfig fc;
  fc.human_step_confirm_s = 2;
  EventLog log;
  std::string error;
  CHECK(log.open(path, &error));
  const CellPlan plan = jet_plan();
  log.header(plan, fc, "test");
  CellFlow flow(plan, fc);
  double t = 10;
  const auto feed = [&](CellInput in) {
    in.t_s = (t += 0.7);
    log.input(in);
    log.decisions(flow.step(in));
  };
  const auto kind = [](InputKind k, const std::string& part = "") {
    CellInput in;
    in.kind = k;
    in.part = part;
    return in;
  };
  feed(kind(InputKind::kStart));
  feed(kind(InputKind::kCp1Taken, "FRONT SHROUD SAFETY"));
  t += 3;
  feed(kind(InputKind::kTick));
  feed(kind(InputKind::kCp1Taken, "THIRD COMPRESSOR"));
  feed(kind(InputKind::kCp1Restored));
  feed(kind(InputKind::kCp1Taken, "MAIN FAN"));
  CellInput bad = kind(InputKind::kCp2Placed, "MAIN FAN");
  bad.corrections = {"rotate 90 degrees about the vertical axis"};
  feed(bad);
  CellInput good = kind(InputKind::kCp2Placed, "MAIN FAN");
  good.pose_ok = true;
  good.measured.position_m = {1.3, -0.35, 0.81};
  feed(good);
  CellInput s = kind(InputKind::kSafety);
  s.mode = hybridcell::display::SafetyMode::kRun;
  feed(s);
  s.mode = hybridcell::display::SafetyMode::kStop;
  s.detail = "human inside the required separation";
  feed(s);
  feed(kind(InputKind::kRobotPicked, "MAIN FAN"));
  feed(kind(InputKind::kRobotDone, "MAIN FAN"));
  CHECK(log.ok());
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

void write_lines(const std::string& path, const std::vector<std::string>& lines) {
  std::ofstream out(path);
  for (const auto& l : lines) out << l << "\n";
}

}  // namespace

TEST_GROUP(Replay) {
  std::string path = temp_path("log.jsonl");
  void teardown() override { std::remove(path.c_str()); }
};

TEST(Replay, AFreshFlowMakesTheLoggedDecisions) {
  write_session(path);
  const ReplayResult r = replay_log(path);
  STRCMP_EQUAL("", r.error.c_str());
  STRCMP_EQUAL("", r.first_difference.c_str());
  CHECK(r.same);
  LONGS_EQUAL(12, r.inputs);
  CHECK(r.decisions > 12);
}

TEST(Replay, ReportsTheFirstDecisionThatDiffers) {
  write_session(path);
  auto lines = lines_of(path);
  std::size_t tampered = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].find("\"kind\":\"alarm\"") != std::string::npos) {
      lines[i].replace(lines[i].find("WRONG PART"), 10, "RIGHT PART");
      tampered = i + 1;
      break;
    }
  }
  CHECK(tampered > 0);
  write_lines(path, lines);
  const ReplayResult r = replay_log(path);
  CHECK(!r.same);
  STRCMP_CONTAINS(("line " + std::to_string(tampered)).c_str(), r.first_difference.c_str());
}

TEST(Replay, ReportsADecisionTheLogLacks) {
  write_session(path);
  auto lines = lines_of(path);
  for (std::size_t i = lines.size(); i-- > 0;) {
    if (lines[i].find("\"type\":\"decision\"") != std::string::npos) {
      lines.erase(lines.begin() + static_cast<long>(i));
      break;
    }
  }
  write_lines(path, lines);
  const ReplayResult r = replay_log(path);
  CHECK(!r.same);
  STRCMP_CONTAINS("does not have", r.first_difference.c_str());
}

TEST(Replay, RefusesALogWithoutAHeader) {
  write_lines(path, {"{\"type\":\"input\",\"t\":1,\"input\":{\"kind\":\"start\",\"t\":1}}"});
  const ReplayResult r = replay_log(path);
  CHECK(!r.same);
  STRCMP_CONTAINS("header", r.error.c_str());
}

// Found while writing the event_log fuzz target: a blank line 1 skipped the header check and the
// input on line 2 was fed to a flow that did not exist (a null dereference).
TEST(Replay, RefusesAnInputBeforeTheHeaderEvenAfterBlankLines) {
  write_lines(path, {"", "{\"type\":\"input\",\"t\":1,\"input\":{\"kind\":\"start\",\"t\":1}}"});
  const ReplayResult r = replay_log(path);
  CHECK(!r.same);
  STRCMP_CONTAINS("line 2: the first record is not a hybridcell-cell-log/1 header", r.error.c_str());
}

TEST(Replay, AcceptsBlankLinesBeforeTheHeader) {
  write_session(path);
  auto lines = lines_of(path);
  lines.insert(lines.begin(), "");
  write_lines(path, lines);
  const ReplayResult r = replay_log(path);
  CHECK_TEXT(r.same, (r.error + r.first_difference).c_str());
}

TEST(Replay, NamesTheLineOfAMalformedRecord) {
  write_session(path);
  auto lines = lines_of(path);
  lines[3] = "{\"type\":\"input\",\"t\":1,\"input\":{\"kind\":\"teleport\",\"t\":1}}";
  write_lines(path, lines);
  const ReplayResult r = replay_log(path);
  CHECK(!r.same);
  STRCMP_CONTAINS("line 4", r.error.c_str());
  STRCMP_CONTAINS("teleport", r.error.c_str());
}

TEST(Replay, RefusesAMissingFile) {
  const ReplayResult r = replay_log("/nonexistent/log.jsonl");
  CHECK(!r.same);
  STRCMP_CONTAINS("cannot open", r.error.c_str());
}

TEST(Replay, ThePlanRoundTripsThroughJson) {
  const CellPlan p = jet_plan();
  const CellPlan q = plan_from_json(plan_to_json(p));
  LONGS_EQUAL(p.parts.size(), q.parts.size());
  CHECK(p.before == q.before);
  CHECK(p.sequence == q.sequence);
  STRCMP_EQUAL(p.parts[kRearBearing].finishing[0].c_str(), q.parts[kRearBearing].finishing[0].c_str());
  CHECK_THROWS(std::invalid_argument, plan_from_json("{\"parts\":[],\"base\":3,\"before\":[],\"sequence\":[]}"));
}

TEST(Replay, AnInputRoundTripsThroughJson) {
  CellInput in;
  in.kind = InputKind::kCp2Placed;
  in.t_s = 12.25;
  in.part = "FRONT SHAFT";
  in.corrections = {"move 3 cm toward the robot"};
  in.measured.position_m = {1, 2, 3};
  const CellInput out = input_from_json(input_to_json(in));
  CHECK(out.kind == in.kind);
  DOUBLES_EQUAL(12.25, out.t_s, 0);
  CHECK(out.corrections == in.corrections);
  DOUBLES_EQUAL(3, out.measured.position_m[2], 0);
  CHECK_THROWS(std::invalid_argument, input_from_json("{\"kind\":\"safety\",\"t\":1,\"mode\":\"DANCE\"}"));
}
