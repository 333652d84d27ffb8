// Impairment decisions of the UDP fault-injection proxy, separated from the sockets so they can
// be tested deterministically: for each datagram, what the network does to it.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

namespace hybridcell::sim {

// Probabilities are per datagram, 0..1; times in milliseconds.
struct ImpairmentConfig {
  double drop = 0;       // lost
  double duplicate = 0;  // delivered twice
  double reorder = 0;    // held back and delivered after the next datagram
  double corrupt = 0;    // one random bit flipped
  double truncate = 0;   // cut at a random length
  double replay = 0;     // an earlier datagram (up to 64 back) sent again
  double foreign = 0;    // a copy sent from another socket (a foreign sender)
  double delay_ms = 0;   // added to every datagram
  double jitter_ms = 0;  // uniform 0..jitter added on top
  std::uint32_t seed = 1;
};

// What a delivery is, for the proxy's trace: the datagram itself (possibly corrupted or
// truncated), or a copy the network made of it or of an earlier one.
enum class DeliveryKind : std::uint8_t { kOriginal, kReordered, kDuplicate, kReplay, kForeign };

const char* to_string(DeliveryKind k);

struct Delivery {
  std::vector<std::uint8_t> bytes;
  double delay_ms = 0;
  bool foreign = false;  // sent from another socket
  DeliveryKind kind = DeliveryKind::kOriginal;
  bool corrupted = false;
  bool truncated = false;
  // The bit that corruption flipped, counted from the datagram's first byte's least significant
  // bit; meaningful only when corrupted. A receiver judges a flip by where it lands (a flip in an
  // HMAC tag is a forged frame, elsewhere a corrupt one), so the trace must say where.
  std::size_t corrupt_bit = 0;
};

struct ImpairmentCounters {
  std::uint64_t in = 0, out = 0, dropped = 0, duplicated = 0, reordered = 0, corrupted = 0,
                truncated = 0, replayed = 0, foreign = 0;
};

class Impairment {
 public:
  explicit Impairment(const ImpairmentConfig& config);

  // Deliveries for one incoming datagram (possibly none, possibly several).
  std::vector<Delivery> process(const std::vector<std::uint8_t>& datagram);

  const ImpairmentCounters& counters() const { return counters_; }

 private:
  bool chance(double p);

  ImpairmentConfig config_;
  std::mt19937_64 rng_;
  ImpairmentCounters counters_;
  std::vector<std::vector<std::uint8_t>> history_;
  Delivery held_;  // datagram held back for reordering
  bool holding_ = false;
};

}  // namespace hybridcell::sim
