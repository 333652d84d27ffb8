#include "hybridcell/hw/can_link.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace hybridcell::hw {
namespace {

can_map::Frame from_kernel(const can_frame& k) {
  can_map::Frame f;
  f.id = k.can_id & CAN_SFF_MASK;
  f.len = k.len;
  std::memcpy(f.data.data(), k.data, 8);
  return f;
}

}  // namespace

CanLink::CanLink(const CanLinkConfig& config) : config_(config) {}

CanLink::~CanLink() { (void)finalize(); }

LinkStatus CanLink::configure() {
  if (state_ != LinkState::kUnconfigured && state_ != LinkState::kInactive) {
    return LinkStatus::kWrongState;
  }
  if (config_.joint_count < 1 || config_.joint_count > safety::kMaxRobotJoints ||
      config_.interface.empty() || config_.interface.size() >= IFNAMSIZ ||
      config_.stale_after_us == 0 || config_.max_counter_step == 0) {
    return LinkStatus::kConfigError;
  }
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd_ < 0) {
    last_errno_ = errno;  // EAFNOSUPPORT where the kernel has no AF_CAN
    return LinkStatus::kConfigError;
  }
  // Only the controller's frames: 0x180 (status) .. 0x187 (joint 6).
  can_filter filter{};
  filter.can_id = can_map::kStatusId;
  filter.can_mask = CAN_SFF_MASK & ~0x7U;
  can_err_mask_t err_mask = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_TRX |
                            CAN_ERR_ACK | CAN_ERR_BUSERROR | CAN_ERR_RESTARTED |
                            CAN_ERR_TX_TIMEOUT | CAN_ERR_LOSTARB;
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(if_nametoindex(config_.interface.c_str()));
  if (addr.can_ifindex == 0 ||
      setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, &filter, sizeof(filter)) != 0 ||
      setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) != 0 ||
      bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    last_errno_ = errno;
    ::close(fd_);
    fd_ = -1;
    return LinkStatus::kConfigError;
  }
  state_ = LinkState::kInactive;
  return LinkStatus::kOk;
}

LinkStatus CanLink::activate() {
  if (state_ != LinkState::kInactive) return LinkStatus::kWrongState;
  // Frames queued while inactive describe the past: drop them (bounded by the socket buffer).
  can_frame k{};
  for (int i = 0; i < 4096 && ::recv(fd_, &k, sizeof(k), MSG_DONTWAIT) > 0; ++i) {
  }
  have_snapshot_ = false;
  pending_mask_ = 0;
  bus_off_ = false;
  state_ = LinkState::kActive;
  return LinkStatus::kOk;
}

LinkStatus CanLink::deactivate() {
  if (state_ != LinkState::kActive && state_ != LinkState::kError) return LinkStatus::kWrongState;
  state_ = LinkState::kInactive;
  return LinkStatus::kOk;
}

LinkStatus CanLink::finalize() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  state_ = LinkState::kFinalized;
  return LinkStatus::kOk;
}

void CanLink::handle_error_frame(std::uint32_t can_id, const std::uint8_t* data) {
  ++counters_.bus_errors;
  if ((can_id & CAN_ERR_BUSOFF) != 0) bus_off_ = true;
  if ((can_id & CAN_ERR_RESTARTED) != 0) bus_off_ = false;
  // Error-passive/warning states arrive in data[1] with CAN_ERR_CRTL; counted, not latched.
  (void)data;
}

bool CanLink::commit(std::uint8_t counter, std::uint64_t now_us, bool* counter_jump) {
  const std::uint8_t want = static_cast<std::uint8_t>((1U << config_.joint_count) - 1U);
  if ((pending_mask_ & want) != want) return false;
  for (std::uint8_t j = 0; j < config_.joint_count; ++j) {
    if (pending_counter_[j] != counter) return false;  // joint frames from another cycle
  }
  if (pending_.robot.joint_count != config_.joint_count) return false;
  if (have_snapshot_) {
    const auto step = static_cast<std::uint8_t>(counter - last_counter_);
    if (step == 0) return false;  // a repeated cycle is not new data
    if (step > config_.max_counter_step) {
      *counter_jump = true;
      ++counters_.counter_errors;
    }
  }
  // A controller that keeps sending but whose own heartbeat stands still is frozen: the
  // frames are consistent, yet the state is old.
  const bool frozen =
      have_snapshot_ && pending_.robot.controller_heartbeat == report_.robot.controller_heartbeat;
  have_snapshot_ = true;
  last_counter_ = counter;
  pending_mask_ = 0;
  if (frozen) return false;
  last_snapshot_us_ = now_us;
  report_ = pending_;
  return !*counter_jump;
}

