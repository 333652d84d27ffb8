#include "safety_link.hpp"

#include <array>
#include <random>
#include <stdexcept>

#include "hybridcell/protocol/key_file.hpp"
#include "hybridcell/tracking/live_tracker.hpp"

namespace hybridcell::cell {

SafetyLink::SafetyLink(const SafetyLinkConfig& c) : peer_id_(c.peer_id) {
  protocol::UdpConfig u;
  u.bind_address = c.bind_address;
  u.bind_port = c.bind_port;
  u.peer_address = c.peer_address;
  u.peer_port = c.peer_port;
  if (const auto s = udp_.open(u); s != protocol::UdpStatus::kOk) {
    throw std::runtime_error("safety link: cannot open UDP " + c.bind_address + ":" + std::to_string(c.bind_port) +
                             " -> " + c.peer_address + ":" + std::to_string(c.peer_port) + ": " +
                             protocol::to_string(s));
  }
  if (!c.key_file.empty()) {
    std::string error;
    if (!protocol::load_key_file(c.key_file, &key_, &error)) throw std::runtime_error("safety link: " + error);
  } else if (!c.allow_no_key) {
    throw std::runtime_error("safety link: no key file (safety_mcu refuses unauthenticated frames)");
  }
  header_.source_id = c.own_id;
  header_.destination_id = c.peer_id;
  std::random_device rd;
  header_.connection_id = (static_cast<std::uint64_t>(rd()) << 32) | rd();
  thread_ = std::thread([this] { receive_loop(); });
}

SafetyLink::~SafetyLink() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

bool SafetyLink::send(const protocol::Payload& payload, std::uint64_t now_us) {
  std::array<std::uint8_t, protocol::kMaxFrameSize> buffer{};
  std::lock_guard<std::mutex> lock(send_mutex_);
  protocol::FrameHeader h = header_;
  h.sequence = ++header_.sequence;
  h.timestamp_us = now_us;
  h.echo_connection_id = peer_session_.load();
  std::size_t n = 0;
  if (protocol::encode(h, payload, key_, buffer, &n) != protocol::DecodeStatus::kOk ||
      udp_.send(std::span<const std::uint8_t>(buffer.data(), n)) != protocol::UdpStatus::kOk) {
    ++send_failures_;
    return false;
  }
  return true;
}

std::optional<SafetyReading> SafetyLink::latest() const {
  std::lock_guard<std::mutex> lock(status_mutex_);
  return latest_;
}

void SafetyLink::receive_loop() {
  std::array<std::uint8_t, protocol::kMaxFrameSize> buffer{};
  while (!stop_) {
    std::size_t n = 0;
    const auto s = udp_.receive(buffer, &n);
    if (s != protocol::UdpStatus::kOk) {
      if (s != protocol::UdpStatus::kWouldBlock) ++bad_frames_;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    protocol::Frame f;
    if (protocol::decode(std::span<const std::uint8_t>(buffer.data(), n), key_, &f) != protocol::DecodeStatus::kOk ||
        f.header.source_id != peer_id_) {
      ++bad_frames_;
      continue;
    }
    peer_session_.store(f.header.connection_id);
    if (const auto* st = std::get_if<protocol::SafetyStatus>(&f.payload)) {
      std::lock_guard<std::mutex> lock(status_mutex_);
      latest_ = SafetyReading{*st, tracking::monotonic_us()};
    }
  }
}

}  // namespace hybridcell::cell
