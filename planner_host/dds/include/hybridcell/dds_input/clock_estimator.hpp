// Per-node clock offset and drift from the host's NTP-style exchanges (docs/distributed.md
// "Clocks"; RFC 5905's on-wire arithmetic), and the correction of a node's stamps into the host's
// clock with a plausibility check.
//
// Each exchange gives offset = ((t2 - t1) + (t3 - t4)) / 2 (node minus host) and round-trip
// delay = (t4 - t1) - (t3 - t2); its error is at most delay / 2, so only exchanges within
// delay_margin_s of the window's smallest delay are used (NTP's clock filter idea). Over a window
// spanning min_drift_span_s or more the offset is fitted as a line in host time (offset + drift
// x (t - newest t4)); over less, drift is 0 and the offset is the kept exchanges' mean.
//
// Time is an argument (µs). Fixed capacity (kClockWindow exchanges); no allocation, no throw.
// Not thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace hybridcell::dds_input {

inline constexpr std::size_t kClockWindow = 16;

struct ClockEstimatorConfig {
  double max_delay_s = 0.05;      // exchanges with a longer round trip are dropped
  double delay_margin_s = 0.001;  // kept: delay <= smallest delay in the window + this
  double min_drift_span_s = 2.0;  // drift is fitted only over kept exchanges spanning this
  double stale_after_s = 5.0;     // no accepted exchange for this long: no estimate
  double max_age_s = 1.0;         // corrected capture times older than now - this are refused
  double max_future_s = 0.05;     // ... and later than now + this
};

struct ClockEstimate {
  bool valid = false;
  double offset_us = 0;       // node clock minus host clock at ref_us
  double drift_ppm = 0;       // d(offset)/dt, µs per s
  std::uint64_t ref_us = 0;   // host time of the newest accepted exchange
  double delay_us = 0;        // smallest round trip in the window
  std::size_t exchanges = 0;  // kept for the estimate
};

enum class ClockVerdict : std::uint8_t {
  kOk = 0,
  kNoEstimate,  // no accepted exchange yet, or the last one is older than stale_after_s
  kTooOld,      // corrected time before now - max_age_s
  kFromFuture,  // corrected time after now + max_future_s
};
const char* to_string(ClockVerdict v);

class ClockEstimator {
 public:
  explicit ClockEstimator(ClockEstimatorConfig config = {}) : config_(config) {}
  // One exchange: t1 host send, t2 node receive, t3 node send, t4 host receive (µs). Returns
  // false (and ignores it) when its delay is negative or above max_delay_s.
  bool add(std::uint64_t t1, std::uint64_t t2, std::uint64_t t3, std::uint64_t t4);
  [[nodiscard]] ClockEstimate estimate(std::uint64_t now_us) const;
  // `node_us` (a stamp of the node) in host time, into *host_us when the verdict is kOk.
  [[nodiscard]] ClockVerdict to_host(std::uint64_t node_us, std::uint64_t now_us,
                                     std::uint64_t* host_us) const;

 private:
  struct Exchange {
    double t4_us = 0, offset_us = 0, delay_us = 0;
  };
  void refit();
  ClockEstimatorConfig config_;
  std::array<Exchange, kClockWindow> ring_{};
  std::size_t count_ = 0, next_ = 0;
  ClockEstimate fit_;
};

}  // namespace hybridcell::dds_input
