#include "fake_host.hpp"

#include <time.h>

#include <cerrno>
#include <random>
#include <stdexcept>
#include <string>
#include <variant>

#include "hybridcell/protocol/clock.hpp"

namespace hybridcell::test {
namespace {

protocol::UdpEndpoint open_or_throw(const protocol::UdpConfig& c) {
  protocol::UdpEndpoint udp;
  if (udp.open(c) != protocol::UdpStatus::kOk) {
    throw std::runtime_error("fake host: cannot open UDP port " + std::to_string(c.bind_port));
  }
  return udp;
}

protocol::UdpConfig udp_config(const FakeHostConfig& c) {
  protocol::UdpConfig u;
  u.bind_port = static_cast<std::uint16_t>(c.bind_port);
  u.peer_port = static_cast<std::uint16_t>(c.peer_port);
  return u;
}

void sleep_until_us(std::uint64_t t_us) {
  const timespec ts{static_cast<time_t>(t_us / 1'000'000u),
                    static_cast<long>(t_us % 1'000'000u) * 1000L};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

protocol::Key test_key() {
  protocol::Key k;
  k.present = true;
  k.bytes.fill(0xAA);
  return k;
}

FrameSender::FrameSender(const protocol::UdpConfig& udp, const protocol::Key& key,
                         std::uint32_t last_sequence)
    : key_(key), udp_(open_or_throw(udp)), seq_(last_sequence) {}

bool FrameSender::send(const protocol::Payload& p, std::uint64_t connection_id,
                       std::uint64_t echo_connection_id) {
  protocol::FrameHeader h;
  h.type = static_cast<protocol::MsgType>(p.index() + 1);
  h.source_id = kHostId;
  h.destination_id = kSafetyMcuId;
  h.connection_id = connection_id;
  h.echo_connection_id = echo_connection_id;
  h.sequence = ++seq_;
  h.timestamp_us = protocol::monotonic_us();
  std::size_t n = 0;
  if (protocol::encode(h, p, key_, buf_, &n) != protocol::DecodeStatus::kOk) return false;
  (void)udp_.send(std::span<const std::uint8_t>(buf_.data(), n));
  return true;
}

FakeHost::FakeHost(const FakeHostConfig& config)
    : config_(config), sender_(udp_config(config), test_key()) {
  std::random_device rd;
  connection_ = (static_cast<std::uint64_t>(rd()) << 32) | rd();
  thread_ = std::thread([this] { loop(); });
}

FakeHost::~FakeHost() {
  stop_.store(true);
  thread_.join();
}

void FakeHost::send_spheres() {
  protocol::HumanSpheres hs;
  hs.capture_time_us = protocol::monotonic_us();
  hs.human_count = 1;
  hs.humans[0].id = 1;
  hs.humans[0].state = protocol::TrackingState::kTracked;
  // A body (safety_mcu refuses fewer than 8 spheres): a column of 10.
  const bool near = near_.load();
  hs.humans[0].sphere_count = 10;
  for (std::size_t i = 0; i < 10; ++i) {
    hs.humans[0].spheres[i] = protocol::Sphere{near ? 0.5f : 6.0f, near ? 0.3f : 6.0f,
                                               0.4f + 0.15f * static_cast<float>(i), 0.2f, 255};
  }
  (void)sender_.send(hs, connection_, peer_session_);
}

void FakeHost::send_plan() {
  protocol::RobotPlan plan;
  plan.plan_id = 1;
  plan.start_time_us = protocol::monotonic_us();
  plan.joint_count = 6;
  plan.waypoint_count = 0;  // hold still
  (void)sender_.send(plan, connection_, peer_session_);
}

void FakeHost::receive() {
  std::size_t n = 0;
  while (sender_.endpoint().receive(rx_, &n) == protocol::UdpStatus::kOk) {
    if (protocol::decode(std::span<const std::uint8_t>(rx_.data(), n), sender_.key(), &frame_) !=
            protocol::DecodeStatus::kOk ||
        frame_.header.source_id != kSafetyMcuId) {
      continue;
    }
    peer_session_ = frame_.header.connection_id;
    if (const auto* st = std::get_if<protocol::SafetyStatus>(&frame_.payload)) {
      mode_.store(static_cast<int>(st->mode));
      if (st->mode == protocol::SafetyMode::kFault) faults_seen_.fetch_add(1);
      reasons_.store(st->reasons);
    }
  }
}

void FakeHost::loop() {
  std::uint64_t next = protocol::monotonic_us();
  while (!stop_.load()) {
    if (paused_.load()) {
      sleep_until_us(protocol::monotonic_us() + 5'000);
      next = protocol::monotonic_us();
      continue;
    }
    if (config_.spheres_last) {
      send_plan();
      send_spheres();
    } else {
      send_spheres();
      send_plan();
    }
    receive();
    next += config_.period_us;
    sleep_until_us(next);
  }
}

}  // namespace hybridcell::test