LinkStatus CanLink::read(std::uint64_t now_us, safety::RobotState* state) {
  if (state_ != LinkState::kActive) return LinkStatus::kWrongState;
  bool crc_error = false;
  bool counter_jump = false;
  bool protocol_error = false;
  bool fresh = false;
  for (int i = 0; i < kMaxFramesPerRead; ++i) {
    can_frame k{};
    const ssize_t n = ::recv(fd_, &k, sizeof(k), MSG_DONTWAIT);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      last_errno_ = errno;
      ++counters_.disconnects;
      return LinkStatus::kDisconnected;  // ENETDOWN: interface went down
    }
    if (n != static_cast<ssize_t>(sizeof(k))) {
      ++counters_.protocol_errors;
      protocol_error = true;
      continue;
    }
    if ((k.can_id & CAN_ERR_FLAG) != 0) {
      handle_error_frame(k.can_id, k.data);
      continue;
    }
    if ((k.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) != 0) {
      ++counters_.protocol_errors;
      protocol_error = true;
      continue;
    }
    const can_map::Frame f = from_kernel(k);
    std::uint8_t counter = 0;
    MapStatus m = MapStatus::kInconsistent;
    if (f.id == can_map::kStatusId) {
      m = can_map::decode_status(f, &pending_, &counter);
      if (m == MapStatus::kOk) fresh = commit(counter, now_us, &counter_jump) || fresh;
    } else if (f.id >= can_map::kJointBaseId &&
               f.id < can_map::kJointBaseId + config_.joint_count) {
      m = can_map::decode_joint(f, &pending_, &counter);
      if (m == MapStatus::kOk) {
        const std::size_t j = f.id - can_map::kJointBaseId;
        pending_counter_[j] = counter;
        pending_mask_ = static_cast<std::uint8_t>(pending_mask_ | (1U << j));
      }
    }
    if (m == MapStatus::kCrcError) {
      ++counters_.crc_errors;
      crc_error = true;
    } else if (m != MapStatus::kOk) {
      ++counters_.protocol_errors;
      protocol_error = true;
    }
  }
  if (bus_off_) return LinkStatus::kBusOff;
  if (crc_error) return LinkStatus::kCrcError;
  if (counter_jump) return LinkStatus::kCounterError;
  if (protocol_error) return LinkStatus::kProtocolError;
  if (!have_snapshot_ || (!fresh && now_us - last_snapshot_us_ > config_.stale_after_us)) {
    return LinkStatus::kStaleData;
  }
  ++counters_.reads;
  *state = report_.robot;
  state->command_echo = report_.command_echo;
  state->command_error = (report_.flags & kFlagCommandCrcError) != 0;
  state->age_us = now_us - last_snapshot_us_;
  return LinkStatus::kOk;
}

LinkStatus CanLink::write(std::uint64_t /*now_us*/, const safety::StopCommand& cmd) {
  if (state_ != LinkState::kActive) return LinkStatus::kWrongState;
  if (bus_off_) return LinkStatus::kBusOff;
  const can_map::Frame f = can_map::encode_command(cmd, tx_counter_);
  can_frame k{};
  k.can_id = f.id;
  k.len = f.len;
  std::memcpy(k.data, f.data.data(), 8);
  if (::send(fd_, &k, sizeof(k), MSG_DONTWAIT) != static_cast<ssize_t>(sizeof(k))) {
    last_errno_ = errno;
    if (errno == EAGAIN || errno == ENOBUFS) {
      ++counters_.timeouts;
      return LinkStatus::kTimeout;
    }
    ++counters_.disconnects;
    return LinkStatus::kDisconnected;
  }
  ++tx_counter_;
  ++counters_.writes;
  return LinkStatus::kOk;
}

}  // namespace hybridcell::hw
