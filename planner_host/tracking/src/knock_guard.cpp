#include "hybridcell/tracking/knock_guard.hpp"

#include <cmath>
#include <cstdio>
#include <utility>

namespace hybridcell::tracking {
namespace {

constexpr std::size_t kMaxGuarded = 32;   // bits of the exclusion mask
constexpr std::size_t kMaxQueued = 4096;  // ~30 s of four 30 Hz sensors between two checks

}  // namespace

std::string describe(const KnockReport& r, std::uint64_t now_us) {
  char text[192];
  (void)std::snprintf(
      text, sizeof text,
      "event=sensor_knocked sensor=%u name=%s score_mm=%.0f pairs=%d action=%s t_us=%llu "
      "(recalibrate: calibrate_sensors)",
      static_cast<unsigned>(r.sensor_id), r.name.c_str(), r.score_m * 1e3, r.scored_pairs,
      r.excluded ? "excluded" : "reported", static_cast<unsigned long long>(now_us));
  return text;
}

KnockGuard::KnockGuard(Calibration calibration, const KnockGuardConfig& config)
    : calibration_(std::move(calibration)),
      config_(config),
      monitor_(calibration_, config.monitor) {
  queue_.reserve(kMaxQueued);
  taken_.reserve(kMaxQueued);
}

bool KnockGuard::excluded(std::uint16_t sensor_id) const {
  const std::uint32_t mask = excluded_.load(std::memory_order_relaxed);
  if (mask == 0) return false;
  for (std::size_t i = 0; i < calibration_.sensors.size() && i < kMaxGuarded; ++i) {
    if (calibration_.sensors[i].sensor_id == sensor_id) return ((mask >> i) & 1U) != 0;
  }
  return false;
}

void KnockGuard::offer(const hw::SkeletonFrame& frame) {
  std::lock_guard<std::mutex> lock(queue_mutex_);
  if (queue_.size() >= kMaxQueued) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  queue_.push_back(frame);
}

std::vector<KnockReport> KnockGuard::check(std::uint64_t now_us) {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    taken_.swap(queue_);
  }
  for (const hw::SkeletonFrame& f : taken_) monitor_.add_frame(f);
  taken_.clear();
  std::vector<KnockReport> out;
  const auto period_us = static_cast<std::uint64_t>(std::llround(config_.period_s * 1e6));
  if (evaluated_ && now_us < last_eval_us_ + period_us) return out;
  evaluated_ = true;
  last_eval_us_ = now_us;
  const std::vector<SensorCheck>& checks = monitor_.evaluate(now_us);
  std::uint32_t mask = excluded_.load(std::memory_order_relaxed);
  for (std::size_t i = 0; i < checks.size() && i < kMaxGuarded; ++i) {
    const SensorCheck& c = checks[i];
    const std::uint32_t bit = 1U << i;
    if (!c.knocked || (reported_ & bit) != 0) continue;
    reported_ |= bit;
    if (config_.exclude_knocked) mask |= bit;
    out.push_back({c.sensor_id, calibration_.sensors[i].name, c.score_m, c.scored_pairs,
                   config_.exclude_knocked});
  }
  excluded_.store(mask, std::memory_order_relaxed);
  return out;
}

}  // namespace hybridcell::tracking
