// The controller package in kuka/ against the code: the EthernetKRL file declares every field
// the host's codec sends and reads, the KRL reads and writes each of them (and nothing
// undeclared), its flags and buffer sizes match the file and the host's limits, and kuka_sim,
// which serves the same file, refuses a broken one by name (issue 22 parts 1-2).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "hybridcell/hw/motion_client.hpp"
#include "hybridcell/hw/motion_job.hpp"
#include "hybridcell/sim/eki_config.hpp"
#include "hybridcell/sim/kuka_sim.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
namespace fs = std::filesystem;

namespace {

const std::string kKrlDir = HC_SOURCE_DIR "/kuka/KRC";

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every .SRC (or .DAT) under kuka/KRC with its KRL comments (';' to the end of line) removed,
// so a path named only in a comment does not count as used.
std::string krl_code(const std::string& ext) {
  std::string all;
  for (const auto& e : fs::recursive_directory_iterator(kKrlDir)) {
    if (e.path().extension() != ext) continue;
    std::istringstream in(read_text(e.path()));
    for (std::string line; std::getline(in, line);) all += line.substr(0, line.find(';')) + "\n";
  }
  return all;
}

// The element paths of EKI_<verb>Int/Real/String/Bool("HcJobs", "<path>", ...) calls.
std::set<std::string> eki_paths(const std::string& code, const std::string& verb) {
  std::set<std::string> out;
  const std::regex call("EKI_" + verb +
                        "(Int|Real|String|Bool)\\(\\s*\"HcJobs\"\\s*,\\s*\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(code.begin(), code.end(), call); it != std::sregex_iterator();
       ++it) {
    out.insert((*it)[2]);
  }
  return out;
}

// The number in "NAME=<n>" or "NAME[<n>]" of the KRL data, -1 if absent.
long krl_number(const std::string& code, const std::string& pattern) {
  std::smatch m;
  return std::regex_search(code, m, std::regex(pattern)) ? std::stol(m[1]) : -1;
}

sim::EkiConfig shipped() {
  sim::EkiConfig c;
  std::string error;
  if (!sim::load_eki_config(sim::default_eki_config_file(), &c, &error)) FAIL(error.c_str());
  return c;
}

bool valued(const std::string& p) { return p.find("/@") != std::string::npos; }

// A file name of this process only (other build trees may run this suite at the same time).
std::string temp_file(const std::string& what) {
  return fs::temp_directory_path() / ("hc_eki_" + what + "_" + std::to_string(::getpid()) + ".xml");
}

}  // namespace

TEST_GROUP(KukaPackage){};

TEST(KukaPackage, TheShippedEkiFileDeclaresEveryFieldTheHostSendsAndReads) {
  const sim::EkiConfig c = shipped();
  std::string error;
  CHECK_TRUE_TEXT(sim::check_codec_paths(c, &error), error.c_str());
  for (const std::string& p : sim::host_job_paths()) {
    if (valued(p)) CHECK_TRUE_TEXT(c.receives(p), p.c_str());
  }
  for (const std::string& p : sim::host_status_paths()) {
    if (valued(p)) CHECK_TRUE_TEXT(c.sends(p), p.c_str());
  }
  LONGS_EQUAL(hw::kDefaultMotionPort, c.port);
  STRCMP_EQUAL("Client", c.external_type.c_str());  // the host connects to the controller
}

TEST(KukaPackage, TheEkiFileServesTheAddressTheHardwareCellConnectsTo) {
  const sim::EkiConfig c = shipped();
  const std::string cell = read_text(HC_SOURCE_DIR "/config/cell/jet_engine_hw.json");
  std::smatch m;
  CHECK_TRUE(std::regex_search(cell, m, std::regex("\"motion\"\\s*:\\s*\"([^\"]+)\"")));
  STRCMP_EQUAL((c.ip + ":" + std::to_string(c.port)).c_str(), m[1].str().c_str());
}

