// verify_safety and kuka_sim --trace as processes: a real kuka_sim trace is read back, and the
// tool's exit codes are 0 (pass), 1 (violation) and 2 (bad input, naming the file and line).
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "hybridcell/verify/kuka_trace.hpp"
#include "process_util.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using hybridcell::test::slurp;
using hybridcell::test::spawn_to_file;
using hybridcell::test::wait_exit;

const std::string kDir = HC_BINARY_DIR "/verify_tool_test";

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

int run_verify(const std::string& truth, const std::string& kuka, std::string* out,
               bool json = false) {
  const std::string out_path = kDir + "/verify.out";
  std::vector<std::string> args = {HC_VERIFY_SAFETY,
                                   "--truth",
                                   truth,
                                   "--kuka",
                                   kuka,
                                   "--robot",
                                   HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot",
                                   "--base",
                                   "1.9 0 0 0 0 180"};
  if (json) args.push_back("--json");
  const pid_t pid = spawn_to_file(args, out_path + ".stdout");
  const int rc = wait_exit(pid);
  *out = slurp(out_path + ".stdout");
  return rc;
}

// One standing body (vertical capsule) at x, 60 Hz over [t0, t1].
std::string truth_text(double x, double t0, double t1) {
  std::string s = "# test truth\n";
  char buf[160];
  for (double t = t0; t <= t1; t += 1.0 / 60.0) {
    std::snprintf(buf, sizeof buf, "truth t=%.6f person=0 capsules=%.3f,0,0,%.3f,0,1.6,0.15\n", t,
                  x, x);
    s += buf;
  }
  return s;
}

// The arm stretched towards -x (q = 0), joint 1 turning at `qd1` rad/s; from `stop_at` on the
// controller is asked for stop 2 and brakes at 1.5 rad/s² to rest (never, when stop_at >= t1).
std::string kuka_text(double qd1, double t0, double t1, double stop_at = 1e9) {
  std::string s = "# kuka_sim trace: test\n";
  char buf[220];
  double q1 = -0.3, v = qd1;
  for (double t = t0; t <= t1; t += 0.004) {
    const bool asked = t >= stop_at;
    if (asked) v = std::max(0.0, v - 1.5 * 0.004);
    std::snprintf(buf, sizeof buf,
                  "kuka t=%.6f requested=%d stop=%s drives=on q=%.6f,0,0,0,0,0 qd=%.5f,0,0,0,0,0\n",
                  t, asked ? 2 : 0,
                  !asked  ? "none"
                  : v > 0 ? "stop2_ramping"
                          : "stop2_holding",
                  q1, v);
    s += buf;
    q1 += v * 0.004;
  }
  return s;
}

}  // namespace

TEST_GROUP(VerifyTool){void setup() override{mkdir(kDir.c_str(), 0755);
}
}
;

TEST(VerifyTool, PassesWhenThePersonStaysFarFromTheMovingRobot) {
  write(kDir + "/far.truth", truth_text(-1.5, 99.9, 102.1));
  write(kDir + "/swing.kuka", kuka_text(0.3, 100.0, 102.0, 101.6));
  std::string out;
  LONGS_EQUAL(0, run_verify(kDir + "/far.truth", kDir + "/swing.kuka", &out));
  STRCMP_CONTAINS("verify_safety result=pass", out.c_str());
}

TEST(VerifyTool, FailsWithTheViolationsTimeWhenTheRobotSweepsIntoThePerson) {
  write(kDir + "/near.truth", truth_text(0.8, 99.9, 102.1));
  write(kDir + "/swing.kuka", kuka_text(0.3, 100.0, 102.0));
  std::string out;
  LONGS_EQUAL(1, run_verify(kDir + "/near.truth", kDir + "/swing.kuka", &out));
  STRCMP_CONTAINS("violation check=a t=100.", out.c_str());
  STRCMP_CONTAINS("verify_safety check=b FAIL", out.c_str());
}

TEST(VerifyTool, JsonReportCarriesTheVerdictAndEachViolation) {
  write(kDir + "/near.truth", truth_text(0.8, 99.9, 102.1));
  write(kDir + "/swing.kuka", kuka_text(0.3, 100.0, 102.0));
  std::string out;
  LONGS_EQUAL(1, run_verify(kDir + "/near.truth", kDir + "/swing.kuka", &out, true));
  STRCMP_CONTAINS("\"pass\": false", out.c_str());
  STRCMP_CONTAINS("\"check\": \"a\"", out.c_str());
  STRCMP_CONTAINS("\"reaction_s\": 0.1", out.c_str());
}

TEST(VerifyTool, SafetyConfigIsAcceptedAndIgnored) {
  write(kDir + "/far.truth", truth_text(-1.5, 99.9, 102.1));
  write(kDir + "/swing.kuka", kuka_text(0.3, 100.0, 102.0, 101.6));
  const pid_t pid = spawn_to_file(
      {HC_VERIFY_SAFETY, "--truth", kDir + "/far.truth", "--kuka", kDir + "/swing.kuka", "--robot",
       HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot", "--base", "1.9 0 0 0 0 180",
       "--safety-config", kDir + "/no-such-safety_mcu.conf"},
      kDir + "/ignored.out");
  LONGS_EQUAL(0, wait_exit(pid));
  STRCMP_CONTAINS("verify_safety result=pass", slurp(kDir + "/ignored.out").c_str());
}

