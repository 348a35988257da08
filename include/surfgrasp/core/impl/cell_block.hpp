// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// The per-point cursors' shortcut over the cell grid (NeighborBackend::cells). The drivers visit
// the points in the grid's storage order, cell after cell, so consecutive queries share a cell.
// CellBlock copies the points of the cells within a reach of the current cell once (coordinates
// as three arrays, source indices beside them) and answers every query of that cell from the copy:
// the squared distances to all of them in one loop the compiler vectorises, then the ones within
// the bound, kept without branches, then a selection.
//
// The answers are the exact ones, the same as NeighborIndex's: a point outside the block is at the
// reach or farther from every point of the cell, so a k-th distance or a radius within the reach
// is all inside the copy. When the k-th distance is not (a sparse region), or the radius is more
// than a few cells, the cursor searches the grid instead.
//
// Storage: three buffers (coordinates and distances; lists; indices and counts), each in
// segments of one capacity. A cursor reserves them once, for the largest block the grid can
// have at its reach (block_bound()), so a pass over the points allocates nothing more.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "surfgrasp/core/impl/cell_index.hpp"
#include "surfgrasp/core/impl/neighbor_index_impl.hpp"

namespace surfgrasp {
namespace detail {

// A block holding more points than this is not searched whole for each query: the grid's own
// search (CellIndex::search), which prunes by distance and stops early within a cell of copies,
// answers instead. A real surface's blocks hold a few hundred to a few thousand points; many
// copies of one point (or a pile far denser than any sensor gives) make one block hold them
// all, and a whole-block answer per query would cost O(n^2) over the cloud.
inline constexpr std::size_t kMaxBlockPoints = 16384;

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
    if (capacity_ == 0) reserve(index.block_bound(reach));
    for (;;) {
      std::size_t m = 0;
      index.block(c, reach, [&](std::uint32_t begin, std::uint32_t end) {
        const std::size_t take = std::min<std::size_t>(end - begin, capacity_ - std::min(m, capacity_));
        Scalar* x = column(0) + m;
        Scalar* y = column(1) + m;
        Scalar* z = column(2) + m;
        Index* idx = indices() + m;
        for (std::size_t j = 0; j < take; ++j) {
          const Scalar* v = xyz + 3 * (static_cast<std::size_t>(begin) + j);
          x[j] = v[0], y[j] = v[1], z[j] = v[2];
          idx[j] = original[begin + j];
        }
        m += end - begin;  // counted in full: more than the capacity means a larger one is needed
      });
      if (m <= capacity_) {
        size_ = m;
        return;
      }
      reserve(2 * m);  // beyond block_bound() (not expected): grow and copy again
    }
  }
  // Forget the block (the tree was rebuilt).
  void reset() { index_ = nullptr; }

  // The k nearest points to q (a point of the current block's middle cell), nearest first (ties
  // by index), into out[0..k), when the block holds them: returns k, or 0 when the grid must be
  // searched. `guess` > 0: a squared distance that probably holds k points (tried first).
  Index knn(const Scalar* q, Index k, Scalar guess, Neighbor<Scalar>* out) {
    const Scalar inside = inside2(q);
    const auto want = static_cast<std::size_t>(k);
    if (!(inside > Scalar(0)) || size_ < want || size_ > kMaxBlockPoints) return 0;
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
    Neighbor<Scalar>* list = lists();
    std::nth_element(list, list + (k - 1), list + n, NeighborLess{});
    std::sort(list, list + k, NeighborLess{});
    std::copy(list, list + k, out);
    return k;
  }

