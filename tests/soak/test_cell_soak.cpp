// The soak of the whole cell (scripts/soak_cell.sh): planner_host, safety_mcu, kuka_sim and
// sim_world through one complete jet-engine assembly at full rate, and every check of issue 9's
// "Soak" on what the run left behind. Then each check is shown to fail on the fault it guards
// against: the kept run folder is copied (hard links; an edited file is written anew), one fault
// is written into the copy, and `soak_cell.sh --check` must fail that check and only that one.
#include <unistd.h>
#include <algorithm>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "process_util.hpp"

#include <CppUTest/TestHarness.h>

namespace fs = std::filesystem;
using hybridcell::test::slurp;

namespace {

const std::string kWork = HC_BINARY_DIR "/soak_full_cell";
// FAULTs latched for overruns that the run may have (HC_CELL_SOAK_OVERRUN_FAULTS, CMake): this
// 2-core VM cannot always hold 4 ms beside the whole cell (docs/reliability.md, "The whole cell").
const char* const kOverrunFaults = HC_CELL_SOAK_OVERRUN_FAULTS;
const std::string kRun = kWork + "/run1";

int run_script(const std::vector<std::string>& extra, const std::string& out_path, std::string* out) {
  std::vector<std::string> args = {"/bin/bash", HC_SOURCE_DIR "/scripts/soak_cell.sh"};
  args.insert(args.end(), extra.begin(), extra.end());
  const pid_t pid = hybridcell::test::spawn_to_file(args, out_path);
  CHECK(pid > 0);
  const int rc = hybridcell::test::wait_exit(pid);
  *out = slurp(out_path);
  return rc;
}

// The assembly runs once per process (about 4 min); every test here reads its folder.
struct SoakRun {
  int rc = -1;
  std::string out;
};
const SoakRun& the_run() {
  static SoakRun run;
  static bool done = false;
  if (!done) {
    done = true;
    fs::remove_all(kWork);
    run.rc = run_script({"--build", HC_BINARY_DIR, "--work", kWork, "--keep", "--overrun-faults", kOverrunFaults},
                        HC_BINARY_DIR "/soak_full_cell.out", &run.out);
    std::printf("\n%s", run.out.c_str());
  }
  return run;
}

std::string line_of(const std::string& out, const std::string& prefix) {
  const std::size_t at = out.find(prefix);
  if (at == std::string::npos) return "";
  return out.substr(at, out.find('\n', at) - at);
}

// safety_mcu's mode lines for a FAULT latched for overruns, and for the STOP after its reset.
const char* const kOverrunFault =
    "safety_mcu: event=mode mode=FAULT reasons=0x240 faults=0x40 gap_m=1.000 required_m=0.600 "
    "rollout=worst plan=absent horizon_s=0.275 nearest=h0.s0.link0.interval0 cycle=9000 t_us=1\n";
const char* const kAfterReset =
    "safety_mcu: event=mode mode=STOP reasons=0x100 faults=0x0 gap_m=1.000 required_m=0.600 "
    "rollout=worst plan=absent horizon_s=0.275 nearest=h0.s0.link0.interval0 cycle=9002 t_us=3\n";

// A copy of the run folder to break: hard links, so a 50 MB truth log costs nothing.
std::string copy_of_run(const std::string& name) {
  const std::string dir = kWork + "/broken-" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(kRun)) fs::create_hard_link(e.path(), dir + "/" + e.path().filename().string());
  return dir;
}

// Replaces a linked file with new text (the link is removed first: the original stays intact).
void rewrite(const std::string& path, const std::string& text) {
  fs::remove(path);
  std::ofstream(path, std::ios::binary) << text;
}