TEST(VerifyTool, HelpStatesTheCriterionAndThatTheSafetyConfigIsIgnored) {
  const pid_t pid = spawn_to_file({HC_VERIFY_SAFETY, "--help"}, kDir + "/help.out");
  LONGS_EQUAL(0, wait_exit(pid));
  const std::string help = slurp(kDir + "/help.out");
  STRCMP_CONTAINS("ISO 13855", help.c_str());
  STRCMP_CONTAINS("--safety-config", help.c_str());
  STRCMP_CONTAINS("ignored", help.c_str());
}

TEST(VerifyTool, MalformedTraceLineIsBadInputNamingTheLine) {
  write(kDir + "/far.truth", truth_text(-1.5, 99.9, 102.1));
  std::string k = kuka_text(0.3, 100.0, 100.1);
  const std::string bad_line = "line " + std::to_string(std::count(k.begin(), k.end(), '\n') + 1);
  k += "kuka t=100.2 requested=0 stop=sideways drives=on q=0,0,0,0,0,0 qd=0,0,0,0,0,0\n";
  write(kDir + "/bad.kuka", k);
  const pid_t pid = spawn_to_file(
      {"/bin/sh", "-c",
       std::string(HC_VERIFY_SAFETY) + " --truth " + kDir + "/far.truth --kuka " + kDir +
           "/bad.kuka --robot " HC_SOURCE_DIR
           "/config/robots/kr6r900sixx.robot --base '1.9 0 0 0 0 180' 2>&1"},
      kDir + "/bad.out");
  LONGS_EQUAL(2, wait_exit(pid));
  STRCMP_CONTAINS(("bad.kuka: " + bad_line + ": unknown stop state 'sideways'").c_str(),
                  slurp(kDir + "/bad.out").c_str());
}

TEST(VerifyTool, TruncatedTruthLineIsBadInputNamingTheLine) {
  std::string t = truth_text(-1.5, 99.9, 100.0);
  const std::string bad_line = "line " + std::to_string(std::count(t.begin(), t.end(), '\n') + 1);
  t += "truth t=100.1 person=0 capsules=1,2,3\n";
  write(kDir + "/cut.truth", t);
  write(kDir + "/swing.kuka", kuka_text(0.3, 100.0, 102.0));
  const pid_t pid = spawn_to_file(
      {"/bin/sh", "-c",
       std::string(HC_VERIFY_SAFETY) + " --truth " + kDir + "/cut.truth --kuka " + kDir +
           "/swing.kuka --robot " HC_SOURCE_DIR
           "/config/robots/kr6r900sixx.robot --base '1.9 0 0 0 0 180' 2>&1"},
      kDir + "/cut.out");
  LONGS_EQUAL(2, wait_exit(pid));
  STRCMP_CONTAINS(
      ("cut.truth: " + bad_line + ": capsule 1 is not 7 comma-separated numbers").c_str(),
      slurp(kDir + "/cut.out").c_str());
}

TEST(VerifyTool, LogsThatDoNotOverlapInTimeAreBadInput) {
  write(kDir + "/early.truth", truth_text(-1.5, 10.0, 11.0));
  write(kDir + "/swing.kuka", kuka_text(0.3, 100.0, 102.0));
  std::string out;
  LONGS_EQUAL(2, run_verify(kDir + "/early.truth", kDir + "/swing.kuka", &out));
}

TEST(VerifyTool, KukaSimTraceHasALineEveryControllerCycleOnTheMonotonicClock) {
  const std::string trace = kDir + "/kuka_sim.trace";
  const pid_t pid = spawn_to_file(
      {HC_KUKA_SIM, "--modbus-port", "0", "--motion-port", "-1", "--log", "-", "--trace", trace},
      kDir + "/kuka_sim.out");
  CHECK(pid > 0);
  // Counted from its "ready" line: start-up (much slower under a sanitizer) is not a cycle.
  for (int i = 0;
       i < 1000 && slurp(kDir + "/kuka_sim.out").find("kuka_sim ready") == std::string::npos; ++i) {
    hybridcell::test::sleep_ms(10);
  }
  timespec before{};
  clock_gettime(CLOCK_MONOTONIC, &before);
  hybridcell::test::sleep_ms(1000);
  kill(pid, SIGTERM);
  LONGS_EQUAL(0, wait_exit(pid));
  hybridcell::verify::KukaTrace tr;
  std::string error;
  CHECK_TRUE_TEXT(hybridcell::verify::load_kuka_trace(trace, &tr, &error), error.c_str());
  // 250 Hz for about a second; a loaded machine may lose a few cycles, never most of them.
  CHECK(tr.samples.size() > 150);
  const double t0 = static_cast<double>(before.tv_sec) + static_cast<double>(before.tv_nsec) * 1e-9;
  CHECK(tr.samples.front().t_s > t0 - 1.0 && tr.samples.front().t_s < t0 + 1.0);
  LONGS_EQUAL(6, tr.samples.front().joint_count);
  // No command yet: stop 2 requested and the robot holding.
  LONGS_EQUAL(2, tr.samples.back().requested);
  CHECK(tr.samples.back().stop == hybridcell::safety::StopState::kStop2Holding);
}
