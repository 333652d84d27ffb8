// One safety cycle of the process, wiring the core to its I/O: drain the protocol socket
// through the receiver checker, read the robot link, decide, write the command, send SafetyStatus
// (and every N cycles a Heartbeat) to the host. Corrupt, truncated, late, implausible frames
// count as rejected (the monitor faults on a second within its window); repeated, reordered,
// replayed and forged frames and foreign datagrams are only dropped and counted (`ignored`).
//
// Everything is allocated in the constructor; run() never allocates, throws or blocks (the
// socket is non-blocking, the link's read/write are bounded by its response timeout) and
// drains at most kMaxDatagramsPerCycle datagrams. Not thread-safe. Borrows link and endpoint.
#pragma once

#include <array>
#include <cstdint>

#include "hybridcell/hw/robot_link.hpp"
#include "hybridcell/protocol/checker.hpp"
#include "hybridcell/protocol/frame.hpp"
#include "hybridcell/protocol/udp.hpp"
#include "hybridcell/safety/safety_monitor.hpp"

namespace hybridcell::safety::app {

inline constexpr std::size_t kMaxDatagramsPerCycle = 64;

struct CycleIoConfig {
  std::uint16_t own_id = 2;
  std::uint16_t host_id = 1;
  protocol::Key key;
  std::uint64_t max_frame_age_us = 50'000;
  std::uint32_t heartbeat_every_cycles = 25;
  // Random per process start, never 0: the session nonce the host must echo in every frame
  // (CheckerConfig::own_connection_id), so frames of another boot are refused.
  std::uint64_t connection_id = 1;
};

struct CycleIoCounters {
  std::uint32_t datagrams = 0;
  std::uint32_t accepted_spheres = 0;
  std::uint32_t accepted_plans = 0;
  std::uint32_t accepted_heartbeats = 0;
  std::uint32_t rejected = 0;  // counted towards the monitor's reject-window FAULT
  std::uint32_t ignored = 0;   // repeated, old, forged, other session, foreign address: dropped
  std::uint32_t drain_limit_hits = 0;  // more than kMaxDatagramsPerCycle waiting
  std::uint32_t discarded_at_start = 0;  // queued before the loop started (discard_queued)
  std::uint32_t send_failures = 0;
  std::uint32_t link_read_failures = 0;
  std::uint32_t link_write_failures = 0;
  hw::LinkStatus last_link_error = hw::LinkStatus::kOk;
  protocol::Verdict last_reject = protocol::Verdict::kAccept;
};

class SafetyCycle {
 public:
  SafetyCycle(const RobotModel& model, const MonitorConfig& monitor, const CycleIoConfig& io,
              hw::RobotLink* link, protocol::UdpEndpoint* endpoint);

  // `now_us`: this cycle's monotonic time (every internal timer); `protocol_now_us`: the same
  // instant in the protocol time base (frame stamps, capture and plan times; kSameClock when
  // that base is the monotonic clock); `overrun`: the previous cycle missed its deadline;
  // `reset_input` / `start_input`: levels of the local, authorised reset and start inputs.
  const CycleResult& run(std::uint64_t now_us, std::uint64_t protocol_now_us, bool overrun,
                         bool reset_input, bool start_input);
  // One clock for both (time_base = monotonic), no start input.
  const CycleResult& run(std::uint64_t now_us, bool overrun, bool reset_input) {
    return run(now_us, kSameClock, overrun, reset_input, false);
  }
  // Before the first run(): the heartbeat of the last start-up command written to the link.
  void continue_heartbeat(std::uint16_t last_sent) { monitor_.continue_heartbeat(last_sent); }

  // Drops, unchecked, up to `max_datagrams` datagrams that queued in the socket before the loop
  // started (while the robot link was coming up, up to 5 s): they are stale by then, and
  // judging them would count them as rejected "too old" frames and latch FAULT at start-up.
  // Fresh frames follow at the host's rate. Call once, before the first run().
  std::uint32_t discard_queued(std::size_t max_datagrams);

  const CycleIoCounters& io_counters() const { return counters_; }
  const SafetyMonitor& monitor() const { return monitor_; }
  const protocol::ReceiverChecker& checker() const { return checker_; }

 private:
  std::uint32_t drain(std::uint64_t now_us, std::uint64_t protocol_now_us);
  void send_status(std::uint64_t protocol_now_us, const CycleResult& r);

  SafetyMonitor monitor_;
  CycleIoConfig io_;
  hw::RobotLink* link_;
  protocol::UdpEndpoint* endpoint_;
  protocol::ReceiverChecker checker_;
  RobotState robot_;
  bool last_write_ok_ = true;
  std::uint32_t send_seq_ = 0;
  std::uint32_t last_spheres_seq_ = 0;
  std::uint32_t last_plan_seq_ = 0;
  std::uint32_t heartbeat_counter_ = 0;
  std::uint64_t cycles_ = 0;
  protocol::Frame rx_frame_;
  protocol::SafetyStatus status_;
  std::array<std::uint8_t, protocol::kMaxFrameSize> rx_buf_{};
  std::array<std::uint8_t, protocol::kMaxFrameSize> tx_buf_{};
  CycleIoCounters counters_;
};

}  // namespace hybridcell::safety::app