// Runs the checks on `dir`; the one named must fail and every other must pass.
void expect_only_failure(const std::string& dir, const std::string& check) {
  std::string out;
  const int rc = run_script({"--check", dir, "--overrun-faults", kOverrunFaults}, dir + ".out", &out);
  LONGS_EQUAL_TEXT(1, rc, out.c_str());
  for (const char* c : {"result", "deadlines", "spheres", "memory", "logs"}) {
    const std::string line = line_of(out, std::string("soak run=check check=") + c + " ");
    const std::string want = std::string("check=") + c + (c == check ? " FAIL" : " ok");
    STRCMP_CONTAINS_TEXT(want.c_str(), line.c_str(), out.c_str());
  }
}

}  // namespace

TEST_GROUP(CellSoak){};

TEST(CellSoak, AWholeAssemblyAtFullRatePassesEveryCheck) {
  const SoakRun& r = the_run();
  for (const char* c : {"result", "deadlines", "spheres", "memory", "logs"}) {
    const std::string want = std::string("soak run=1 check=") + c + " ok";
    STRCMP_CONTAINS_TEXT(want.c_str(), line_of(r.out, std::string("soak run=1 check=") + c + " ").c_str(),
                         r.out.c_str());
  }
  LONGS_EQUAL_TEXT(0, r.rc, r.out.c_str());
}

TEST(CellSoak, AnIncompleteAssemblyFailsTheResultCheck) {
  the_run();
  const std::string dir = copy_of_run("result");
  rewrite(dir + "/result", "host=1 verify=0 replay=0\n");
  expect_only_failure(dir, "result");
}

TEST(CellSoak, AFaultLatchedForOverrunsFailsTheDeadlineCheck) {
  the_run();
  const std::string dir = copy_of_run("deadlines");
  std::string text = slurp(kRun + "/safety_mcu.out");
  // One more than the tolerated ones, each latched and reset, before the final statistics line,
  // as safety_mcu writes them.
  const std::size_t last = text.rfind('\n', text.size() - 2);
  std::string planted = kAfterReset;
  for (int i = 0; i <= std::atoi(kOverrunFaults); ++i) planted += std::string(kOverrunFault) + kAfterReset;
  text.insert(last + 1, planted);
  rewrite(dir + "/safety_mcu.out", text);
  expect_only_failure(dir, "deadlines");
}

TEST(CellSoak, AnOverrunFaultWhoseReasonsChangeWhileLatchedCountsOnce) {
  // A latched FAULT writes a mode line per change of its reasons (a person coming and going
  // while it waits for the reset); the check counts the latch, not the lines.
  const SoakRun& r = the_run();
  const std::string dir = copy_of_run("latched");
  std::string text = slurp(kRun + "/safety_mcu.out");
  const std::size_t last = text.rfind('\n', text.size() - 2);
  std::string latched = kAfterReset;
  for (int i = 0; i <= std::atoi(kOverrunFaults) + 1; ++i) {
    latched += i % 2 == 0 ? kOverrunFault
                          : "safety_mcu: event=mode mode=FAULT reasons=0x241 faults=0x40 gap_m=0.500 required_m=0.600 "
                            "rollout=worst plan=absent horizon_s=0.275 nearest=h0.s0.link0.interval0 cycle=9001 t_us=2\n";
  }
  text.insert(last + 1, latched + kAfterReset);
  rewrite(dir + "/safety_mcu.out", text);
  std::string out;
  (void)run_script({"--check", dir, "--overrun-faults", "1000"}, dir + ".out", &out);
  const auto count = [](const std::string& line) {
    const std::size_t at = line.find("overrun_faults=");
    return at == std::string::npos ? -1 : std::atoi(line.c_str() + at + 15);
  };
  const int before = count(line_of(r.out, "soak run=1 check=deadlines "));
  CHECK_TEXT(before >= 0, r.out.c_str());
  LONGS_EQUAL_TEXT(before + 1, count(line_of(out, "soak run=check check=deadlines ")), out.c_str());
}

