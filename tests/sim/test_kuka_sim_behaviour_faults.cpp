// kuka_sim's behaviour faults arrive through the motion channel's <Fault kind="..." ms="..."/>
// request (the seam CellRig::inject_robot_fault uses): an in-process KukaSim on loopback, no bus.
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "hybridcell/hw/motion_client.hpp"
#include "hybridcell/sim/kuka_sim.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using sim::BehaviourFault;

TEST_GROUP(KukaSimBehaviourFaults) {
  std::unique_ptr<sim::KukaSim> kuka;

  void setup() override {
    safety::RobotModel robot;
    std::string error;
    CHECK_TRUE_TEXT(
        safety::load_robot_model(HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot", &robot, &error),
        error.c_str());
    sim::KukaSimConfig c;
    c.modbus_port = -1;
    c.motion_port = 0;
    c.log_path = "-";
    kuka = std::make_unique<sim::KukaSim>(c, robot);
    CHECK_TRUE_TEXT(kuka->start(&error), error.c_str());
  }
  void teardown() override { kuka->stop(); }

  bool request(const std::string& kind, std::uint32_t ms) const {
    hw::MotionClient client;
    if (client.connect("127.0.0.1", static_cast<std::uint16_t>(kuka->motion_port()), 1000) !=
        hw::MotionStatusCode::kOk) {
      return false;
    }
    hw::FaultRequest f;
    f.kind = kind;
    f.ms = ms;
    return client.send_fault(f) == hw::MotionStatusCode::kOk;
  }
  // Polls the model's fault for up to `timeout_ms` (the motion thread polls every 10 ms).
  bool becomes(BehaviourFault f, int timeout_ms) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (kuka->behaviour_fault() != f) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }
};

TEST(KukaSimBehaviourFaults, EachFaultRequestReachesTheControllerAndNoneClearsIt) {
  const std::pair<const char*, BehaviourFault> kinds[] = {
      {"ignore_stop2", BehaviourFault::kIgnoreStop2},
      {"no_brake", BehaviourFault::kNoBrake},
      {"slow_brake", BehaviourFault::kSlowBrake},
      {"qd_zero", BehaviourFault::kQdZero},
      {"freeze_state", BehaviourFault::kFreezeState},
      {"ignore_override", BehaviourFault::kIgnoreOverride}};
  for (const auto& [name, kind] : kinds) {
    CHECK_TRUE(request(name, 0));
    CHECK_TRUE_TEXT(becomes(kind, 1000), name);
    CHECK_TRUE(request("none", 0));
    CHECK_TRUE_TEXT(becomes(BehaviourFault::kNone, 1000), name);
  }
}

TEST(KukaSimBehaviourFaults, AFaultRequestWithADurationEndsOnItsOwn) {
  const auto sent = std::chrono::steady_clock::now();
  CHECK_TRUE(request("no_brake", 100));
  CHECK_TRUE(becomes(BehaviourFault::kNoBrake, 1000));
  CHECK_TRUE(becomes(BehaviourFault::kNone, 2000));
  CHECK_TRUE(std::chrono::steady_clock::now() - sent >= std::chrono::milliseconds(100));
}
