// Fault table, robot side: kuka_sim's fault requests (over its motion channel) while the cell
// runs. safety_mcu must latch FAULT (fieldbus reason) within the bound its configuration
// implies, and the robot must brake (stop 1), confirmed from kuka_sim's own log: through
// safety_mcu's command where the bus still carries it, else through kuka_sim's heartbeat
// watchdog. Each fault is repeated; the cell is reset with the local reset input in between.
#include <algorithm>
#include <string>

#include "cell_rig.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "process_util.hpp"
#include "row_checks.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::test;
namespace protocol = hybridcell::protocol;

namespace {

constexpr double kStaleAfterMs = 12.0;        // ModbusLink: heartbeat unchanged this long
constexpr double kFieldbusTimeoutMs = 1.5;    // fieldbus_timeout_us
constexpr double kControllerWatchdogMs = 8;   // kuka_sim --heartbeat-timeout-ms default (2 cycles)

struct RobotRow {
  const char* row;
  const char* kind;
  std::uint32_t ms;    // fault duration (0: until cleared, or once)
  double mcu_bound;    // injection -> safety_mcu FAULT
  double robot_bound;  // injection -> kuka_sim stop 1
};

// The fault shows at kuka_sim's next controller cycle, safety_mcu sees it at its next read.
constexpr double kNextReadMs = kControllerCycleMs + kCycleMs;

void robot_row(const RobotRow& r) {
  CellRig rig({false, {}, true, {}});
  RowPlan plan;
  plan.extra_attempts = 5;
  plan.settle_ms = 300;
  plan.require_released = true;
  plan.wait_ms = 3000;
  plan.inject = [&] { CHECK_TRUE(rig.inject_robot_fault(r.kind, r.ms)); };
  // The fault stays on while the robot's reaction is awaited (a stall must last for kuka_sim's
  // own watchdog to brake): the judge clears it.
  plan.judge = [&](const Attempt& a) {
    const ModeEvent& e = a.left_run;
    CHECK_TRUE_TEXT(e.t_us != 0, "safety_mcu stayed in RUN");
    CHECK_EQUAL(std::string("FAULT"), e.mode);
    // The controller braked on its own before safety_mcu read the fault: its heartbeat watchdog,
    // tripped by a stalled safety_mcu on the loaded machine. A stall outcome, checked as one.
    const bool controller_first = (e.faults & protocol::kReasonFieldbus) == 0 &&
                                  (e.faults & protocol::kReasonControllerStopped) != 0;
    if (controller_first) {
      const Sample s = stall_sample(rig, a, 50);
      CHECK_TRUE(rig.inject_robot_fault("none", 0));
      return s;
    }
    CHECK_TRUE(e.faults & protocol::kReasonFieldbus);
    RobotEvent stop{};
    for (int i = 0; i < 100 && stop.t_us == 0; ++i) {
      for (const RobotEvent& x : rig.robot()) {
        if (x.t_us >= a.t0_us && (x.stop == "stop1_braking" || x.stop == "stop1_off")) {
          stop = x;
          break;
        }
      }
      sleep_ms(5);
    }
    CHECK_TRUE_TEXT(stop.t_us != 0, "kuka_sim logged no stop 1");
    CHECK_TRUE(rig.inject_robot_fault("none", 0));
    Sample s;
    s.ms = static_cast<double>(e.t_us - a.t0_us) / 1000.0;
    s.robot_ms = static_cast<double>(stop.t_us - a.t0_us) / 1000.0;
    s.pause_ms = r.ms > 0 && std::string(r.kind) != "slow" ? static_cast<int>(r.ms) : 50;
    // An in-budget stall of safety_mcu, or a late cycle of kuka_sim (which shows the fault and
    // brakes), may delay the reaction.
    s.allowance_ms = robot_stall_allowance_ms(rig, a.t0_us, stop.t_us);
    return s;
  };
  check_row(r.row, "fault injected -> safety_mcu FAULT", run_row(rig, plan), r.mcu_bound,
            "fault injected -> kuka_sim stop 1", r.robot_bound);
}

}  // namespace

TEST_GROUP(RobotFaults){};

TEST(RobotFaults, AWrongStateCrcFaultsAtTheNextReadAndTheCommandBrakesTheRobot) {
  robot_row({"kuka_sim wrong CRC", "wrong_crc", 300, kNextReadMs, kNextReadMs + kControllerCycleMs});
}

TEST(RobotFaults, AHeartbeatJumpFaultsAtTheNextReadAndTheCommandBrakesTheRobot) {
  robot_row({"kuka_sim counter jump", "counter_jump", 0, kNextReadMs,
             kNextReadMs + kControllerCycleMs});
}

TEST(RobotFaults, FrozenJointValuesFaultOnceTheStateIsStaleAndTheCommandBrakesTheRobot) {
  robot_row({"kuka_sim frozen state", "freeze", 300, kStaleAfterMs + kNextReadMs,
             kStaleAfterMs + kNextReadMs + kControllerCycleMs});
}

TEST(RobotFaults, SlowAnswersTimeOutAndTheControllerBrakesOnItsOwn) {
  robot_row({"kuka_sim slow answers (3 ms)", "slow", 3, kCycleMs + kFieldbusTimeoutMs + kCycleMs,
             kControllerWatchdogMs + kControllerCycleMs});
}

TEST(RobotFaults, AStalledControllerTimesOutAndItsWatchdogBrakesTheRobot) {
  robot_row({"kuka_sim stall", "stall", 300, kCycleMs + kFieldbusTimeoutMs + kCycleMs,
             kControllerWatchdogMs + kControllerCycleMs});
}

TEST(RobotFaults, ADroppedConnectionFaultsAndTheControllerWatchdogBrakesTheRobot) {
  robot_row({"kuka_sim disconnect", "disconnect", 300, kCycleMs + kCycleMs,
             kControllerWatchdogMs + kControllerCycleMs});
}
