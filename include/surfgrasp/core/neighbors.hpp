// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Neighbour lists: the value a neighbour search hands to the per-point estimators.

#include <vector>

#include "surfgrasp/core/types.hpp"

namespace surfgrasp {

/// One neighbour of a query: its index into the searched PointSpan and its squared distance (m^2),
/// computed in the tree's scalar type.
template <class Scalar>
struct Neighbor {
  Index index;
  Scalar sq_dist;
};

/// Neighbour lists of many queries in one compressed (CSR) buffer: list q is
/// `entries[offsets[q] .. offsets[q+1])`, sorted nearest first when the search was sorted.
///
/// Filled by NeighborIndex::knn_all / radius_all. The buffers keep their capacity between calls, so
/// a frame loop that re-queries the same number of points allocates nothing after the first
/// frame. With `growable == false` a query that does not fit returns Status::capacity_exceeded.
template <class Scalar>
class Neighborhoods {
 public:
  /// Number of neighbour lists.
  Index size() const { return offsets_.empty() ? 0 : static_cast<Index>(offsets_.size()) - 1; }
  /// Neighbours of query `q`.
  Span<const Neighbor<Scalar>> operator[](Index q) const {
    return Span<const Neighbor<Scalar>>(entries_.data() + offsets_[q], offsets_[q + 1] - offsets_[q]);
  }
  /// Number of neighbours of query `q`.
  Index count(Index q) const { return static_cast<Index>(offsets_[q + 1] - offsets_[q]); }
  /// True when list `q` hit the per-query cap of the search that filled it (it may miss points).
  bool saturated(Index q) const { return cap_ > 0 && count(q) >= cap_; }
  /// The per-query cap of the search that filled these lists (0: none).
  Index cap() const { return cap_; }
  /// Total number of stored neighbours.
  std::size_t total() const { return offsets_.empty() ? 0 : offsets_.back(); }

  /// Reserve storage for `queries` lists and `total_neighbors` entries in all.
  void reserve(Index queries, std::size_t total_neighbors) {
    offsets_.reserve(static_cast<std::size_t>(queries) + 1);
    entries_.reserve(total_neighbors);
  }
  /// When false, searches never grow the buffers beyond their reserved capacity.
  bool growable = true;

  // --- filling (used by the searches) -----------------------------------------------------------
  /// Start filling `queries` lists with at most `cap` neighbours each (0: no cap).
  Status begin_fill(Index queries, Index cap) {
    if (!growable && static_cast<std::size_t>(queries) + 1 > offsets_.capacity())
      return Status::capacity_exceeded;
    offsets_.clear();
    offsets_.reserve(static_cast<std::size_t>(queries) + 1);
    offsets_.push_back(0);
    entries_.clear();
    cap_ = cap;
    return Status::ok;
  }
  /// Append the next list.
  Status append(const Neighbor<Scalar>* list, Index n) {
    const std::size_t need = entries_.size() + static_cast<std::size_t>(n);
    if (!growable && need > entries_.capacity()) return Status::capacity_exceeded;
    entries_.insert(entries_.end(), list, list + n);
    offsets_.push_back(entries_.size());
    return Status::ok;
  }

 private:
  std::vector<Neighbor<Scalar>> entries_;
  std::vector<std::size_t> offsets_;
  Index cap_ = 0;
};

}  // namespace surfgrasp
