// Shared helpers of the safety_mcu suites: the shipped robot, scenes of human spheres, and a
// test-double robot link with injectable faults (only here, never in the product).
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "hybridcell/hw/robot_link.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "hybridcell/safety/robot_model.hpp"

namespace hybridcell::safety::testing {

RobotModel load_shipped_robot(const char* file = "kr6r900sixx.robot");

// One human of `count` spheres of radius `r` on a vertical line at (x, y), z from 0.2 m up.
protocol::HumanSpheres human_at(double x, double y, std::uint64_t capture_us, int count = 24,
                                float r = 0.08F);

// A robot state at rest in posture q (joint_count from the model).
RobotState state_at(const RobotModel& m, const JointVector& q);

class FakeRobotLink final : public hw::RobotLink {
 public:
  hw::LinkStatus configure() override;
  hw::LinkStatus activate() override;
  hw::LinkStatus deactivate() override;
  hw::LinkStatus finalize() override;
  hw::LinkStatus read(std::uint64_t now_us, RobotState* state) override;
  hw::LinkStatus write(std::uint64_t now_us, const StopCommand& cmd) override;
  hw::LinkState state() const override { return state_; }
  const hw::LinkCounters& counters() const override { return counters_; }

  RobotState robot;                                       // what read() reports
  StopCommand last_command;                               // what write() got last
  hw::LinkStatus fail_reads_with = hw::LinkStatus::kOk;   // injected read outcome
  hw::LinkStatus fail_writes_with = hw::LinkStatus::kOk;  // injected write outcome
  std::function<void()> during_read;                      // runs inside read(): a slow bus

 private:
  hw::LinkState state_ = hw::LinkState::kUnconfigured;
  hw::LinkCounters counters_;
};

}  // namespace hybridcell::safety::testing
