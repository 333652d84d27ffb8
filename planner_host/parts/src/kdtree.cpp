#include "hybridcell/parts/kdtree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace hybridcell::parts {
namespace {
// Leaves of 12-24 points: on a 6000-point part model, 24 answered queries 1 cm off the surface
// 1.45x faster than 8 (fewer nodes to descend and fewer far sides pushed; a leaf scan is cheap,
// contiguous memory). With the float slot scan below, leaves of 16 and 32 cost 7 % and 18 % more
// instructions per identification than 24 (callgrind). Measured 2026-12-13, see docs/parts.md.
constexpr std::uint32_t kLeafSize = 24;
// Every split halves the range, so the depth is <= log2(2^32 / kLeafSize) < 32; the stack holds
// at most one pending sibling per level.
constexpr int kMaxStack = 64;
constexpr std::uint32_t kNoPoint = 0xffffffffU;  // an unused leaf slot
// Its coordinates: the distance to it is +inf (or NaN for an infinite query), never below a bound.
constexpr float kPadding = std::numeric_limits<float>::infinity();
}  // namespace

KdTree::KdTree(Points points) : points_(std::move(points)) {
  order_.resize(points_.size());
  std::iota(order_.begin(), order_.end(), 0U);
  if (points_.empty()) return;
  nodes_.reserve(2 * points_.size() / kLeafSize + 2);
  build(0, static_cast<std::uint32_t>(points_.size()));
  // Each leaf gets kLeafSize slots in the float arrays, the unused ones far away (kPadding), so the
  // leaf scan has a fixed trip count the compiler vectorises. From here on a leaf's `begin` is
  // its first slot.
  for (Node& n : nodes_) {
    if (n.left != 0) continue;
    const auto slot = static_cast<std::uint32_t>(slot_index_.size());
    for (std::uint32_t k = 0; k < kLeafSize; ++k) {
      const bool used = n.begin + k < n.end;
      const Eigen::Vector3d& p = used ? points_[order_[n.begin + k]] : points_.front();
      slot_index_.push_back(used ? order_[n.begin + k] : kNoPoint);
      leaf_x_.push_back(used ? static_cast<float>(p.x()) : kPadding);
      leaf_y_.push_back(used ? static_cast<float>(p.y()) : kPadding);
      leaf_z_.push_back(used ? static_cast<float>(p.z()) : kPadding);
    }
    n.begin = slot;
    n.end = slot + kLeafSize;
  }
}

std::uint32_t KdTree::build(std::uint32_t begin, std::uint32_t end) {
  const auto id = static_cast<std::uint32_t>(nodes_.size());
  nodes_.push_back(Node{});
  nodes_[id].begin = begin;
  nodes_[id].end = end;
  if (end - begin <= kLeafSize) return id;
  Eigen::Vector3d lo = points_[order_[begin]], hi = lo;
  for (std::uint32_t i = begin; i < end; ++i) {
    lo = lo.cwiseMin(points_[order_[i]]);
    hi = hi.cwiseMax(points_[order_[i]]);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const std::uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](std::uint32_t a, std::uint32_t b) { return points_[a][axis] < points_[b][axis]; });
  const double split = points_[order_[mid]][axis];
  const std::uint32_t left = build(begin, mid);
  const std::uint32_t right = build(mid, end);
  nodes_[id].axis = axis;
  nodes_[id].split = split;
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

Neighbour KdTree::nearest(const Eigen::Vector3d& query) const {
  Neighbour best{0, std::numeric_limits<double>::infinity()};
  if (!nodes_.empty()) search(query, best);
  return best;
}

Neighbour KdTree::nearest(const Eigen::Vector3d& query, std::uint32_t hint) const {
  if (hint >= points_.size()) return nearest(query);
  // Slightly above the hint's distance so the hint itself is found again on a tie.
  Neighbour best{hint, (points_[hint] - query).squaredNorm()};
  const Neighbour seed = best;
  best.squared_distance = std::nextafter(best.squared_distance, std::numeric_limits<double>::infinity());
  search(query, best);
  return best.squared_distance <= seed.squared_distance ? best : seed;
}

void KdTree::search(const Eigen::Vector3d& q, Neighbour& best) const {
  // Pending far children with the squared distance of q to their cell, kept incrementally
  // (Arya and Mount 1993): per axis the offset of q outside the cell, summed. A far child differs
  // from its parent on the split axis only, so its distance is the parent's with that axis's
  // offset replaced. This prunes more than the distance to the one splitting plane did, most for
  // queries off the surface (the first correspondences of a random restart).
  struct Pending { std::uint32_t node; double cell_d2; Eigen::Vector3d off; };
  Pending stack[kMaxStack];
  int top = 0;
  stack[top++] = {0, 0.0, Eigen::Vector3d::Zero()};
  const auto qx = static_cast<float>(q.x()), qy = static_cast<float>(q.y()), qz = static_cast<float>(q.z());
  while (top > 0) {
    Pending p = stack[--top];
    if (p.cell_d2 >= best.squared_distance) continue;
    std::uint32_t id = p.node;
    // Descend to the leaf on q's side, pushing the far sides.
    while (nodes_[id].left != 0) {
      const Node& n = nodes_[id];
      const double diff = q[n.axis] - n.split;
      const std::uint32_t near = diff < 0 ? n.left : n.right;
      const std::uint32_t far = diff < 0 ? n.right : n.left;
      const double old = p.off[n.axis];
      const double far_d2 = p.cell_d2 - old * old + diff * diff;
      if (top < kMaxStack && far_d2 < best.squared_distance) {
        stack[top] = {far, far_d2, p.off};
        stack[top].off[n.axis] = diff;
        ++top;
      }
      id = near;
    }
    // The leaf scan in float, structure of arrays (it vectorises: most of the search's time is
    // here); only a leaf point that beats the bound is measured again in double, so the answer's
    // distance is exact. Float rounding (~1e-8 m on parts within 1 m of their frame's origin) can
    // only swap two points whose distances agree to that.
    // The leaf scan in float over the leaf's fixed slots (it vectorises; most of the search's
    // time was here); only the leaf's best is measured again in double, so the answer's distance
    // is exact. Float rounding (~1e-8 m on parts within 1 m of their frame's origin) can only swap
    // two points whose distances agree to that.
    const std::uint32_t first = nodes_[id].begin;
    const float* x = leaf_x_.data() + first;
    const float* y = leaf_y_.data() + first;
    const float* z = leaf_z_.data() + first;
    float d2[kLeafSize];
    for (std::uint32_t i = 0; i < kLeafSize; ++i) {
      const float dx = x[i] - qx, dy = y[i] - qy, dz = z[i] - qz;
      d2[i] = dx * dx + dy * dy + dz * dz;
    }
    std::uint32_t arg = kLeafSize;
    float bound = best.squared_distance < 1e30 ? static_cast<float>(best.squared_distance) * (1.0F + 1e-5F)
                                               : std::numeric_limits<float>::infinity();
    for (std::uint32_t i = 0; i < kLeafSize; ++i) {
      if (d2[i] < bound) { bound = d2[i]; arg = i; }
    }
    if (arg < kLeafSize) {
      const std::uint32_t index = slot_index_[first + arg];
      const double d = (points_[index] - q).squaredNorm();
      if (d < best.squared_distance) best = Neighbour{index, d};
    }
  }
}

}  // namespace hybridcell::parts
