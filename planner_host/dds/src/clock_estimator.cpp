#include "hybridcell/dds_input/clock_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace hybridcell::dds_input {

const char* to_string(ClockVerdict v) {
  switch (v) {
    case ClockVerdict::kOk:
      return "ok";
    case ClockVerdict::kNoEstimate:
      return "no clock estimate";
    case ClockVerdict::kTooOld:
      return "corrected time too old";
    case ClockVerdict::kFromFuture:
      return "corrected time in the future";
  }
  return "?";
}

bool ClockEstimator::add(std::uint64_t t1, std::uint64_t t2, std::uint64_t t3, std::uint64_t t4) {
  const double d1 = static_cast<double>(t1), d2 = static_cast<double>(t2),
               d3 = static_cast<double>(t3), d4 = static_cast<double>(t4);
  const double delay = (d4 - d1) - (d3 - d2);
  if (!(delay >= 0 && delay <= config_.max_delay_s * 1e6)) return false;
  ring_[next_] = {d4, ((d2 - d1) + (d3 - d4)) / 2, delay};
  next_ = (next_ + 1) % kClockWindow;
  count_ = std::min(count_ + 1, kClockWindow);
  refit();
  return true;
}

void ClockEstimator::refit() {
  double min_delay = ring_[0].delay_us, newest = ring_[0].t4_us, oldest_kept = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    min_delay = std::min(min_delay, ring_[i].delay_us);
    newest = std::max(newest, ring_[i].t4_us);
  }
  const double limit = min_delay + config_.delay_margin_s * 1e6;
  // Least squares of offset on (t4 - newest) over the kept exchanges.
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  oldest_kept = newest;
  for (std::size_t i = 0; i < count_; ++i) {
    const Exchange& e = ring_[i];
    if (e.delay_us > limit) continue;
    const double x = e.t4_us - newest;
    n += 1;
    sx += x;
    sy += e.offset_us;
    sxx += x * x;
    sxy += x * e.offset_us;
    oldest_kept = std::min(oldest_kept, e.t4_us);
  }
  fit_.valid = n > 0;
  fit_.ref_us = static_cast<std::uint64_t>(newest);
  fit_.delay_us = min_delay;
  fit_.exchanges = static_cast<std::size_t>(n);
  const double var = n * sxx - sx * sx;
  if (newest - oldest_kept >= config_.min_drift_span_s * 1e6 && n >= 3 && var > 0) {
    const double slope = (n * sxy - sx * sy) / var;  // µs per µs
    fit_.drift_ppm = slope * 1e6;
    fit_.offset_us = (sy - slope * sx) / n;  // at x = 0, the newest exchange
  } else {
    fit_.drift_ppm = 0;
    fit_.offset_us = n > 0 ? sy / n : 0;
  }
}

ClockEstimate ClockEstimator::estimate(std::uint64_t now_us) const {
  ClockEstimate e = fit_;
  if (e.valid &&
      static_cast<double>(now_us) - static_cast<double>(e.ref_us) > config_.stale_after_s * 1e6) {
    e.valid = false;
  }
  return e;
}

ClockVerdict ClockEstimator::to_host(std::uint64_t node_us, std::uint64_t now_us,
                                     std::uint64_t* host_us) const {
  const ClockEstimate e = estimate(now_us);
  if (!e.valid) return ClockVerdict::kNoEstimate;
  // offset(t) = offset + drift (t - ref) at host time t; t ~ node - offset is exact enough (the
  // drift term's error is drift x offset, below a µs for any plausible pair).
  const double node = static_cast<double>(node_us);
  const double t_host_guess = node - e.offset_us;
  const double host =
      node - (e.offset_us + e.drift_ppm * 1e-6 * (t_host_guess - static_cast<double>(e.ref_us)));
  const double now = static_cast<double>(now_us);
  if (host < now - config_.max_age_s * 1e6) return ClockVerdict::kTooOld;
  if (host > now + config_.max_future_s * 1e6) return ClockVerdict::kFromFuture;
  *host_us = static_cast<std::uint64_t>(std::llround(host));
  return ClockVerdict::kOk;
}

}  // namespace hybridcell::dds_input
