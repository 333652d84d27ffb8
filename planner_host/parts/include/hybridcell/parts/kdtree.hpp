// Static 3-D k-d tree for nearest-neighbour correspondences (registration inner loop).
// Owns a copy of the points, stored in leaf order so a leaf scan reads contiguous memory.
// Build O(n log n); nearest() O(log n) expected, no allocation, no recursion (explicit stack
// bounded by the tree depth, <= 64). Thread-safe for concurrent queries after construction.
// Leaves are scanned in float and their best point measured again in double: the distance
// returned is exact for the point returned, and that point is the nearest up to float rounding
// of the distances (~1e-7 relative; it matters only for queries far beyond the cloud's extent).
#pragma once

#include <cstdint>
#include <vector>

#include "hybridcell/parts/cloud.hpp"

namespace hybridcell::parts {

struct Neighbour {
  std::uint32_t index = 0;     // into points()
  double squared_distance = 0; // m^2; +inf when the tree is empty
};

class KdTree {
 public:
  explicit KdTree(Points points);
  KdTree() = default;

  [[nodiscard]] Neighbour nearest(const Eigen::Vector3d& query) const;
  // Same answer as nearest(query), faster when `hint` (an index into points()) is already close
  // to the answer, e.g. last iteration's correspondence: its distance is the first search bound.
  // An out-of-range hint is ignored.
  [[nodiscard]] Neighbour nearest(const Eigen::Vector3d& query, std::uint32_t hint) const;
  [[nodiscard]] const Points& points() const { return points_; }
  [[nodiscard]] bool empty() const { return points_.empty(); }

 private:
  struct Node {
    double split = 0;
    std::uint32_t begin = 0, end = 0;   // leaf (left == 0): its slots in leaf_x_ etc. (order_ range while building)
    std::uint32_t left = 0, right = 0;  // child node indices
    int axis = 0;
  };
  std::uint32_t build(std::uint32_t begin, std::uint32_t end);
  void search(const Eigen::Vector3d& q, Neighbour& best) const;

  Points points_;                     // caller's order (indices refer to it)
  // Per leaf kLeafSize slots (unused ones padded far away): the points in float, contiguous per
  // leaf, and their indices into points_.
  std::vector<float> leaf_x_, leaf_y_, leaf_z_;
  std::vector<std::uint32_t> slot_index_;
  std::vector<std::uint32_t> order_;
  std::vector<Node> nodes_;
};

}  // namespace hybridcell::parts