TEST(KukaPackage, TheKrlReadsEveryJobFieldAndWritesEveryStatusFieldAndNothingUndeclared) {
  const sim::EkiConfig c = shipped();
  const std::string code = krl_code(".SRC");
  const std::set<std::string> gets = eki_paths(code, "Get");
  const std::set<std::string> sets = eki_paths(code, "Set");
  for (const std::string& p : sim::host_job_paths()) {
    if (valued(p)) CHECK_TRUE_TEXT(gets.count(p) == 1, ("KRL never reads " + p).c_str());
  }
  for (const std::string& p : sim::host_status_paths()) {
    if (valued(p)) CHECK_TRUE_TEXT(sets.count(p) == 1, ("KRL never writes " + p).c_str());
  }
  for (const std::string& p : gets) CHECK_TRUE_TEXT(c.receives(p), ("undeclared: " + p).c_str());
  for (const std::string& p : sets) CHECK_TRUE_TEXT(c.sends(p), ("undeclared: " + p).c_str());
  // The channel the KRL opens is this file, and it sends the element the file describes.
  CHECK_TRUE(code.find("EKI_Init(\"HcJobs\")") != std::string::npos);
  STRCMP_EQUAL("HcJobs.xml", fs::path(c.file).filename().c_str());
  CHECK_TRUE(code.find("EKI_Send(\"HcJobs\", \"Status\")") != std::string::npos);
}

TEST(KukaPackage, TheFlagsTheEkiFileSetsAreTheOnesTheKrlWaitsOn) {
  const sim::EkiConfig c = shipped();
  const std::string code = krl_code(".SRC");
  CHECK_TRUE(c.alive_flag > 0);
  CHECK_TRUE(code.find("$FLAG[" + std::to_string(c.alive_flag) + "]") != std::string::npos);
  int job_flag = 0;
  for (const sim::EkiElement& e : c.receive) {
    if (e.tag == "Job") job_flag = e.set_flag;
  }
  CHECK_TRUE(job_flag > 0);
  CHECK_TRUE(job_flag != c.alive_flag);
  CHECK_TRUE(code.find("$FLAG[" + std::to_string(job_flag) + "]") != std::string::npos);
}

TEST(KukaPackage, TheBuffersTakeTheLargestJobTheHostMayWrite) {
  const sim::EkiConfig c = shipped();
  const std::string dat = krl_code(".DAT");
  const long max_points = krl_number(dat, "HC_MAX_POINTS=(\\d+)");
  const long ring = krl_number(dat, "HC_RING_SIZE=(\\d+)");
  LONGS_EQUAL(static_cast<long>(hw::kMaxWaypoints),
              max_points);  // the KRL takes what the codec allows
  LONGS_EQUAL(ring, krl_number(dat, "HC_RING_Q\\[(\\d+)\\]"));
  LONGS_EQUAL(ring, krl_number(dat, "HC_RING_SPD\\[(\\d+)\\]"));
  const long slots = krl_number(dat, "HC_JOB_SLOTS=(\\d+)");
  LONGS_EQUAL(slots, krl_number(dat, "HC_JOB_ID\\[(\\d+)\\]"));
  LONGS_EQUAL(krl_number(dat, "HC_EV_SLOTS=(\\d+)"), krl_number(dat, "HC_EV_ID\\[(\\d+)\\]"));
  // One job running while the next is complete in the ring, and the EKI memory holds a whole
  // job that waits for ring room.
  CHECK_TRUE(ring >= 2 * max_points);
  CHECK_TRUE(c.buffering_limit >= hw::kMaxWaypoints);
  // A transfer is five jobs sent at once (docs/motion.md): 5 x 135 measured points fit the
  // ring; five of the largest fit the ring and the EKI memory together.
  CHECK_TRUE(ring >= 5 * 135);  // motion_planning_test JobsFitKuka measures the real ones
  CHECK_TRUE(static_cast<std::size_t>(ring) + c.buffering_limit >= 5 * hw::kMaxWaypoints);
  // The largest job with full-precision joint values fits one EKI message (BUFFSIZE).
  hw::MotionJob job;
  job.id = 4294967295U;
  job.type = hw::JobType::kPlace;
  job.part = "EXHAUST TURBINE";
  job.joint_count = 6;
  for (std::size_t k = 0; k < hw::kMaxWaypoints; ++k) {
    const double v = -2.9670597283903604 + 1e-15 * static_cast<double>(k);
    job.points.push_back(hw::Waypoint{{v, v, v, v, v, v, 0}, 0.1234});
  }
  const std::size_t bytes = hw::encode_job(job).size() + 1;
  std::printf("\nlargest job %zu bytes, BUFFSIZE %zu\n", bytes, c.buffsize_bytes);
  CHECK_TRUE(bytes <= c.buffsize_bytes);
}

