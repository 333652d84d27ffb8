// planner_host's end of the black channel to safety_mcu: one UDP socket bound to the host address
// safety_mcu expects (it accepts frames only from there), one connection id and one sequence for
// everything the host sends (HumanSpheres from the tracking thread, RobotPlan from the robot
// thread), and a receive thread that keeps safety_mcu's latest SafetyStatus and its session id:
// every frame sent echoes the connection id of the safety_mcu heard last (protocol v2 session
// binding), so frames sent before the first status arrives, or to a restarted safety_mcu before
// its new id is heard, are refused there and the robot stays stopped.
// send() is thread-safe (a mutex around encode + sendto; never blocks on the network).
// Frames that fail decoding or come from the wrong id are counted and dropped.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "hybridcell/protocol/frame.hpp"
#include "hybridcell/protocol/udp.hpp"

namespace hybridcell::cell {

struct SafetyLinkConfig {
  std::string bind_address;  // host_bind
  std::uint16_t bind_port = 0;
  std::string peer_address;  // safety_mcu
  std::uint16_t peer_port = 0;
  std::string key_file;      // 64 hex digits; empty = unauthenticated (refused unless allow_no_key)
  bool allow_no_key = false;
  std::uint16_t own_id = 1, peer_id = 2;
};

struct SafetyReading {
  protocol::SafetyStatus status;
  std::uint64_t received_us = 0;  // CLOCK_MONOTONIC
};

class SafetyLink {
 public:
  // Opens the socket and loads the key; throws std::runtime_error naming the problem.
  explicit SafetyLink(const SafetyLinkConfig& config);
  ~SafetyLink();
  SafetyLink(const SafetyLink&) = delete;
  SafetyLink& operator=(const SafetyLink&) = delete;

  // Encodes and sends; false when encoding or the send failed (counted).
  bool send(const protocol::Payload& payload, std::uint64_t now_us);
  // The newest status, if any arrived.
  [[nodiscard]] std::optional<SafetyReading> latest() const;
  [[nodiscard]] std::uint64_t send_failures() const { return send_failures_; }
  [[nodiscard]] std::uint64_t bad_frames() const { return bad_frames_; }

 private:
  void receive_loop();
  protocol::UdpEndpoint udp_;
  protocol::Key key_;
  protocol::FrameHeader header_;
  std::uint16_t peer_id_;
  std::mutex send_mutex_;
  mutable std::mutex status_mutex_;
  std::optional<SafetyReading> latest_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> peer_session_{0};
  std::atomic<std::uint64_t> send_failures_{0}, bad_frames_{0};
  std::thread thread_;
};

}  // namespace hybridcell::cell
