// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// The per-point cursors' shortcut over the cell grid (KdTreeBackend::cells). The drivers visit
// the points in the grid's storage order, cell after cell, so consecutive queries share a cell.
// CellBlock copies the points of the cells within a reach of the current cell once (coordinates
// as three arrays, source indices beside them) and answers every query of that cell from the copy:
// the squared distances to all of them in one loop the compiler vectorises, then the ones within
// the bound, kept without branches, then a selection.
//
// The answers are the exact ones, the same as KdTree's: a point outside the block is at the
// reach or farther from every point of the cell, so a k-th distance or a radius within the reach
// is all inside the copy. When the k-th distance is not (a sparse region), or the radius is more
// than a few cells, the cursor searches the grid instead.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "surfgrasp/core/impl/cell_index.hpp"
#include "surfgrasp/core/impl/kdtree_impl.hpp"

namespace surfgrasp {
namespace detail {

template <class Scalar>
class CellBlock {
 public:
  // Makes the block of p's cell with reach `reach` current (copied unless it already is): it
  // holds every point within `reach` of any point of that cell. `xyz` and `original` are the
  // tree's compact points and their source indices.
  void load(const CellIndex<Scalar>& index, const Scalar* xyz, const Index* original, const Scalar* p,
            double reach) {
    std::uint32_t c[3];
    index.cell_of(p, c);
    if (index_ == &index && reach == reach_ && c[0] == cell_[0] && c[1] == cell_[1] && c[2] == cell_[2]) return;
    index_ = &index;
    reach_ = reach;
    std::copy(c, c + 3, cell_);
    // Every point not copied is at reach or beyond from a query in the cell; its d^2, rounded
    // in Scalar, is at least inside_ (reach^2 rounded down).
    const double ulp = 16.0 * static_cast<double>(std::numeric_limits<Scalar>::epsilon());
    inside_ = static_cast<Scalar>(reach * reach * (1.0 - ulp));
    x_.clear();
    y_.clear();
    z_.clear();
    idx_.clear();
    index.block(c, reach, [&](std::uint32_t begin, std::uint32_t end) {
      for (std::uint32_t i = begin; i < end; ++i) {
        const Scalar* v = xyz + 3 * static_cast<std::size_t>(i);
        x_.push_back(v[0]);
        y_.push_back(v[1]);
        z_.push_back(v[2]);
        idx_.push_back(original[i]);
      }
    });
    d_.resize(x_.size());
    list_.resize(x_.size());
  }
  // Forget the block (the tree was rebuilt).
  void reset() { index_ = nullptr; }

  // The k nearest points to q (a point of the current block's middle cell), nearest first (ties
  // by index), into out[0..k), when the block holds them: returns k, or 0 when the grid must be
  // searched. `guess` > 0: a squared distance that probably holds k points (tried first).
  Index knn(const Scalar* q, Index k, Scalar guess, Neighbor<Scalar>* out) {
    const Scalar inside = inside2(q);
    const auto want = static_cast<std::size_t>(k);
    if (!(inside > Scalar(0)) || x_.size() < want) return 0;
    distances(q);
    Scalar bound = guess > Scalar(0) && guess < inside ? guess : inside;
    std::size_t n = keep(bound);
    if (n < want && bound < inside) n = keep(bound = inside);
    if (n < want) return 0;
    if (n <= 4 * want) {
      const Neighbor<Scalar>* sorted = sort_kept(n, bound);
      std::copy(sorted, sorted + k, out);
      return k;
    }
    std::nth_element(list_.begin(), list_.begin() + (k - 1), list_.begin() + static_cast<std::ptrdiff_t>(n),
                     NeighborLess{});
    std::sort(list_.begin(), list_.begin() + k, NeighborLess{});
    std::copy(list_.begin(), list_.begin() + k, out);
    return k;
  }