TEST_GROUP(EkiConfigFile) {
  std::string text;
  sim::EkiConfig c;
  std::string error;
  void setup() override { text = read_text(sim::default_eki_config_file()); }
  void replace(const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    CHECK_TRUE_TEXT(at != std::string::npos, from.c_str());
    text.replace(at, from.size(), to);
  }
};

TEST(EkiConfigFile, AFileThatIsNotWellFormedIsRefusedNamingTheLine) {
  replace("</INTERNAL>", "</INTERNL>");
  CHECK_FALSE(sim::parse_eki_config(text, "HcJobs.xml", &c, &error));
  STRCMP_CONTAINS("HcJobs.xml:", error.c_str());
  STRCMP_CONTAINS("mismatched tag", error.c_str());
}

TEST(EkiConfigFile, AMissingPortIsRefusedNamingTheElement) {
  replace("<PORT>54600</PORT>", "");
  CHECK_FALSE(sim::parse_eki_config(text, "HcJobs.xml", &c, &error));
  STRCMP_CONTAINS("ETHERNETKRL/CONFIGURATION/INTERNAL/PORT is missing", error.c_str());
}

TEST(EkiConfigFile, ABufferLimitOutsideEthernetKrlsRangeIsRefused) {
  replace("<BUFFSIZE Limit=\"65534\"/>", "<BUFFSIZE Limit=\"100000\"/>");
  CHECK_FALSE(sim::parse_eki_config(text, "HcJobs.xml", &c, &error));
  STRCMP_CONTAINS("BUFFSIZE", error.c_str());
}

TEST(EkiConfigFile, AFieldTheHostSendsButTheFileDoesNotDeclareIsNamed) {
  replace("<ELEMENT Tag=\"Job/@n\" Type=\"INT\"/>", "");
  CHECK_TRUE_TEXT(sim::parse_eki_config(text, "HcJobs.xml", &c, &error), error.c_str());
  CHECK_FALSE(sim::check_codec_paths(c, &error));
  STRCMP_CONTAINS("the host sends Job/@n", error.c_str());
}

