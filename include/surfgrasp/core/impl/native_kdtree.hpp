// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// surfgrasp's own kd-tree behind NeighborIndex (NeighborBackend::native): no exceptions, no allocation
// after build, bounded recursion. It is the firmware profile's only neighbour search (nanoflann
// throws) and the tree that the parity tests hold against nanoflann.
//
// Layout: a balanced tree of median splits on the widest side of each node's tight bounding
// box, down to leaves of at most `leaf_size` points. The build permutes the compact copy so
// that every leaf is one contiguous run of xyz triples: a leaf scan is a linear read.
//
// Search: depth first, nearer child first, with the incremental lower bound of Arya & Mount
// (the squared distance to the query's cell, updated one axis at a time), the scheme nanoflann
// uses too. Distances are ((dx*dx + dy*dy) + dz*dz) in Scalar, as nanoflann's L2_Simple sums
// them, so both trees find the same points for the same bound.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "surfgrasp/core/types.hpp"

namespace surfgrasp {
namespace detail {

template <class Scalar>
class NativeKdIndex {
 public:
  // Depth of a balanced tree over 2^32 points with leaves of one: the recursion never exceeds it.
  static constexpr int kMaxDepth = 40;

  bool empty() const { return nodes_.empty(); }
  void clear() { nodes_.clear(); }

  // Builds over the n = original.size() points of `xyz` and permutes both into leaf order.
  // `leaf_size` >= 1. Keeps the buffers' capacity: rebuilding over as many points allocates
  // nothing.
  void build(std::vector<Scalar>& xyz, std::vector<Index>& original, Index leaf_size) {
    const std::size_t n = original.size();
    nodes_.clear();
    if (n == 0) return;
    leaf_ = static_cast<std::uint32_t>(std::max<Index>(leaf_size, 1));
    perm_.resize(n);
    for (std::size_t i = 0; i < n; ++i) perm_[i] = static_cast<std::uint32_t>(i);
    // Median splits stop at leaf_ points or fewer, so a leaf holds more than leaf_ / 2 (but for
    // leaf_ = 1): at most 2n / leaf_ + 1 leaves and twice as many nodes.
    nodes_.reserve(4 * (n / leaf_ + 1));
    const Scalar* p = xyz.data();
    bounds(p, 0, static_cast<std::uint32_t>(n), root_lo_, root_hi_);
    make_node(p, 0, static_cast<std::uint32_t>(n), root_lo_, root_hi_);
    // Leaf order: xyz and the source indices follow perm_.
    scratch_xyz_.resize(xyz.size());
    scratch_index_.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t i = perm_[j];
      scratch_xyz_[3 * j] = xyz[3 * i];
      scratch_xyz_[3 * j + 1] = xyz[3 * i + 1];
      scratch_xyz_[3 * j + 2] = xyz[3 * i + 2];
      scratch_index_[j] = original[i];
    }
    xyz.swap(scratch_xyz_);
    original.swap(scratch_index_);
  }

  // Offers every point that can beat the result set's worstDist() to rs.addPoint(d2, compact
  // index), the interface of nanoflann's result sets. `xyz` is the compact copy build() ordered.
  template <class ResultSet>
  void search(ResultSet& rs, const Scalar* xyz, const Scalar* q) const {
    if (nodes_.empty()) return;
    Scalar axis_d2[3];
    Scalar mind = Scalar(0);
    for (int k = 0; k < 3; ++k) {
      Scalar d = Scalar(0);
      if (q[k] < root_lo_[k]) d = (root_lo_[k] - q[k]) * (root_lo_[k] - q[k]);
      if (q[k] > root_hi_[k]) d = (q[k] - root_hi_[k]) * (q[k] - root_hi_[k]);
      axis_d2[k] = d;
      mind += d;
    }
    visit(0, rs, xyz, q, mind, axis_d2);
  }

 private:
  struct Node {
    std::uint32_t a;  // leaf: first point; inner: left child
    std::uint32_t b;  // leaf: one past the last point; inner: right child
    std::int32_t dim; // split axis, -1 for a leaf
    Scalar low;       // inner: largest coordinate of the left child on `dim`
    Scalar high;      // inner: smallest coordinate of the right child on `dim`
  };

