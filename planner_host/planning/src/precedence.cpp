#include "hybridcell/planning/precedence.hpp"

#include <algorithm>
#include <bit>
#include <functional>
#include <set>
#include <stdexcept>
#include <unordered_map>

namespace hybridcell::planning {

const char* to_string(Deviation d) {
  switch (d) {
    case Deviation::kAsPlanned:
      return "as planned";
    case Deviation::kImprovement:
      return "improvement";
    case Deviation::kAdjustment:
      return "adjustment";
    case Deviation::kProcessError:
      return "process error";
  }
  return "?";
}

std::vector<int> lowest_first_order(const std::vector<int>& parts,
                                    const std::vector<std::pair<int, int>>& before) {
  std::vector<int> todo = parts;
  std::sort(todo.begin(), todo.end());
  std::vector<int> done;
  const auto is_placed = [&](int x) {
    return std::find(done.begin(), done.end(), x) != done.end();
  };
  while (!todo.empty()) {
    bool progress = false;
    for (std::size_t i = 0; i < todo.size(); ++i) {
      const int p = todo[i];
      const bool ready = std::all_of(before.begin(), before.end(), [&](const auto& c) {
        return c.second != p || is_placed(c.first) ||
               std::find(parts.begin(), parts.end(), c.first) == parts.end();
      });
      if (ready) {
        done.push_back(p);
        todo.erase(todo.begin() + static_cast<std::ptrdiff_t>(i));
        progress = true;
        break;
      }
    }
    if (!progress) break;  // cyclic input: return the orderable prefix
  }
  return done;
}

std::vector<std::pair<int, int>> transitive_reduction(
    const std::vector<std::pair<int, int>>& before) {
  std::set<std::pair<int, int>> all(before.begin(), before.end());
  std::set<int> nodes;
  for (const auto& [a, b] : before) {
    nodes.insert(a);
    nodes.insert(b);
  }
  std::vector<std::pair<int, int>> out;
  for (const auto& edge : before) {
    // Named copies, not a structured binding: clang 14 cannot capture bindings in a lambda.
    const int a = edge.first, b = edge.second;
    const bool implied = std::any_of(nodes.begin(), nodes.end(), [&](int c) {
      return c != a && c != b && all.count({a, c}) != 0 && all.count({c, b}) != 0;
    });
    if (!implied) out.emplace_back(a, b);
  }
  return out;
}

FeasibilityOracle::FeasibilityOracle(int n, const std::vector<std::pair<int, int>>& before,
                                     PartMask product)
    : n_(n), product_(product) {
  if (n < 0 || n > kMaxParts) throw std::invalid_argument("FeasibilityOracle: at most 64 parts");
  for (const auto& [a, b] : before) {
    if (a < 0 || b < 0 || a >= n || b >= n || a == b) {
      throw std::invalid_argument("FeasibilityOracle: constraint index out of range");
    }
    pred_[b] |= bit(a);
  }
  // Transitive closure, so one mask test answers for the whole chain.
  for (int round = 0; round < n; ++round) {
    bool changed = false;
    for (int p = 0; p < n; ++p) {
      PartMask closure = pred_[p];
      for (PartMask m = pred_[p]; m != 0; m &= m - 1) closure |= pred_[std::countr_zero(m)];
      changed = changed || closure != pred_[p];
      pred_[p] = closure;
    }
    if (!changed) break;
  }
  for (int p = 0; p < n; ++p) {
    if ((pred_[p] & bit(p)) != 0)
      throw std::invalid_argument("FeasibilityOracle: cyclic constraints");
    for (PartMask m = pred_[p]; m != 0; m &= m - 1) succ_[std::countr_zero(m)] |= bit(p);
  }
}

bool FeasibilityOracle::may_insert(PartMask s, int p) const noexcept {
  if (p < 0 || p >= n_) return false;
  const PartMask b = bit(p);
  return (product_ & b) != 0 && (s & b) == 0 && (pred_[p] & ~s) == 0 && (succ_[p] & s) == 0;
}

bool FeasibilityOracle::completable_after(PartMask s, int p) const noexcept {
  if (!may_insert(s, p)) return false;
  const PartMask next = s | bit(p);
  if ((next & ~product_) != 0) return false;
  PartMask needed = 0;
  for (PartMask m = next; m != 0; m &= m - 1) needed |= pred_[std::countr_zero(m)];
  return (needed & ~next) == 0;
}

Deviation FeasibilityOracle::classify(PartMask s, int expected, int brought,
                                      bool pose_ok) const noexcept {
  if (!may_insert(s, brought) || !completable_after(s, brought)) return Deviation::kProcessError;
  if (!pose_ok) return Deviation::kAdjustment;
  return brought == expected ? Deviation::kAsPlanned : Deviation::kImprovement;
}

std::vector<int> FeasibilityOracle::default_sequence(PartMask s) const {
  std::vector<int> seq;
  for (bool progress = true; progress;) {
    progress = false;
    for (int p = 0; p < n_; ++p) {
      if (may_insert(s, p)) {
        seq.push_back(p);
        s |= bit(p);
        progress = true;
        break;
      }
    }
  }
  return seq;
}

double FeasibilityOracle::count_sequences(PartMask start, double cap,
                                          std::size_t max_states) const {
  std::unordered_map<PartMask, double> memo;
  bool overflow = false;
  std::function<double(PartMask)> count = [&](PartMask s) -> double {
    if ((s & product_) == product_) return 1.0;
    if (auto it = memo.find(s); it != memo.end()) return it->second;
    if (memo.size() >= max_states) {
      overflow = true;
      return cap;
    }
    double total = 0.0;
    for (int p = 0; p < n_ && total < cap; ++p) {
      if (may_insert(s, p)) total += count(s | bit(p));
    }
    total = std::min(total, cap);
    memo.emplace(s, total);
    return total;
  };
  const double c = count(start);
  return overflow ? cap : c;
}

std::vector<std::vector<int>> FeasibilityOracle::enumerate_sequences(std::size_t limit,
                                                                     PartMask start) const {
  std::vector<std::vector<int>> out;
  std::vector<int> seq;
  std::function<void(PartMask)> walk = [&](PartMask s) {
    if (out.size() >= limit) return;
    if ((s & product_) == product_) {
      out.push_back(seq);
      return;
    }
    for (int p = 0; p < n_ && out.size() < limit; ++p) {
      if (!may_insert(s, p)) continue;
      seq.push_back(p);
      walk(s | bit(p));
      seq.pop_back();
    }
  };
  walk(start);
  return out;
}

bool FeasibilityOracle::admits(const std::vector<int>& sequence) const {
  PartMask s = 0;
  for (int p : sequence) {
    if (!may_insert(s, p)) return false;
    s |= bit(p);
  }
  return (s & product_) == product_;
}

}  // namespace hybridcell::planning