  // The points strictly within r of q, at most `cap` (the nearest), sorted or with the nearest
  // first, as NeighborIndex::radius; returns their count, or -1 when the grid must be searched.
  Index radius(const Scalar* q, Scalar r, Index cap, Neighbor<Scalar>* out, bool sorted) {
    const Scalar r2 = r * r;
    if (!(r2 <= inside2(q)) || size_ > kMaxBlockPoints) return -1;
    distances(q);
    std::size_t n = keep(r2);
    const auto limit = static_cast<std::size_t>(cap);
    if (sorted && n <= limit) {
      const Neighbor<Scalar>* list = sort_kept(n, r2);
      std::copy(list, list + n, out);
      return static_cast<Index>(n);
    }
    Neighbor<Scalar>* list = lists();
    if (n > limit) {
      std::nth_element(list, list + (cap - 1), list + n, NeighborLess{});
      n = limit;
    }
    std::copy(list, list + n, out);
    return finish_radius_list(out, static_cast<Index>(n), sorted);
  }

 private:
  // The squared distance below which every point near a query of the block's cell is in it.
  Scalar inside2(const Scalar*) const { return inside_; }
  // d_[j]: the squared distance from q to block point j, summed as the trees sum it.
  void distances(const Scalar* q) {
    const Scalar qx = q[0], qy = q[1], qz = q[2];
    const Scalar* x = column(0);
    const Scalar* y = column(1);
    const Scalar* z = column(2);
    Scalar* d = column(3);
    const std::size_t m = size_;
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
    const std::size_t m = size_;
    const Scalar* d = column(3);
    const Index* idx = indices();
    Neighbor<Scalar>* list = lists();
    for (std::size_t j = 0; j < m; ++j) {
      list[n] = Neighbor<Scalar>{idx[j], d[j]};
      n += d[j] < bound ? 1 : 0;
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
    const Neighbor<Scalar>* list = lists();
    Neighbor<Scalar>* sorted = list_buf_.data() + capacity_;
    Index* bucket = indices() + capacity_;
    Index* count = indices() + 2 * capacity_;  // n + 1 <= capacity_ + 1 entries
    std::fill(count, count + n + 1, Index(0));
    const double scale = static_cast<double>(n) / static_cast<double>(bound);
    for (std::size_t j = 0; j < n; ++j) {
      const auto b = std::min(static_cast<std::size_t>(static_cast<double>(list[j].sq_dist) * scale), n - 1);
      bucket[j] = static_cast<Index>(b);
      ++count[b + 1];
    }
    for (std::size_t b = 0; b < n; ++b) count[b + 1] += count[b];
    for (std::size_t j = 0; j < n; ++j) sorted[count[bucket[j]]++] = list[j];
    for (std::size_t j = 1; j < n; ++j) {
      const Neighbor<Scalar> v = sorted[j];
      std::size_t i = j;
      for (; i > 0 && neighbor_less(v, sorted[i - 1]); --i) sorted[i] = sorted[i - 1];
      sorted[i] = v;
    }
    return sorted;
  }

  // Room for blocks of m points: three allocations.
  void reserve(std::size_t m) {
    m = std::max<std::size_t>(m, 64);
    capacity_ = m;
    size_ = 0;
    columns_.assign(4 * m, Scalar(0));                 // x | y | z | d^2
    list_buf_.assign(2 * m, Neighbor<Scalar>{0, 0});  // kept | sorted
    index_buf_.assign(3 * m + 1, 0);                   // source index | bucket | bucket counts
  }
  Scalar* column(int k) { return columns_.data() + static_cast<std::size_t>(k) * capacity_; }
  Index* indices() { return index_buf_.data(); }
  Neighbor<Scalar>* lists() { return list_buf_.data(); }

  const CellIndex<Scalar>* index_ = nullptr;
  std::uint32_t cell_[3] = {0, 0, 0};
  double reach_ = 0.0;
  Scalar inside_ = Scalar(0);
  std::size_t size_ = 0;      // points in the current block
  std::size_t capacity_ = 0;  // the segments' length
  std::vector<Scalar> columns_;
  std::vector<Neighbor<Scalar>> list_buf_;
  std::vector<Index> index_buf_;
};

}  // namespace detail
}  // namespace surfgrasp