  void bounds(const Scalar* p, std::uint32_t begin, std::uint32_t end, Scalar* lo, Scalar* hi) const {
    for (int k = 0; k < 3; ++k) lo[k] = hi[k] = p[3 * perm_[begin] + static_cast<std::uint32_t>(k)];
    for (std::uint32_t i = begin + 1; i < end; ++i) {
      const Scalar* v = p + 3 * perm_[i];
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], v[k]);
        hi[k] = std::max(hi[k], v[k]);
      }
    }
  }

  std::uint32_t make_node(const Scalar* p, std::uint32_t begin, std::uint32_t end, const Scalar* lo,
                          const Scalar* hi) {
    const auto id = static_cast<std::uint32_t>(nodes_.size());
    nodes_.push_back(Node{begin, end, -1, Scalar(0), Scalar(0)});
    if (end - begin <= leaf_) return id;
    int dim = 0;
    for (int k = 1; k < 3; ++k)
      if (hi[k] - lo[k] > hi[dim] - lo[dim]) dim = k;
    const std::uint32_t mid = begin + (end - begin) / 2;
    const auto coord = [p, dim](std::uint32_t i) { return p[3 * i + static_cast<std::uint32_t>(dim)]; };
    std::nth_element(perm_.begin() + begin, perm_.begin() + mid, perm_.begin() + end,
                     [&](std::uint32_t x, std::uint32_t y) { return coord(x) < coord(y); });
    Scalar left_lo[3], left_hi[3], right_lo[3], right_hi[3];
    bounds(p, begin, mid, left_lo, left_hi);
    bounds(p, mid, end, right_lo, right_hi);
    const std::uint32_t left = make_node(p, begin, mid, left_lo, left_hi);
    const std::uint32_t right = make_node(p, mid, end, right_lo, right_hi);
    nodes_[id] = Node{left, right, dim, left_hi[dim], right_lo[dim]};
    return id;
  }

  template <class ResultSet>
  void visit(std::uint32_t id, ResultSet& rs, const Scalar* xyz, const Scalar* q, Scalar mind,
             Scalar* axis_d2) const {
    const Node& node = nodes_[id];
    if (node.dim < 0) {
      Scalar worst = rs.worstDist();
      for (std::uint32_t i = node.a; i < node.b; ++i) {
        const Scalar* v = xyz + 3 * static_cast<std::size_t>(i);
        const Scalar dx = q[0] - v[0];
        const Scalar dy = q[1] - v[1];
        const Scalar dz = q[2] - v[2];
        const Scalar d = dx * dx + dy * dy + dz * dz;
        if (d < worst) {
          rs.addPoint(d, i);
          worst = rs.worstDist();
        }
      }
      return;
    }
    const int dim = node.dim;
    const Scalar to_low = q[dim] - node.low;
    const Scalar to_high = q[dim] - node.high;
    std::uint32_t near_child = node.a;
    std::uint32_t far_child = node.b;
    Scalar cut = to_high * to_high;
    if (to_low + to_high >= Scalar(0)) {  // nearer to the right child
      near_child = node.b;
      far_child = node.a;
      cut = to_low * to_low;
    }
    visit(near_child, rs, xyz, q, mind, axis_d2);
    const Scalar saved = axis_d2[dim];
    mind = mind + cut - saved;
    // <=: a point exactly at the current worst distance can still win its tie by index.
    if (mind <= rs.worstDist()) {
      axis_d2[dim] = cut;
      visit(far_child, rs, xyz, q, mind, axis_d2);
      axis_d2[dim] = saved;
    }
  }

  std::vector<Node> nodes_;
  std::vector<std::uint32_t> perm_;
  std::vector<Scalar> scratch_xyz_;
  std::vector<Index> scratch_index_;
  std::uint32_t leaf_ = 1;
  Scalar root_lo_[3] = {Scalar(0), Scalar(0), Scalar(0)};
  Scalar root_hi_[3] = {Scalar(0), Scalar(0), Scalar(0)};
};

}  // namespace detail
}  // namespace surfgrasp