  // The points strictly within r of q, at most `cap` (the nearest), sorted or with the nearest
  // first, as KdTree::radius; returns their count, or -1 when the grid must be searched.
  Index radius(const Scalar* q, Scalar r, Index cap, Neighbor<Scalar>* out, bool sorted) {
    const Scalar r2 = r * r;
    if (!(r2 <= inside2(q))) return -1;
    distances(q);
    std::size_t n = keep(r2);
    const auto limit = static_cast<std::size_t>(cap);
    if (sorted && n <= limit) {
      const Neighbor<Scalar>* list = sort_kept(n, r2);
      std::copy(list, list + n, out);
      return static_cast<Index>(n);
    }
    if (n > limit) {
      std::nth_element(list_.begin(), list_.begin() + (cap - 1), list_.begin() + static_cast<std::ptrdiff_t>(n),
                       NeighborLess{});
      n = limit;
    }
    std::copy(list_.begin(), list_.begin() + static_cast<std::ptrdiff_t>(n), out);
    return finish_radius_list(out, static_cast<Index>(n), sorted);
  }

 private:
  // The squared distance below which every point near a query of the block's cell is in it.
  Scalar inside2(const Scalar*) const { return inside_; }
  // d_[j]: the squared distance from q to block point j, summed as the trees sum it.
  void distances(const Scalar* q) {
    const Scalar qx = q[0], qy = q[1], qz = q[2];
    const Scalar* x = x_.data();
    const Scalar* y = y_.data();
    const Scalar* z = z_.data();
    Scalar* d = d_.data();
    const std::size_t m = x_.size();
    for (std::size_t j = 0; j < m; ++j) {
      const Scalar dx = qx - x[j];
      const Scalar dy = qy - y[j];
      const Scalar dz = qz - z[j];
      d[j] = dx * dx + dy * dy + dz * dz;
    }
  }
  // list_[0..n): the block points with d^2 < bound, in block order (each written, the count
  // moved on for those inside).
  std::size_t keep(Scalar bound) {
    std::size_t n = 0;
    const std::size_t m = x_.size();
    for (std::size_t j = 0; j < m; ++j) {
      list_[n] = Neighbor<Scalar>{idx_[j], d_[j]};
      n += d_[j] < bound ? 1 : 0;
    }
    return n;
  }

  // list_[0..n) (every d^2 < bound, bound finite), sorted nearest first (ties by index), in
  // sorted_: a counting sort on the squared distance in n buckets of equal width, which leaves
  // only the few pairs within one bucket out of order, then an insertion sort that mends them.
  // On a surface the count within d grows as d^2, so the buckets fill evenly. Linear but for
  // the mending, and with few mispredicted branches (std::sort mispredicts about every other
  // comparison on these lists).
  const Neighbor<Scalar>* sort_kept(std::size_t n, Scalar bound) {
    sorted_.resize(std::max(sorted_.size(), n));
    bucket_.resize(std::max(bucket_.size(), n));
    count_.assign(n + 1, 0);
    const double scale = static_cast<double>(n) / static_cast<double>(bound);
    for (std::size_t j = 0; j < n; ++j) {
      const auto b = std::min(static_cast<std::size_t>(static_cast<double>(list_[j].sq_dist) * scale), n - 1);
      bucket_[j] = static_cast<std::uint32_t>(b);
      ++count_[b + 1];
    }
    for (std::size_t b = 0; b < n; ++b) count_[b + 1] += count_[b];
    for (std::size_t j = 0; j < n; ++j) sorted_[count_[bucket_[j]]++] = list_[j];
    for (std::size_t j = 1; j < n; ++j) {
      const Neighbor<Scalar> v = sorted_[j];
      std::size_t i = j;
      for (; i > 0 && neighbor_less(v, sorted_[i - 1]); --i) sorted_[i] = sorted_[i - 1];
      sorted_[i] = v;
    }
    return sorted_.data();
  }

  const CellIndex<Scalar>* index_ = nullptr;
  std::uint32_t cell_[3] = {0, 0, 0};
  double reach_ = 0.0;
  Scalar inside_ = Scalar(0);
  std::vector<Scalar> x_, y_, z_, d_;
  std::vector<Index> idx_;
  std::vector<Neighbor<Scalar>> list_, sorted_;
  std::vector<std::uint32_t> bucket_, count_;
};

}  // namespace detail
}  // namespace surfgrasp
