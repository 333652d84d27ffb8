// The simulated cell's safety chain as real processes (scripts/soak.sh: sim_kinects ->
// track_humans -> safety_mcu -> Modbus -> kuka_sim, with motion jobs), checked against the
// simulated worker's ground truth by verify_safety, for HC_CHAIN_SECONDS, with safety_mcu's
// max_consecutive_link_errors = HC_CHAIN_LINK_ERRORS (1 as shipped; more lets the robot move
// on a loaded machine so the ground-truth check sees motion). The script's own
// checks (deadlines, memory, every log line) must pass too; each is asserted by its line so a
// failure names what broke. Logs of a failed run are kept and their folder printed.
#include <cstdio>
#include <string>
#include <vector>

#include "process_util.hpp"

#include <CppUTest/TestHarness.h>

namespace {

// Runs scripts/soak.sh with `extra` options; returns its exit code and output.
int run_soak(const std::vector<std::string>& extra, std::string* out) {
  const std::string out_path = std::string(HC_BINARY_DIR) + "/soak_" HC_CHAIN_NAME ".out";
  std::vector<std::string> args = {"/bin/bash", HC_SOURCE_DIR "/scripts/soak.sh", "--build",
                                   HC_BINARY_DIR};
  args.insert(args.end(), extra.begin(), extra.end());
  const pid_t pid = hybridcell::test::spawn_to_file(args, out_path);
  CHECK(pid > 0);
  const int rc = hybridcell::test::wait_exit(pid);
  *out = hybridcell::test::slurp(out_path);
  std::printf("\n%s", out->c_str());
  return rc;
}

std::string line_of(const std::string& out, const std::string& prefix) {
  const std::size_t at = out.find(prefix);
  if (at == std::string::npos) return "";
  return out.substr(at, out.find('\n', at) - at);
}

}  // namespace

TEST_GROUP(SafetyChain){};

TEST(SafetyChain, RobotBrakesBeforeTheTrueBodyComesCloseAndEveryCheckOfTheRunHolds) {
  std::string out;
  const int rc =
      run_soak({"--seconds", HC_CHAIN_SECONDS, "--link-errors", HC_CHAIN_LINK_ERRORS}, &out);
  STRCMP_CONTAINS("soak check=unsafe ok", line_of(out, "soak check=unsafe").c_str());
  STRCMP_CONTAINS("soak check=deadlines ok", line_of(out, "soak check=deadlines").c_str());
  STRCMP_CONTAINS("soak check=memory ok", line_of(out, "soak check=memory").c_str());
  STRCMP_CONTAINS("soak check=logs ok", line_of(out, "soak check=logs").c_str());
  // The truth and the trace overlapped for most of the run (the check saw the run, not nothing).
  const std::string v = line_of(out, "verify_safety instants=");
  CHECK_TRUE_TEXT(!v.empty(), "verify_safety printed no summary");
  unsigned long instants = 0, covered = 0;
  CHECK(std::sscanf(v.c_str(), "verify_safety instants=%lu covered=%lu", &instants, &covered) == 2);
  CHECK(covered * 2 > instants);
  LONGS_EQUAL(0, rc);
}

#ifdef HC_CHAIN_MISCALIBRATED
// The check is not blind: with the tracker's calibration 3 m off, safety_mcu lets the robot move
// next to the real worker, and verify_safety says so with the instants of the violations.
TEST(SafetyChain, GroundTruthCheckCatchesARobotMovingNearAWorkerTheTrackerMisplaces) {
  std::string out;
  const int rc = run_soak({"--seconds", "15", "--link-errors", HC_CHAIN_LINK_ERRORS, "--work",
                           HC_BINARY_DIR "/soak_miscalibrated", "--host",
                           "bash " HC_SOURCE_DIR "/tests/soak/miscalibrated_host.sh"},
                          &out);
  LONGS_EQUAL(1, rc);
  STRCMP_CONTAINS("soak check=unsafe FAIL verify_safety exit 1", out.c_str());
  STRCMP_CONTAINS("verify_safety check=a FAIL", out.c_str());
  STRCMP_CONTAINS("violation check=a t=", out.c_str());
}
#endif
