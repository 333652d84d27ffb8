#include "hybridcell/parts/kdtree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace hybridcell::parts {
namespace {
// Leaves of 12-24 points: on a 6000-point part model, 24 answered queries 1 cm off the surface
// 1.45x faster than 8 (fewer nodes to descend and fewer far sides pushed; a leaf scan is cheap,
// contiguous memory). Measured 2026-12-13, see docs/parts.md.
constexpr std::uint32_t kLeafSize = 24;
// Every split halves the range, so the depth is <= log2(2^32 / kLeafSize) < 32; the stack holds
// at most one pending sibling per level.
constexpr int kMaxStack = 64;
}  // namespace

KdTree::KdTree(Points points) : points_(std::move(points)) {
  order_.resize(points_.size());
  std::iota(order_.begin(), order_.end(), 0U);
  if (points_.empty()) return;
  nodes_.reserve(2 * points_.size() / kLeafSize + 2);
  build(0, static_cast<std::uint32_t>(points_.size()));
  leaf_points_.reserve(points_.size());
  for (const auto i : order_) leaf_points_.push_back(points_[i]);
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
  // Pending far children with the squared distance of q to their splitting plane.
  struct Pending { std::uint32_t node; double plane_d2; };
  Pending stack[kMaxStack];
  int top = 0;
  stack[top++] = {0, 0.0};
  while (top > 0) {
    const Pending p = stack[--top];
    if (p.plane_d2 >= best.squared_distance) continue;
    std::uint32_t id = p.node;
    // Descend to the leaf on q's side, pushing the far sides.
    while (nodes_[id].left != 0) {
      const Node& n = nodes_[id];
      const double diff = q[n.axis] - n.split;
      const std::uint32_t near = diff < 0 ? n.left : n.right;
      const std::uint32_t far = diff < 0 ? n.right : n.left;
      if (top < kMaxStack) stack[top++] = {far, diff * diff};
      id = near;
    }
    const Node& leaf = nodes_[id];
    for (std::uint32_t i = leaf.begin; i < leaf.end; ++i) {
      const double d = (leaf_points_[i] - q).squaredNorm();
      if (d < best.squared_distance) best = Neighbour{order_[i], d};
    }
  }
}

}  // namespace hybridcell::parts
