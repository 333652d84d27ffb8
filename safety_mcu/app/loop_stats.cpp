#include "loop_stats.hpp"

#include <cmath>
#include <cstdio>

namespace hybridcell::safety::app {

void LatencyHistogram::add(std::uint64_t us) {
  ++bins_[us < kBins ? us : kBins - 1];
  ++count_;
  if (us > max_) max_ = us;
}

std::uint64_t LatencyHistogram::quantile(double q) const {
  if (count_ == 0) return 0;
  const auto need = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < kBins; ++i) {
    seen += bins_[i];
    if (seen >= need) return i == kBins - 1 ? max_ : i;
  }
  return max_;
}

std::string LoopStats::json() const {
  char buf[512];  // nine 20-digit numbers and the keys need < 400
  const int n = std::snprintf(
      buf, sizeof buf,
      "{\"cycles\": %llu, \"overruns\": %llu, \"lateness_median_us\": %llu, "
      "\"lateness_p99_us\": %llu, \"lateness_p9999_us\": %llu, \"lateness_max_us\": %llu, "
      "\"work_median_us\": %llu, \"work_p99_us\": %llu, \"work_max_us\": %llu}",
      static_cast<unsigned long long>(cycles), static_cast<unsigned long long>(overruns),
      static_cast<unsigned long long>(lateness.quantile(0.5)),
      static_cast<unsigned long long>(lateness.quantile(0.99)),
      static_cast<unsigned long long>(lateness.quantile(0.9999)),
      static_cast<unsigned long long>(lateness.max()),
      static_cast<unsigned long long>(work.quantile(0.5)),
      static_cast<unsigned long long>(work.quantile(0.99)),
      static_cast<unsigned long long>(work.max()));
  if (n < 0 || static_cast<std::size_t>(n) >= sizeof buf) return "{\"error\": \"stats truncated\"}";
  return buf;
}

}  // namespace hybridcell::safety::app
