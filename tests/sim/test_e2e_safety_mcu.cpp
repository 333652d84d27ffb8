// End to end over the Modbus link: the safety_mcu executable commands the kuka_sim executable,
// and this test plays the host (authenticated HumanSpheres + RobotPlan over UDP) and watches
// the robot through a second, read-only Modbus client of kuka_sim. A human stepping into the
// robot stops it (stop 2, braking as configured); it resumes only after the separation has been
// clear for the hold time; a frozen controller state makes safety_mcu stop, never RUN.
// The cell is started as an operator would: safety_mcu comes up in STOP (stop 2) and releases
// the robot once the host's data is good; a FAULT on the way is cleared by the local reset.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>

#include "fake_host.hpp"
#include "hybridcell/hw/modbus_link.hpp"
#include "hybridcell/hw/motion_client.hpp"
#include "hybridcell/protocol/clock.hpp"
#include "process_util.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using hybridcell::protocol::monotonic_us;
using Clock = std::chrono::steady_clock;

namespace {

int free_port(int type) { return hybridcell::test::free_loopback_port(type); }

std::string set_key(std::string text, const std::string& key, const std::string& value) {
  const std::size_t at = text.find("\n" + key + " ");
  CHECK_TRUE(at != std::string::npos);
  const std::size_t end = text.find('\n', at + 1);
  text.replace(at + 1, end - at - 1, key + " = " + value);
  return text;
}

pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// The host side: spheres, then a "hold still" plan, every 33 ms; SafetyStatus frames received.
using Host = test::FakeHost;
test::FakeHostConfig host_config(int host_port, int mcu_port) {
  test::FakeHostConfig c;
  c.bind_port = host_port;
  c.peer_port = mcu_port;
  c.period_us = 33'000;
  c.spheres_last = false;
  return c;
}

}  // namespace

