#include "hybridcell/planning/support.hpp"

#include "hybridcell/planning/precedence.hpp"

#include <algorithm>

namespace hybridcell::planning {

std::vector<std::vector<int>> rests_on_sets(const Manifest& m,
                                            const std::vector<PartSupport>& support, int base,
                                            const std::vector<int>& parts,
                                            const std::vector<std::vector<int>>& context,
                                            const SupportConfig& config) {
  std::vector<std::vector<int>> out(m.parts.size());
  for (int q : parts) {
    const auto qi = static_cast<std::size_t>(q);
    std::vector<int> after;  // parts the geometry puts in after q: resting on them is a cycle
    for (int p : parts) {
      if (p != q && std::find(context[qi].begin(), context[qi].end(), p) == context[qi].end())
        after.push_back(p);
    }
    out[qi] = required_supporters(m, q, support[qi], base, after, config);
  }
  return out;
}

std::vector<std::vector<char>> support_closure(const std::vector<std::vector<int>>& rests_on) {
  const std::size_t n = rests_on.size();
  std::vector<std::vector<char>> c(n, std::vector<char>(n, 0));
  for (std::size_t b = 0; b < n; ++b) {
    for (int a : rests_on[b]) c[static_cast<std::size_t>(a)][b] = 1;
  }
  for (std::size_t k = 0; k < n; ++k) {  // Warshall; n is at most a few hundred parts
    for (std::size_t i = 0; i < n; ++i) {
      if (!c[i][k]) continue;
      for (std::size_t j = 0; j < n; ++j) c[i][j] = static_cast<char>(c[i][j] | c[k][j]);
    }
  }
  return c;
}

std::vector<int> cyclic_parts(int n, const std::vector<std::pair<int, int>>& before) {
  std::vector<int> indegree(static_cast<std::size_t>(n), 0);
  std::vector<std::vector<int>> next(static_cast<std::size_t>(n));
  for (const auto& [a, b] : before) {
    next[static_cast<std::size_t>(a)].push_back(b);
    ++indegree[static_cast<std::size_t>(b)];
  }
  std::vector<int> ready;
  for (int i = 0; i < n; ++i) {
    if (indegree[static_cast<std::size_t>(i)] == 0) ready.push_back(i);
  }
  std::vector<char> done(static_cast<std::size_t>(n), 0);
  while (!ready.empty()) {
    const int a = ready.back();
    ready.pop_back();
    done[static_cast<std::size_t>(a)] = 1;
    for (int b : next[static_cast<std::size_t>(a)]) {
      if (--indegree[static_cast<std::size_t>(b)] == 0) ready.push_back(b);
    }
  }
  std::vector<int> out;
  for (int i = 0; i < n; ++i) {
    if (!done[static_cast<std::size_t>(i)]) out.push_back(i);
  }
  return out;
}

FloatingCount count_floating_sequences(const Manifest& m,
                                       const std::vector<std::pair<int, int>>& before, int base,
                                       const SupportConfig& config, std::size_t limit) {
  const FeasibilityOracle oracle(static_cast<int>(m.parts.size()), before,
                                 (PartMask{1} << m.parts.size()) - 1);
  const std::vector<PartSupport> support = analyse_support(m, base, config);
  FloatingCount f;
  for (const auto& seq : oracle.enumerate_sequences(limit)) {
    ++f.sequences;
    std::vector<int> in;
    for (int p : seq) {
      const PartSupport& s = support[static_cast<std::size_t>(p)];
      if (p != base && !s.held && !stable_on(m, p, s, in, base, config)) {
        ++f.floating;
        break;
      }
      in.push_back(p);
    }
  }
  return f;
}

}  // namespace hybridcell::planning
