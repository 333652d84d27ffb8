#include "impairment.hpp"

namespace hybridcell::sim {
namespace {
constexpr std::size_t kReplayDepth = 64;
}

const char* to_string(DeliveryKind k) {
  switch (k) {
    case DeliveryKind::kOriginal:
      return "original";
    case DeliveryKind::kReordered:
      return "reordered";
    case DeliveryKind::kDuplicate:
      return "duplicate";
    case DeliveryKind::kReplay:
      return "replay";
    case DeliveryKind::kForeign:
      return "foreign";
  }
  return "?";
}

Impairment::Impairment(const ImpairmentConfig& config) : config_(config), rng_(config.seed) {}

bool Impairment::chance(double p) {
  return p > 0 && std::uniform_real_distribution<double>(0.0, 1.0)(rng_) < p;
}

std::vector<Delivery> Impairment::process(const std::vector<std::uint8_t>& datagram) {
  ++counters_.in;
  std::vector<Delivery> out;
  auto delay = [this] {
    return config_.delay_ms +
           (config_.jitter_ms > 0
                ? std::uniform_real_distribution<double>(0.0, config_.jitter_ms)(rng_)
                : 0.0);
  };
  if (history_.size() == kReplayDepth) history_.erase(history_.begin());
  history_.push_back(datagram);

  if (chance(config_.drop)) {
    ++counters_.dropped;
  } else {
    Delivery d{datagram, delay(), false, DeliveryKind::kOriginal, false, false};
    if (!d.bytes.empty() && chance(config_.corrupt)) {
      const std::size_t bit = std::uniform_int_distribution<std::size_t>(0, d.bytes.size() * 8 - 1)(rng_);
      d.bytes[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
      d.corrupted = true;
      d.corrupt_bit = bit;
      ++counters_.corrupted;
    }
    if (d.bytes.size() > 1 && chance(config_.truncate)) {
      d.bytes.resize(std::uniform_int_distribution<std::size_t>(1, d.bytes.size() - 1)(rng_));
      d.truncated = true;
      ++counters_.truncated;
    }
    if (!holding_ && chance(config_.reorder)) {
      held_ = d;
      held_.kind = DeliveryKind::kReordered;
      holding_ = true;
      ++counters_.reordered;
    } else {
      out.push_back(d);
      if (holding_) {
        held_.delay_ms = d.delay_ms;
        out.push_back(held_);
        holding_ = false;
      }
      if (chance(config_.duplicate)) {
        Delivery copy = d;
        copy.kind = DeliveryKind::kDuplicate;
        out.push_back(copy);
        ++counters_.duplicated;
      }
    }
  }
  if (history_.size() > 1 && chance(config_.replay)) {
    const std::size_t back =
        std::uniform_int_distribution<std::size_t>(1, history_.size() - 1)(rng_);
    out.push_back({history_[history_.size() - 1 - back], delay(), false, DeliveryKind::kReplay,
                   false, false});
    ++counters_.replayed;
  }
  if (chance(config_.foreign)) {
    out.push_back({datagram, delay(), true, DeliveryKind::kForeign, false, false});
    ++counters_.foreign;
  }
  counters_.out += out.size();
  return out;
}

}  // namespace hybridcell::sim