TEST_GROUP(SafetyMcuWithKukaSim) {
  std::string dir;
  pid_t sim = -1;
  pid_t mcu = -1;
  int modbus_port = 0, motion_port = 0, mcu_port = 0, host_port = 0;
  std::unique_ptr<hw::ModbusLink> observer;

  void setup() override {
    char tmpl[] = "/tmp/hc_e2e.XXXXXX";
    dir = mkdtemp(tmpl);
    modbus_port = free_port(SOCK_STREAM);
    motion_port = free_port(SOCK_STREAM);
    mcu_port = free_port(SOCK_DGRAM);
    host_port = free_port(SOCK_DGRAM);
    std::ifstream in(HC_SOURCE_DIR "/config/safety_mcu.conf");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string conf = ss.str();
    conf = set_key(conf, "robot_file", HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot");
    conf = set_key(conf, "bind_port", std::to_string(mcu_port));
    conf = set_key(conf, "host_port", std::to_string(host_port));
    conf = set_key(conf, "key_file", dir + "/key");
    conf = set_key(conf, "modbus.port", std::to_string(modbus_port));
    conf = set_key(conf, "rt_priority", "0");
    conf = set_key(conf, "cpu", "-1");
    conf = set_key(conf, "lock_memory", "false");
    std::ofstream(dir + "/safety_mcu.conf") << conf;
    std::ofstream(dir + "/key") << std::string(64, 'a') << "\n";
    chmod((dir + "/key").c_str(), 0600);
    sim = spawn({HC_KUKA_SIM, "--modbus-port", std::to_string(modbus_port), "--motion-port",
                 std::to_string(motion_port), "--log", dir + "/kuka_sim.log"},
                dir + "/kuka_sim.out");
    mcu = spawn({HC_SAFETY_MCU, "--config", dir + "/safety_mcu.conf", "--run-for", "30"},
                dir + "/safety_mcu.out");
    hw::ModbusLinkConfig oc;
    oc.port = static_cast<std::uint16_t>(modbus_port);
    oc.stale_after_us = 100000;
    observer = std::make_unique<hw::ModbusLink>(oc);
    CHECK(observer->configure() == hw::LinkStatus::kOk);
    CHECK(observer->activate() == hw::LinkStatus::kOk);
  }
  void teardown() override {
    observer.reset();
    for (pid_t p : {mcu, sim}) {
      if (p > 0) {
        kill(p, SIGTERM);
        waitpid(p, nullptr, 0);
      }
    }
    // Logs stay for a failed test (CppUTest reports the failure before teardown).
    if (!UtestShell::getCurrent()->hasFailed()) std::filesystem::remove_all(dir);
  }
  // Polls kuka_sim (every 2 ms, a second client beside safety_mcu) until `pred(state)` or timeout;
  // returns elapsed ms or -1.
  double until(double timeout_ms, const std::function<bool(const safety::RobotState&)>& pred) {
    const auto t0 = Clock::now();
    while (std::chrono::duration<double, std::milli>(Clock::now() - t0).count() < timeout_ms) {
      safety::RobotState st;
      if (observer->read(monotonic_us(), &st) == hw::LinkStatus::kOk && pred(st)) {
        return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return -1;
  }
  static bool wait_mode(Host & host, const std::function<bool(protocol::SafetyMode)>& pred,
                        int ms) {
    for (int i = 0; i < ms / 5; ++i) {
      if (pred(host.mode())) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
  static bool released(const safety::RobotState& s) { return s.stop == safety::StopState::kNone; }
  // Brings the cell to RUN as an operator would: safety_mcu starts commanding stop 2 (drives
  // stay on) and releases the robot once the host's data has been clear for the hold time. A
  // FAULT the loaded machine produces (one late Modbus answer suffices) is cleared with the
  // local reset input, which safety_mcu also forwards to the controller as its acknowledge.
  bool start_cell(Host & host) {
    for (int i = 0; i < 70; ++i) {  // ~20 s: on a loaded 2-core machine glitches recur
      if (until(300, released) >= 0) return true;
      if (host.mode() == protocol::SafetyMode::kFault) {
        test::operator_reset_and_start(dir + "/safety_mcu.ctl");
      }
    }
    return false;
  }
  // start_cell, then RUN seen in safety_mcu's status frames (they trail the robot by up to a
  // status period). A FAULT that latches in between (a late Modbus answer on a loaded machine;
  // CI saw one) is reset and the start repeated, so a fault test starts from a running cell.
  bool run_cell(Host & host) {
    for (int attempt = 0; attempt < 5; ++attempt) {
      if (!start_cell(host)) return false;
      if (wait_mode(
              host, [](protocol::SafetyMode m) { return m == protocol::SafetyMode::kRun; }, 1000))
        return true;
    }
    return false;
  }
};

// One attempt of the scenario; false when safety_mcu latched a FAULT before the release, which
// a loaded 2-core machine causes now and then (one Modbus answer later than 1.5 ms suffices,
// and safety_mcu latches every link error). Every attempt is checked: the stop bound always,
// a stall FAULT as one (its reason, the robot kept braked), the hold time when released.
static bool intrusion_attempt(TEST_GROUP_CppUTestGroupSafetyMcuWithKukaSim& g, Host& host) {
  using G = TEST_GROUP_CppUTestGroupSafetyMcuWithKukaSim;
  CHECK_TRUE(g.start_cell(host));  // clear cell: safety_mcu releases the robot
  const int faults0 = host.faults_seen();
  host.human_near(true);
  const double stop_ms = g.until(1000, [](const safety::RobotState& s) { return !G::released(s); });
  CHECK_TRUE(stop_ms >= 0);
  // Sphere frames every 33 ms, then one safety cycle, the fieldbus and one controller cycle.
  UT_PRINT(("human near -> kuka_sim stopping: " + std::to_string(stop_ms) + " ms").c_str());
  CHECK_TRUE(stop_ms < 33 + 3 * 4 + 50);
  const double holding_ms = g.until(1000, [](const safety::RobotState& s) {
    return s.stop == safety::StopState::kStop2Holding;  // stop 2, drives on
  });
  // safety_mcu reports STOP for the human, never RUN; its status trails by a few frames.
  CHECK_TRUE(G::wait_mode(
      host, [](protocol::SafetyMode m) { return m != protocol::SafetyMode::kRun; }, 500));
  host.human_near(false);
  const auto clear = Clock::now();
  const double released_ms = g.until(3000, G::released);
  const double held_ms = std::chrono::duration<double, std::milli>(Clock::now() - clear).count();
  if (host.faults_seen() != faults0 && released_ms < 0) {
    // A FAULT latched before the release (a late Modbus answer or an overrun of the loaded
    // machine): the required reaction to that stall, and checked as one: a stall's reason, and
    // the robot stayed braked (a latched FAULT never releases it). A FAULT after the release
    // leaves the hold-time check below valid. The hold time is measured on the next attempt.
    constexpr std::uint32_t kStall =
        protocol::kReasonFieldbus | protocol::kReasonOverrun | protocol::kReasonControllerStopped;
    CHECK_TRUE_TEXT((host.reasons() & kStall) != 0, "a FAULT without a stall's reason");
    CHECK_TRUE(g.until(200, G::released) < 0);
    UT_PRINT(
        "stall FAULT (load) kept the robot braked, checked; the cell is reset and tried again");
    return false;
  }
  CHECK_TRUE(holding_ms >= 0);
  CHECK_TRUE(released_ms >= 0);
  UT_PRINT(
      ("clear -> released after " + std::to_string(held_ms) + " ms (hold time 500 ms)").c_str());
  CHECK_TRUE(held_ms >= 500 - 40);  // the last near frame may be up to one frame older
  return true;
}

TEST(SafetyMcuWithKukaSim, HumanStepsInRobotStopsAndResumesOnlyAfterTheHoldTime) {
  Host host(host_config(host_port, mcu_port));
  bool done = false;
  for (int attempt = 0; attempt < 4 && !done; ++attempt) done = intrusion_attempt(*this, host);
  CHECK_TRUE(done);
}

// Each controller fault, injected while the cell runs, ends in a latched FAULT (fieldbus reason)
// and safety_mcu never commands RUN while the fault lasts.
static void expect_fault(TEST_GROUP_CppUTestGroupSafetyMcuWithKukaSim& g, const char* kind,
                         std::uint32_t ms) {
  Host host(host_config(g.host_port, g.mcu_port));
  CHECK_TRUE(g.run_cell(host));
  hw::MotionClient faults;
  CHECK(faults.connect("127.0.0.1", static_cast<std::uint16_t>(g.motion_port), 1000) ==
        hw::MotionStatusCode::kOk);
  hw::FaultRequest f;
  f.kind = kind;
  f.ms = ms;
  CHECK(faults.send_fault(f) == hw::MotionStatusCode::kOk);
  CHECK_TRUE(g.wait_mode(
      host, [](protocol::SafetyMode m) { return m != protocol::SafetyMode::kRun; }, 1000));
  CHECK(host.mode() == protocol::SafetyMode::kFault);
  // The fieldbus reason joins the latched causes (another cause, e.g. an overrun on a loaded
  // machine, may have latched first).
  bool fieldbus_reason = false;
  for (int i = 0; i < 200 && !fieldbus_reason; ++i) {
    fieldbus_reason = (host.reasons() & protocol::kReasonFieldbus) != 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  CHECK_TRUE(fieldbus_reason);
  for (int i = 0; i < 80; ++i) {  // never RUN again without a reset
    CHECK(host.mode() != protocol::SafetyMode::kRun);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

TEST(SafetyMcuWithKukaSim, FrozenControllerStateEndsInFault) {
  expect_fault(*this, "freeze", 1500);
}
TEST(SafetyMcuWithKukaSim, WrongStateCrcEndsInFault) { expect_fault(*this, "wrong_crc", 1500); }
TEST(SafetyMcuWithKukaSim, HeartbeatJumpEndsInFault) { expect_fault(*this, "counter_jump", 0); }
TEST(SafetyMcuWithKukaSim, SlowControllerEndsInFault) { expect_fault(*this, "slow", 3); }
TEST(SafetyMcuWithKukaSim, StalledControllerEndsInFault) { expect_fault(*this, "stall", 1500); }
TEST(SafetyMcuWithKukaSim, DisconnectMidRunEndsInFault) { expect_fault(*this, "disconnect", 500); }