TEST(CellSoak, HumanSpheresThatStopArrivingFailTheSphereRateCheck) {
  the_run();
  const std::string dir = copy_of_run("spheres");
  const std::string text = slurp(kRun + "/safety_mcu.out");
  rewrite(dir + "/safety_mcu.out", std::regex_replace(text, std::regex(" spheres=[0-9]+ "), " spheres=40 "));
  expect_only_failure(dir, "spheres");
}

TEST(CellSoak, AProcessWhoseMemoryKeepsGrowingFailsTheMemoryCheck) {
  the_run();
  const std::string dir = copy_of_run("memory");
  // planner_host leaking 100 kB a second for as long again as the run lasted.
  std::string text = slurp(kRun + "/rss.log");
  const std::regex sample("rss t=([0-9.]+) proc=planner_host kb=([0-9]+)");
  double t_end = 0;
  long kb = 0;
  // From the largest sample, not the last: a last sample taken while planner_host exits is far
  // below its working size (seen in CI: 34.8 MB after a 232.6 MB peak), and a leak grown from
  // there never reaches the peak the check compares with.
  for (std::sregex_iterator it(text.begin(), text.end(), sample), end; it != end; ++it) {
    t_end = std::stod((*it)[1]);
    kb = std::max(kb, std::stol((*it)[2]));
  }
  CHECK(t_end > 60);
  char line[96];
  for (int s = 1; s <= static_cast<int>(t_end); ++s) {
    std::snprintf(line, sizeof line, "rss t=%.1f proc=planner_host kb=%ld\n", t_end + s, kb + 100L * s);
    text += line;
  }
  rewrite(dir + "/rss.log", text);
  expect_only_failure(dir, "memory");
}

TEST(CellSoak, MemoryGivenBackAndTakenAgainIsNoGrowth) {
  // planner_host's RSS as seen on 2026-12-24: a plateau, malloc trimming 5 MB in the fifth sixth,
  // the same 5 MB taken again in the last. Against the sixth before, that read as 5 MB growth.
  the_run();
  const std::string dir = copy_of_run("memory-dip");
  const std::string text = slurp(kRun + "/rss.log");
  const std::regex sample("rss t=([0-9.]+) proc=planner_host kb=([0-9]+)");
  double t_first = -1, t_last = 0;
  for (std::sregex_iterator it(text.begin(), text.end(), sample), end; it != end; ++it) {
    t_last = std::stod((*it)[1]);
    if (t_first < 0) t_first = t_last;
  }
  const double from = t_first + 30, span = t_last - from;  // the check's 30 s of warm-up
  CHECK(span > 60);
  std::string out_text;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_match(line, m, sample)) {
      const double f = (std::stod(m[1]) - from) / span;
      const bool dip = f > 4.1 / 6 && f < 4.9 / 6;
      line = "rss t=" + m[1].str() + " proc=planner_host kb=" + (dip ? "201000" : "206000");
    }
    out_text += line + "\n";
  }
  rewrite(dir + "/rss.log", out_text);
  std::string out;
  (void)run_script({"--check", dir, "--overrun-faults", "1000"}, dir + ".out", &out);
  STRCMP_CONTAINS_TEXT("check=memory ok", line_of(out, "soak run=check check=memory ").c_str(), out.c_str());
  STRCMP_CONTAINS_TEXT("planner_host:peak=206000kB,end=206000kB,growth_at_end=0kB", out.c_str(), out.c_str());
}

TEST(CellSoak, ALineInNoKnownFormatFailsTheLogCheck) {
  the_run();
  const std::string dir = copy_of_run("logs");
  rewrite(dir + "/planner_host.err", slurp(kRun + "/planner_host.err") + "planner_host: terminate called after throwing\n");
  expect_only_failure(dir, "logs");
}

TEST(CellSoak, AFileNobodyKnowsFailsTheLogCheck) {
  the_run();
  const std::string dir = copy_of_run("file");
  rewrite(dir + "/core.dump.txt", "anything\n");
  expect_only_failure(dir, "logs");
}