TEST(EkiConfigFile, KukaSimServesThePortTheFileNames) {
  // A port of the kernel's choice that is free now, written into a copy of the shipped file.
  auto probe = std::make_unique<sim::KukaSim>(
      [] {
        sim::KukaSimConfig k;
        k.modbus_port = -1;
        k.motion_port = 0;
        k.log_path = "-";
        return k;
      }(),
      [] {
        safety::RobotModel m;
        std::string e;
        (void)safety::load_robot_model(HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot", &m, &e);
        return m;
      }());
  CHECK_TRUE_TEXT(probe->start(&error), error.c_str());
  const int port = probe->motion_port();
  probe.reset();
  replace("<PORT>54600</PORT>", "<PORT>" + std::to_string(port) + "</PORT>");
  const std::string file = temp_file("port_" + std::to_string(port));
  std::ofstream(file) << text;
  sim::KukaSimConfig k;
  k.modbus_port = -1;
  k.log_path = "-";
  k.eki_config_file = file;  // motion_port stays kMotionPortFromEki
  safety::RobotModel m;
  std::string e;
  CHECK_TRUE(safety::load_robot_model(HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot", &m, &e));
  sim::KukaSim s(k, m);
  CHECK_TRUE_TEXT(s.start(&error), error.c_str());
  LONGS_EQUAL(port, s.motion_port());
  s.stop();
  fs::remove(file);
}

TEST(EkiConfigFile, KukaSimRejectsJobsBeyondTheFilesBufferingAndBuffsizeLimits) {
  replace("<BUFFERING Mode=\"FIFO\" Limit=\"512\"/>", "<BUFFERING Mode=\"FIFO\" Limit=\"4\"/>");
  replace("<BUFFSIZE Limit=\"65534\"/>", "<BUFFSIZE Limit=\"400\"/>");
  const std::string file = temp_file("limit4");
  std::ofstream(file) << text;
  sim::KukaSimConfig k;
  k.modbus_port = -1;
  k.motion_port = 0;
  k.log_path = "-";
  k.eki_config_file = file;
  safety::RobotModel m;
  std::string e;
  CHECK_TRUE(safety::load_robot_model(HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot", &m, &e));
  sim::KukaSim s(k, m);
  CHECK_TRUE_TEXT(s.start(&error), error.c_str());
  hw::MotionClient client;
  CHECK(client.connect("127.0.0.1", static_cast<std::uint16_t>(s.motion_port()), 1000) ==
        hw::MotionStatusCode::kOk);
  hw::MotionJob job;
  job.id = 31;
  job.part = "MAIN FAN";
  job.joint_count = 6;
  for (int i = 0; i < 5; ++i) job.points.push_back(hw::Waypoint{{0.01 * i, 0, 0, 0, 0, 0, 0}, 0.5});
  CHECK(client.send(job) == hw::MotionStatusCode::kOk);
  hw::MotionStatus st;
  CHECK(client.receive(2000, &st) == hw::MotionStatusCode::kOk);
  LONGS_EQUAL(31, st.job_id);
  CHECK(st.state == hw::JobState::kRejected);
  STRCMP_CONTAINS("job has 5 points; the BUFFERING Limit", st.message.c_str());
  job.points.resize(4);
  job.id = 32;
  CHECK(client.send(job) == hw::MotionStatusCode::kOk);
  CHECK(client.receive(2000, &st) == hw::MotionStatusCode::kOk);
  CHECK(st.state == hw::JobState::kQueued);  // four fit
  job.id = 33;
  job.part.assign(300, 'P');  // the same job, now longer than 400 bytes
  CHECK(client.send(job) == hw::MotionStatusCode::kOk);
  CHECK(client.receive(2000, &st) == hw::MotionStatusCode::kOk);
  CHECK(st.state == hw::JobState::kRejected);
  STRCMP_CONTAINS("exceeds the BUFFSIZE Limit 400", st.message.c_str());
  client.close();
  s.stop();
  fs::remove(file);
}

namespace {
// Runs the kuka_sim executable (bounded by coreutils' timeout) and returns its exit status.
int run_kuka_sim(const std::string& args, std::string* output) {
  const std::string cmd =
      "timeout 20 " HC_KUKA_SIM " --modbus-port -1 --motion-port 0 --log - " + args + " 2>&1";
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return -1;
  char buf[512];
  output->clear();
  while (std::fgets(buf, sizeof(buf), p) != nullptr) *output += buf;
  const int st = ::pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}
}  // namespace

TEST(EkiConfigFile, KukaSimRefusesToStartWithABrokenFileAndSaysWhy) {
  replace("</RECEIVE>", "");
  const std::string file = temp_file("broken");
  std::ofstream(file) << text;
  std::string out;
  LONGS_EQUAL(1, run_kuka_sim("--eki-config " + file, &out));
  STRCMP_CONTAINS((file + ":").c_str(), out.c_str());  // the file and the line
  STRCMP_CONTAINS("mismatched tag", out.c_str());
  LONGS_EQUAL(1, run_kuka_sim("--eki-config /nonexistent/HcJobs.xml", &out));
  STRCMP_CONTAINS("/nonexistent/HcJobs.xml: cannot open", out.c_str());
  fs::remove(file);
}
