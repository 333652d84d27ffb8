// The host stand-in of the tests that run safety_mcu as a process: a thread that sends one
// authenticated HumanSpheres frame (one person, a 10-sphere body) and one "hold still" RobotPlan
// per period over UDP with the protocol library, receives safety_mcu's frames and echoes its
// session id as planner_host's SafetyLink does (the connection id of the newest authenticated
// frame from the peer, protocol v2). FrameSender is its sending half, for tests that forge frames.
//
// Test-only. Ids as in config/safety_mcu.conf: host 1, safety_mcu 2. The key is the one of a key
// file of 64 'a' (test_key()). Constructors throw std::runtime_error when the socket cannot be
// opened. FakeHost's accessors are thread-safe; FrameSender is not.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

#include "hybridcell/protocol/frame.hpp"
#include "hybridcell/protocol/udp.hpp"

namespace hybridcell::test {

inline constexpr std::uint16_t kHostId = 1;
inline constexpr std::uint16_t kSafetyMcuId = 2;

// 32 bytes of 0xAA: what safety_mcu reads from a key file of 64 'a'.
protocol::Key test_key();

// Encodes frames from the host (kHostId -> kSafetyMcuId) and sends them from one UDP endpoint.
class FrameSender {
 public:
  // `last_sequence`: the first frame gets last_sequence + 1.
  FrameSender(const protocol::UdpConfig& udp, const protocol::Key& key,
              std::uint32_t last_sequence = 0);
  // Sends `p` stamped with protocol::monotonic_us(). True when it encoded (the datagram's fate is
  // the network's, as for any UDP send).
  bool send(const protocol::Payload& p, std::uint64_t connection_id,
            std::uint64_t echo_connection_id = 0);
  protocol::UdpEndpoint& endpoint() { return udp_; }
  const protocol::Key& key() const { return key_; }

 private:
  protocol::Key key_;
  protocol::UdpEndpoint udp_;
  std::array<std::uint8_t, protocol::kMaxFrameSize> buf_{};
  std::uint32_t seq_ = 0;
};

struct FakeHostConfig {
  int bind_port = 0;                 // this host's UDP port (safety_mcu's host_port, or a relay's)
  int peer_port = 0;                 // where the frames go: safety_mcu's bind_port or a relay
  std::uint64_t period_us = 33'333;  // one spheres and one plan frame per period (30 Hz)
  // Order within a period: the plan first, then the spheres (true), so that the last datagram
  // before a fault window is a spheres frame; or the spheres first (false).
  bool spheres_last = true;
};

class FakeHost {
 public:
  explicit FakeHost(const FakeHostConfig& config);
  ~FakeHost();
  FakeHost(const FakeHost&) = delete;
  FakeHost& operator=(const FakeHost&) = delete;

  // The person stands beside the stretched arm (x 0.5, y 0.3 m; true) or 6 m away (false, the
  // start).
  void human_near(bool near) { near_.store(near); }
  // Paused (true): nothing is sent, safety_mcu's data go stale; false: sending resumes at once.
  void pause(bool paused) { paused_.store(paused); }

  // From the newest SafetyStatus received: its mode (kFault before the first) and reasons.
  protocol::SafetyMode mode() const { return static_cast<protocol::SafetyMode>(mode_.load()); }
  std::uint32_t reasons() const { return reasons_.load(); }
  int faults_seen() const { return faults_seen_.load(); }  // SafetyStatus frames saying FAULT

 private:
  void loop();
  void send_spheres();
  void send_plan();
  void receive();

  FakeHostConfig config_;
  FrameSender sender_;
  std::array<std::uint8_t, protocol::kMaxFrameSize> rx_{};
  protocol::Frame frame_;
  std::uint64_t connection_ = 0;
  std::uint64_t peer_session_ = 0;  // safety_mcu's connection id, echoed
  std::atomic<bool> near_{false};
  std::atomic<bool> paused_{false};
  std::atomic<bool> stop_{false};
  std::atomic<int> mode_{static_cast<int>(protocol::SafetyMode::kFault)};
  std::atomic<std::uint32_t> reasons_{0};
  std::atomic<int> faults_seen_{0};
  std::thread thread_;
};

}  // namespace hybridcell::test
