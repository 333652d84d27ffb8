// SocketCAN robot link: raw CAN socket, classical 8-byte frames, the map in fieldbus_map.hpp.
//
// configure() opens a non-blocking CAN_RAW socket bound to `interface`, with receive filters
// for the controller's frames only (0x180..0x187) and an error filter for bus-off, controller
// and protocol errors. read() drains at most kMaxFramesPerRead frames without blocking and
// commits a snapshot when a status frame completes a set of joint frames with the same rolling
// counter. write() sends one command frame (non-blocking). Neither allocates.
//
// Error priority of one read: kBusOff > kCrcError > kCounterError > kProtocolError > kStaleData.
// Bus-off latches until the kernel reports the controller restarted (CAN_ERR_RESTARTED).
// Thread-safety: one thread only.
#pragma once

#include <cstdint>
#include <string>

#include "hybridcell/hw/fieldbus_map.hpp"
#include "hybridcell/hw/robot_link.hpp"

namespace hybridcell::hw {

struct CanLinkConfig {
  std::string interface = "vcan0";
  std::uint8_t joint_count = 6;          // joint frames expected per controller cycle
  std::uint32_t stale_after_us = 12000;  // no complete snapshot this long => kStaleData
  std::uint8_t max_counter_step = 3;     // a larger jump between snapshots => kCounterError
};

class CanLink final : public RobotLink {
 public:
  static constexpr int kMaxFramesPerRead = 64;

  explicit CanLink(const CanLinkConfig& config);
  ~CanLink() override;
  CanLink(const CanLink&) = delete;
  CanLink& operator=(const CanLink&) = delete;

  // kConfigError: no AF_CAN in this kernel, unknown interface, joint_count out of 1..7.
  [[nodiscard]] LinkStatus configure() override;
  [[nodiscard]] LinkStatus activate() override;
  [[nodiscard]] LinkStatus deactivate() override;
  [[nodiscard]] LinkStatus finalize() override;

  // kOk, kWrongState, kBusOff, kCrcError, kCounterError, kProtocolError, kStaleData,
  // kDisconnected (interface went down).
  [[nodiscard]] LinkStatus read(std::uint64_t now_us, safety::RobotState* state) override;
  // kOk, kWrongState, kTimeout (tx queue full), kBusOff, kDisconnected.
  [[nodiscard]] LinkStatus write(std::uint64_t now_us, const safety::StopCommand& cmd) override;

  LinkState state() const override { return state_; }
  const LinkCounters& counters() const override { return counters_; }
  const ControllerReport& last_report() const { return report_; }
  int last_errno() const { return last_errno_; }

 private:
  void handle_error_frame(std::uint32_t can_id, const std::uint8_t* data);
  bool commit(std::uint8_t counter, std::uint64_t now_us, bool* counter_jump);

  CanLinkConfig config_;
  LinkState state_ = LinkState::kUnconfigured;
  LinkCounters counters_;
  int fd_ = -1;
  int last_errno_ = 0;
  bool bus_off_ = false;
  std::uint8_t tx_counter_ = 0;

  ControllerReport pending_;
  std::uint8_t pending_counter_[safety::kMaxRobotJoints] = {};
  std::uint8_t pending_mask_ = 0;
  ControllerReport report_;
  bool have_snapshot_ = false;
  std::uint8_t last_counter_ = 0;
  std::uint64_t last_snapshot_us_ = 0;
};

}  // namespace hybridcell::hw
