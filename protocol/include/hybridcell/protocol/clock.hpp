// CLOCK_MONOTONIC in microseconds: the common time base of the host's frames and safety_mcu's
// checks on one machine (frame timestamps, capture times, plan start times). Header-only, for the
// processes and tools that use the protocol; safety_mcu's core never includes it (time is handed
// to the core). POSIX; does not allocate; thread-safe.
#pragma once

#include <time.h>

#include <cstdint>

namespace hybridcell::protocol {

[[nodiscard]] inline std::uint64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000u +
         static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

}  // namespace hybridcell::protocol
