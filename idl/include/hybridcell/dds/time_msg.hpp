// builtin_interfaces/Time <-> µs of a monotonic clock. hybridcell's stamps are CLOCK_MONOTONIC-
// like (µs since an arbitrary epoch of the stamping node), not ROS time since 1970: a ROS 2
// subscriber sees a small "sec". Negative sec (a foreign writer) reads as 0. No allocation.
#pragma once

#include <cstdint>

#include "builtin_interfaces/msg/Time.h"

namespace hybridcell::dds {

inline builtin_interfaces_msg_dds__Time_ to_time_msg(std::uint64_t us) {
  return {static_cast<std::int32_t>(us / 1'000'000ULL),
          static_cast<std::uint32_t>(us % 1'000'000ULL) * 1000U};
}

inline std::uint64_t from_time_msg(const builtin_interfaces_msg_dds__Time_& t) {
  const auto sec = static_cast<std::uint64_t>(t.sec < 0 ? 0 : t.sec);
  return sec * 1'000'000ULL + t.nanosec / 1000U;
}

}  // namespace hybridcell::dds
