// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// A uniform grid of cubic cells behind NeighborIndex (NeighborBackend::cells): exact, like the trees, and
// built for the workload of the per-point stages, where every point asks for its neighbours
// within a few centimetres. No exceptions, no allocation after the build, no recursion.
//
// Layout: cell (i, j, k) = floor((p - lo) / edge) per axis over the points' bounding box. The
// points are sorted by row (j, k), then by i, so that the cells i0..i1 of one row are one
// contiguous run of points. A dense table over the rows gives each row's first occupied cell;
// each occupied cell keeps its i and its first point. The table holds at most
// max(4n, 2^16) rows. When the points' box needs more rows than that at the edge asked for (a few
// far outliers, say), the grid spans the box of the bulk of the points instead, and the cells on
// its faces reach out to infinity: a point beyond the grid is in the face cell it projects onto.
// Only when even the bulk's box does not fit is the edge enlarged until it does.
//
// Search: the rows (j, k) within the current bound of the query, and in each row the cells
// i0..i1 within it, every point of them offered to the result set with d^2 < worstDist(). Rows
// and cells are re-bounded with the result set's current worst distance as it shrinks (k-nearest).
// Distances are ((dx*dx + dy*dy) + dz*dz) in Scalar, as nanoflann's L2_Simple and the native tree
// sum them, so all three find the same points for the same bound. Cell ranges are computed in
// double with a slack of a few ulps, so no point within the bound can fall outside them.
// An unbounded search (k nearest without a bound) starts at one cell edge and doubles the
// bound until the k nearest are inside it. A query far from every point (an outlier) would visit
// ever more empty rows: once a bound's rows outnumber the occupied ones, the search walks the
// list of occupied rows and cells instead, skipping those beyond the current worst distance.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "surfgrasp/core/neighbors.hpp"
#include "surfgrasp/core/types.hpp"

namespace surfgrasp {
namespace detail {

// Hands m gathered points (compact indices) to a result set: all at once when it can take a
// batch (CappedResultSet, UnboundedResultSet: kdtree_impl.hpp), else one by one.
template <class ResultSet, class Scalar>
auto offer_batch(ResultSet& rs, Neighbor<Scalar>* batch, std::uint32_t m, int)
    -> decltype(rs.add_batch(batch, m), void()) {
  rs.add_batch(batch, m);
}
template <class ResultSet, class Scalar>
void offer_batch(ResultSet& rs, Neighbor<Scalar>* batch, std::uint32_t m, long) {
  for (std::uint32_t j = 0; j < m; ++j)
    if (batch[j].sq_dist < rs.worstDist()) rs.addPoint(batch[j].sq_dist, static_cast<std::uint32_t>(batch[j].index));
}
template <class ResultSet, class Scalar>
void offer_batch(ResultSet& rs, Neighbor<Scalar>* batch, std::uint32_t m) {
  if (m > 0) offer_batch(rs, batch, m, 0);
}

template <class Scalar>
class CellIndex {
 public:
  bool empty() const { return cell_start_.empty(); }
  void clear() {
    cell_start_.clear();
    cell_x_.clear();
    row_first_.clear();
    occupied_.clear();
    for (int a = 0; a < 3; ++a) open_lo_[a] = open_hi_[a] = false;
  }
  // The edge of the cells: the requested one, or larger when the row table would not fit.
  Scalar cell_edge() const { return static_cast<Scalar>(edge_); }
  // Whether some points lie beyond the grid's box, in the face cells that reach to infinity
  // (see build()): a cell then need not be a cube of edge cell_edge().
  bool open() const {
    for (int a = 0; a < 3; ++a)
      if (open_lo_[a] || open_hi_[a]) return true;
    return false;
  }

  // Buckets the n = original.size() points of `xyz` into cells of edge `edge` (> 0, finite; 0:
  // automatic, see auto_edge()) and permutes both into cell order. Keeps the buffers' capacity: rebuilding over as many points
  // allocates nothing.
  // Returns false (and builds nothing) when the box's extent is not finite in double.
  bool build(std::vector<Scalar>& xyz, std::vector<Index>& original, Scalar edge) {
    clear();
    const std::size_t n = original.size();
    if (n == 0) return true;
    double lo[3], hi[3];
    for (int a = 0; a < 3; ++a) lo[a] = hi[a] = static_cast<double>(xyz[static_cast<std::size_t>(a)]);
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) {
        const double v = static_cast<double>(xyz[3 * i + static_cast<std::size_t>(a)]);
        lo[a] = std::min(lo[a], v);
        hi[a] = std::max(hi[a], v);
      }
    for (int a = 0; a < 3; ++a)
      if (!std::isfinite(hi[a] - lo[a])) return false;
    for (int a = 0; a < 3; ++a) span_lo_[a] = lo[a], span_hi_[a] = hi[a];
    // At most 2^31 rows or cells along a row: their indices stay 32-bit.
    const double budget = std::min(std::max(4.0 * static_cast<double>(n), 65536.0), 2147483648.0);
    edge_ = edge > Scalar(0) ? static_cast<double>(edge) : auto_edge(xyz, n, lo);
    double dims[3];
    const auto fits = [&](const double* b0, const double* b1) {
      for (int a = 0; a < 3; ++a) dims[a] = std::floor((b1[a] - b0[a]) / edge_) + 1.0;
      return dims[1] * dims[2] <= budget && dims[0] <= budget;
    };
    if (!fits(lo, hi)) {  // narrow [lo, hi] to the bulk of the points: the rest is beyond a face
      bulk_box(xyz, n, lo, hi);
      for (int a = 0; a < 3; ++a) open_lo_[a] = lo[a] > span_lo_[a], open_hi_[a] = hi[a] < span_hi_[a];
    }
    while (!fits(lo, hi)) edge_ *= std::max(1.25, std::sqrt(std::max(dims[1] * dims[2], dims[0]) / budget));
    for (int a = 0; a < 3; ++a) {
      lo_[a] = lo[a];
      dims_[a] = static_cast<std::uint32_t>(dims[a]);
    }
    inv_ = 1.0 / edge_;
    const std::size_t rows = static_cast<std::size_t>(dims_[1]) * dims_[2];

    // Two stable counting sorts: by i, then by row; each point's (row, i) is kept in key_.
    key_.resize(n);
    for (std::size_t p = 0; p < n; ++p) {
      std::uint32_t c[3];
      for (int a = 0; a < 3; ++a) c[a] = coord(static_cast<double>(xyz[3 * p + static_cast<std::size_t>(a)]), a);
      key_[p] = (static_cast<std::uint64_t>(c[2] * dims_[1] + c[1]) << 32) | c[0];
    }
    perm_.resize(n);
    tmp_.resize(n);
    counting_sort(dims_[0], [&](std::uint32_t p) { return static_cast<std::uint32_t>(key_[p]); }, true);
    counting_sort(static_cast<std::uint32_t>(rows), [&](std::uint32_t p) { return static_cast<std::uint32_t>(key_[p] >> 32); }, false);

    // Cells and rows in the sorted order; then the points themselves.
    row_first_.assign(rows + 1, 0);
    std::uint64_t prev = ~std::uint64_t(0);
    for (std::size_t j = 0; j < n; ++j) {
      const std::uint64_t k = key_[perm_[j]];
      if (k != prev) {
        const auto row = static_cast<std::uint32_t>(k >> 32);
        if (prev == ~std::uint64_t(0) || row != static_cast<std::uint32_t>(prev >> 32))
          occupied_.push_back(OccupiedRow{row % dims_[1], row / dims_[1], static_cast<std::uint32_t>(cell_x_.size())});
        cell_x_.push_back(static_cast<std::uint32_t>(k));
        cell_start_.push_back(static_cast<std::uint32_t>(j));
        ++row_first_[static_cast<std::size_t>(row) + 1];
        prev = k;
      }
    }
    cell_start_.push_back(static_cast<std::uint32_t>(n));
    max_cell_ = 0;
    for (std::size_t k = 0; k + 1 < cell_start_.size(); ++k)
      max_cell_ = std::max(max_cell_, cell_start_[k + 1] - cell_start_[k]);
    occupied_.push_back(OccupiedRow{0, 0, static_cast<std::uint32_t>(cell_x_.size())});  // the end
    for (std::size_t r = 0; r < rows; ++r) row_first_[r + 1] += row_first_[r];
    scratch_xyz_.resize(xyz.size());
    scratch_index_.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t i = perm_[j];
      for (std::size_t a = 0; a < 3; ++a) scratch_xyz_[3 * j + a] = xyz[3 * i + a];
      scratch_index_[j] = original[i];
    }
    xyz.swap(scratch_xyz_);
    original.swap(scratch_index_);
    return true;
  }

  // Points per occupied cell that the automatic edge aims at: a block of 3 x 3 cells of a
  // surface then holds about 150, five times the k = 30 nearest.
  static constexpr double kAutoPointsPerCell = 16.0;

  // Calls f(c, begin, end) for every occupied cell, in storage order: its coordinates and its
  // points' run [begin, end).
  template <class F>
  void for_each_cell(F&& f) const {
    if (row_first_.empty()) return;
    const std::size_t rows = row_first_.size() - 1;
    for (std::size_t r = 0; r < rows; ++r)
      for (std::uint32_t k = row_first_[r]; k < row_first_[r + 1]; ++k) {
        const std::uint32_t c[3] = {cell_x_[k], static_cast<std::uint32_t>(r % dims_[1]),
                                    static_cast<std::uint32_t>(r / dims_[1])};
        f(c, cell_start_[k], cell_start_[k + 1]);
      }
  }

  // --- for CellBlock (cell_block.hpp) ----------------------------------------------------------
  // The cell of p, as build() assigns points.
  void cell_of(const Scalar* p, std::uint32_t c[3]) const {
    for (int a = 0; a < 3; ++a) c[a] = coord(static_cast<double>(p[a]), a);
  }
  // Calls f(begin, end) for the point runs of the block of cell c and reach `reach`: every cell
  // that a point within `reach` of any point of cell c can lie in (the cells whose gap to c is
  // at most reach, with the slack of the bounds), row by row.
  template <class F>
  void block(const std::uint32_t c[3], double reach, F&& f) const {
    const double far = reach + slack_at(c);
    const auto h = static_cast<std::uint32_t>(std::min(std::ceil(far * inv_), 4.0e9));
    std::uint32_t b0[3], b1[3];
    for (int a = 0; a < 3; ++a) {
      b0[a] = c[a] > h ? c[a] - h : 0;
      b1[a] = static_cast<std::uint32_t>(std::min<std::uint64_t>(std::uint64_t(c[a]) + h, dims_[a] - 1));
    }
    // The gap between two cells d apart on an axis: (|d| - 1) edges.
    const auto gap = [this](std::uint32_t x, std::uint32_t y) {
      const std::uint32_t d = x > y ? x - y : y - x;
      return d > 1 ? static_cast<double>(d - 1) * edge_ : 0.0;
    };
    for (std::uint32_t cz = b0[2]; cz <= b1[2]; ++cz) {
      const double gz = gap(cz, c[2]);
      for (std::uint32_t cy = b0[1]; cy <= b1[1]; ++cy) {
        const double gy = gap(cy, c[1]);
        const double left = far * far - gy * gy - gz * gz;
        if (left < 0.0) continue;
        const auto hx = static_cast<std::uint32_t>(std::min(std::ceil(std::sqrt(left) * inv_), 4.0e9));
        const std::uint32_t x0 = c[0] > hx ? c[0] - hx : 0;
        const auto x1 = static_cast<std::uint32_t>(std::min<std::uint64_t>(std::uint64_t(c[0]) + hx, dims_[0] - 1));
        std::uint32_t begin, end;
        if (row_run(cy, cz, x0, x1, begin, end)) f(begin, end);
      }
    }
  }
  // At least as many points as any block(c, reach) visits: the most in one cell times the cells
  // of a block, and never more than all of them.
  std::size_t block_bound(double reach) const {
    if (empty()) return 0;
    // block()'s slack at any cell (its largest coordinates are at a corner of the grid's box).
    double far = 0.0;
    for (int a = 0; a < 3; ++a)
      far += std::max(std::abs(lo_[a]), std::abs(lo_[a] + (dims_[a] + 1.0) * edge_)) + std::abs(lo_[a]) + edge_;
    const double h = std::ceil((reach + 16.0 * static_cast<double>(std::numeric_limits<Scalar>::epsilon()) * far) * inv_);
    const double side = 2.0 * std::min(h, 4096.0) + 1.0;
    const double cells = std::min(side, static_cast<double>(dims_[0])) * std::min(side, static_cast<double>(dims_[1])) *
                         std::min(side, static_cast<double>(dims_[2]));
    return static_cast<std::size_t>(std::min(cells * static_cast<double>(max_cell_), static_cast<double>(size())));
  }
  std::size_t size() const { return cell_start_.empty() ? 0 : cell_start_.back(); }

  // The slack of the bounds at cell c's corner.
  double slack_at(const std::uint32_t c[3]) const {
    double p[3];
    for (int a = 0; a < 3; ++a) p[a] = lo_[a] + (c[a] + 1.0) * edge_;
    const double ulp = 16.0 * static_cast<double>(std::numeric_limits<Scalar>::epsilon());
    return ulp * (std::abs(p[0]) + std::abs(p[1]) + std::abs(p[2]) + std::abs(lo_[0]) + std::abs(lo_[1]) +
                  std::abs(lo_[2]) + 3.0 * edge_);
  }
  // The slack of the bounds near p (see scan()).
  double slack(const Scalar* p) const {
    const double ulp = 16.0 * static_cast<double>(std::numeric_limits<Scalar>::epsilon());
    return ulp * (std::abs(static_cast<double>(p[0])) + std::abs(static_cast<double>(p[1])) +
                  std::abs(static_cast<double>(p[2])) + std::abs(lo_[0]) + std::abs(lo_[1]) +
                  std::abs(lo_[2]) + 3.0 * edge_);
  }

  // Offers every point that can beat the result set's worstDist() to rs.addPoint(d2, compact
  // index), the interface of nanoflann's result sets; `xyz` is the compact copy build() ordered.
  // A result set whose worstDist() is infinite (k nearest, no bound) must have clear().
  template <class ResultSet>
  void search(ResultSet& rs, const Scalar* xyz, const Scalar* q) const {
    if (empty()) return;
    if (std::isfinite(rs.worstDist())) {
      scan(rs, xyz, q, std::numeric_limits<double>::infinity());
      return;
    }
    // No bound yet: search within r, doubling r until the set is full with its worst inside r,
    // or r covers the whole grid (then every point was offered).
    double span2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double d = std::max(std::abs(static_cast<double>(q[a]) - span_lo_[a]),
                                std::abs(static_cast<double>(q[a]) - span_hi_[a]));
      span2 += d * d;
    }
    const double occupied_rows = static_cast<double>(occupied_.size() - 1);
    for (double r = edge_;; r *= 2.0) {
      const bool last = r * r >= span2;
      const double side = 2.0 * r * inv_ + 2.0;  // rows a side of the bound's square
      if (side * side > occupied_rows) {
        scan_occupied(rs, xyz, q);
        return;
      }
      const Scalar limit = scan(rs, xyz, q, last ? std::numeric_limits<double>::infinity() : r * r);
      // Full, with its worst (the next value above the k-th distance) within the limit: every
      // point not offered was at the limit or beyond, so none could have entered.
      if (last || (rs.full() && rs.worstDist() <= limit)) return;
      rs.clear();
    }
  }

 private:
  // The automatic edge: count the points in each cell of a 2 cm grid (a hash table of their
  // keys; every 8th point of large clouds), then scale the edge so that a point's cell holds about kAutoPointsPerCell points, as
  // on a surface, where the count grows as the edge squared. Clamped to [2 mm, 8 cm].
  double auto_edge(const std::vector<Scalar>& xyz, std::size_t n, const double lo[3]) {
    constexpr double kProbe = 0.02;
    // Every step-th point: a table that stays in cache. Each sampled point then sees about
    // 1 + (m - 1) / step sampled points in its cell of m, which is undone below.
    const std::size_t step = n >= 8192 ? 8 : 1;
    const std::size_t samples = (n + step - 1) / step;
    std::size_t size = 16;
    while (size < 2 * samples) size *= 2;
    hash_.assign(size, ~std::uint64_t(0));
    hits_.assign(size, 0);
    for (std::size_t p = 0; p < n; p += step) {
      std::uint64_t key = 0;
      for (std::size_t a = 0; a < 3; ++a) {
        const double c = std::floor((static_cast<double>(xyz[3 * p + a]) - lo[a]) / kProbe);
        key = key * 0x100000ull + static_cast<std::uint64_t>(std::min(c, 1048575.0));
      }
      std::size_t slot = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & (size - 1);
      while (hash_[slot] != key && hash_[slot] != ~std::uint64_t(0)) slot = (slot + 1) & (size - 1);
      hash_[slot] = key;
      ++hits_[slot];
    }
    // The occupancy a point sees (the mean over points, not over cells: a sprinkle of lone
    // outliers does not pull it down).
    double sum_sq = 0.0;
    for (const std::uint32_t h : hits_) sum_sq += static_cast<double>(h) * static_cast<double>(h);
    const double seen = sum_sq / static_cast<double>(samples);
    const double per_cell = std::max(1.0 + (seen - 1.0) * static_cast<double>(step), 1.0);
    return std::min(std::max(kProbe * std::sqrt(kAutoPointsPerCell / per_cell), 0.002), 0.08);
  }

  // The points [begin, end) of row (cy, cz)'s occupied cells i0..i1; false when there are none.
  bool row_run(std::uint32_t cy, std::uint32_t cz, std::uint32_t x0, std::uint32_t x1, std::uint32_t& begin,
               std::uint32_t& end) const {
    const std::size_t row = static_cast<std::size_t>(cz) * dims_[1] + cy;
    const std::uint32_t* first = cell_x_.data() + row_first_[row];
    const std::uint32_t* last = cell_x_.data() + row_first_[row + 1];
    const std::uint32_t* c = std::lower_bound(first, last, x0);
    const std::uint32_t* e = c;
    while (e != last && *e <= x1) ++e;
    begin = cell_start_[static_cast<std::size_t>(c - cell_x_.data())];
    end = cell_start_[static_cast<std::size_t>(e - cell_x_.data())];
    return c != e;
  }

  std::uint32_t coord(double v, int a) const {
    const double c = std::floor((v - lo_[a]) * inv_);
    if (!(c > 0.0)) return 0;
    const double top = static_cast<double>(dims_[a] - 1);
    return static_cast<std::uint32_t>(std::min(c, top));
  }

  // Stable counting sort of perm_ by key(p) < buckets; `first`: perm_ starts as the identity.
  template <class Key>
  void counting_sort(std::uint32_t buckets, Key&& key, bool first) {
    const std::size_t n = perm_.size();
    count_.assign(static_cast<std::size_t>(buckets) + 1, 0);
    if (first)
      for (std::size_t p = 0; p < n; ++p) tmp_[p] = static_cast<std::uint32_t>(p);
    else
      tmp_.swap(perm_);
    for (std::size_t j = 0; j < n; ++j) ++count_[static_cast<std::size_t>(key(tmp_[j])) + 1];
    for (std::size_t b = 0; b < buckets; ++b) count_[b + 1] += count_[b];
    for (std::size_t j = 0; j < n; ++j) perm_[count_[key(tmp_[j])]++] = tmp_[j];
  }

  // The cell range [c0, c1] on axis a that can hold a point within r of q (false: none). An open
  // face's cell holds everything beyond it.
  bool range(double q, double r, int a, std::uint32_t& c0, std::uint32_t& c1) const {
    double f0 = std::floor((q - r - lo_[a]) * inv_);
    double f1 = std::floor((q + r - lo_[a]) * inv_);
    const double top = static_cast<double>(dims_[a] - 1);
    if (f1 < 0.0) {
      if (!open_lo_[a]) return false;
      f1 = 0.0;
    }
    if (f0 > top) {
      if (!open_hi_[a]) return false;
      f0 = top;
    }
    c0 = f0 > 0.0 ? static_cast<std::uint32_t>(f0) : 0;
    c1 = static_cast<std::uint32_t>(std::min(f1, top));
    return true;
  }
  // Distance from q to the slab of cell c on axis a (0 inside); an open face's slab is unbounded
  // outward.
  double gap(double q, std::uint32_t c, int a) const {
    const double c_lo = lo_[a] + c * edge_;
    const double below = c == 0 && open_lo_[a] ? 0.0 : c_lo - q;
    const double above = c + 1 == dims_[a] && open_hi_[a] ? 0.0 : q - (c_lo + edge_);
    return std::max({below, above, 0.0});
  }

  // The bulk of the points' box, for a grid whose whole box would not fit its row table: on each
  // axis the 0.5 % and 99.5 % quantiles of (a sample of) the coordinates, widened on each side by
  // half their spread and by two cells, within [lo, hi].
  void bulk_box(const std::vector<Scalar>& xyz, std::size_t n, double lo[3], double hi[3]) {
    const std::size_t step = std::max<std::size_t>(1, n / 4096);
    for (int a = 0; a < 3; ++a) {
      sample_.clear();
      for (std::size_t p = 0; p < n; p += step) sample_.push_back(static_cast<double>(xyz[3 * p + static_cast<std::size_t>(a)]));
      const std::size_t m = sample_.size();
      const auto at = [&](std::size_t k) {
        std::nth_element(sample_.begin(), sample_.begin() + static_cast<std::ptrdiff_t>(k), sample_.end());
        return sample_[k];
      };
      const double q0 = at(m / 200), q1 = at(m - 1 - m / 200);
      const double wide = 0.5 * (q1 - q0) + 2.0 * edge_;
      lo[a] = std::max(lo[a], q0 - wide);
      hi[a] = std::min(hi[a], q1 + wide);
    }
  }

  // An unbounded search (the k nearest) over the occupied rows and cells, nearest rows in storage
  // order first, each skipped when its gap to q is beyond the result set's current worst distance.
  template <class ResultSet>
  void scan_occupied(ResultSet& rs, const Scalar* xyz, const Scalar* q) const {
    const double qd[3] = {static_cast<double>(q[0]), static_cast<double>(q[1]), static_cast<double>(q[2])};
    const double ulp = 16.0 * static_cast<double>(std::numeric_limits<Scalar>::epsilon());
    const double slack = this->slack(q);
    Scalar worst = rs.worstDist();
    const auto reach2 = [&](Scalar w) {
      if (!std::isfinite(w)) return std::numeric_limits<double>::infinity();
      const double r = std::sqrt(static_cast<double>(w)) * (1.0 + ulp) + slack;
      return r * r;
    };
    double r2 = reach2(worst);
    Neighbor<Scalar> batch[kBatch];
    std::uint32_t m = 0;
    const auto flush = [&] {
      offer_batch(rs, batch, m);
      m = 0;
      worst = rs.worstDist();
      r2 = reach2(worst);
    };
    const auto visit = [&](std::size_t o) {
      const OccupiedRow& row = occupied_[o];
      const double gy = std::max(gap(qd[1], row.y, 1) - slack, 0.0);
      const double gz = std::max(gap(qd[2], row.z, 2) - slack, 0.0);
      const double g2 = gy * gy + gz * gz;
      if (g2 > r2) return;
      for (std::uint32_t c = row.first; c < occupied_[o + 1].first; ++c) {
        const double gx = std::max(gap(qd[0], cell_x_[c], 0) - slack, 0.0);
        if (g2 + gx * gx > r2) continue;
        for (std::uint32_t i = cell_start_[c], end = cell_start_[c + 1]; i < end;) {
          const std::uint32_t stop = std::min<std::uint32_t>(end, i + (kBatch - m));
          gather(xyz, q, i, stop, worst, batch, m);
          i = stop;
          if (m == kBatch) flush();
          // Full of points at distance 0: the rest of this cell (in index order) loses every tie
          // (see scan()).
          if (m == 0 && full_at_zero(worst)) break;
        }
        if (!rs.full() && m > 0) flush();  // a first bound as early as possible
      }
      if (m > 0) flush();
    };
    // Outward from q's row in storage order (z, then y): near rows first give a tight bound soon.
    const std::uint64_t key = static_cast<std::uint64_t>(coord(qd[2], 2)) * dims_[1] + coord(qd[1], 1);
    const std::size_t rows = occupied_.size() - 1;
    const auto at = std::lower_bound(occupied_.begin(), occupied_.begin() + static_cast<std::ptrdiff_t>(rows), key,
                                     [this](const OccupiedRow& r, std::uint64_t k) {
                                       return static_cast<std::uint64_t>(r.z) * dims_[1] + r.y < k;
                                     });
    std::size_t up = static_cast<std::size_t>(at - occupied_.begin()), down = up;
    while (up < rows || down > 0) {
      if (up < rows) visit(up++);
      if (down > 0) visit(--down);
    }
  }

  // Offers the points of the cells within the bound: the result set's worst distance, and only
  // those with d^2 < limit2 (a squared distance). Returns that limit in Scalar.
  template <class ResultSet>
  Scalar scan(ResultSet& rs, const Scalar* xyz, const Scalar* q, double limit2) const {
    const double qd[3] = {static_cast<double>(q[0]), static_cast<double>(q[1]), static_cast<double>(q[2])};
    // Slack on every bound: d^2 in Scalar may round below the bound for a point slightly
    // outside it, and the cell coordinates round too.
    const double ulp = 16.0 * static_cast<double>(std::numeric_limits<Scalar>::epsilon());
    const double slack = this->slack(q);
    const auto reach = [&](Scalar worst) {
      return std::sqrt(std::min(static_cast<double>(worst), limit2)) * (1.0 + ulp) + slack;
    };
    // Within limit2 only: a point beyond it cannot matter (a wider pass comes if it would).
    const Scalar limit = limit2 < static_cast<double>(std::numeric_limits<Scalar>::max())
                             ? static_cast<Scalar>(limit2)
                             : std::numeric_limits<Scalar>::infinity();
    Scalar worst = std::min(rs.worstDist(), limit);
    double r = reach(worst);
    // The points within the bound are gathered here (compact indices) and handed over in batches.
    Neighbor<Scalar> batch[kBatch];
    std::uint32_t m = 0;
    std::uint32_t z0, z1, y0, y1;
    if (!range(qd[2], r, 2, z0, z1) || !range(qd[1], r, 1, y0, y1)) return limit;
    // The points of the query's own cell: [own_begin, own_end).
    std::uint32_t own[3], own_begin = 0, own_end = 0;
    cell_of(q, own);
    if (!row_run(own[1], own[2], own[0], own[0], own_begin, own_end)) own_begin = own_end = 0;
    for (std::uint32_t cz = z0; cz <= z1; ++cz) {
      const double gz = std::max(gap(qd[2], cz, 2) - slack, 0.0);
      for (std::uint32_t cy = y0; cy <= y1; ++cy) {
        const double gy = std::max(gap(qd[1], cy, 1) - slack, 0.0);
        if (gy * gy + gz * gz > r * r) continue;
        std::uint32_t x0, x1;
        if (!range(qd[0], std::sqrt(r * r - (gy * gy + gz * gz)) + slack, 0, x0, x1)) continue;
        std::uint32_t begin, end;
        if (!row_run(cy, cz, x0, x1, begin, end)) continue;
        for (std::uint32_t i = begin; i < end;) {
          const std::uint32_t stop = std::min<std::uint32_t>(end, i + (kBatch - m));
          gather(xyz, q, i, stop, worst, batch, m);
          i = stop;
          if (m == kBatch) {
            offer_batch(rs, batch, m);
            m = 0;
            worst = std::min(rs.worstDist(), limit);
            // Full of points at distance 0 (the bound is the next value above 0, for ties): the
            // rest of the query's own cell cannot enter. Its points are stored in index order,
            // so they come after every one kept and lose each tie; and a point at distance 0 is
            // a copy of the query, in this cell. Skipping them makes n copies of one point cost
            // O(cap) a query, not O(n). (Other cells are scanned as ever.)
            if (i > own_begin && i < own_end && full_at_zero(worst)) i = own_end;
          }
        }
        r = reach(worst);
      }
    }
    offer_batch(rs, batch, m);
    return limit;
  }

  static constexpr std::uint32_t kBatch = 1024;

  // A result set's worst distance says it is full of points at distance 0 from the query: its
  // bound is then the next value above 0 (or 0 itself), so no point of the rest of a cell, stored
  // in index order, can enter.
  static bool full_at_zero(Scalar worst) { return worst <= std::numeric_limits<Scalar>::denorm_min(); }

  // Points [i, stop) (stop - i <= kBatch - m) into batch[m..): branch-free, every point is
  // written and the count m moves on for those with d^2 < worst.
  static void gather(const Scalar* xyz, const Scalar* q, std::uint32_t i, std::uint32_t stop, Scalar worst,
                     Neighbor<Scalar>* batch, std::uint32_t& m) {
    for (; i < stop; ++i) {
      const Scalar* v = xyz + 3 * static_cast<std::size_t>(i);
      const Scalar dx = q[0] - v[0];
      const Scalar dy = q[1] - v[1];
      const Scalar dz = q[2] - v[2];
      const Scalar d = dx * dx + dy * dy + dz * dz;
      batch[m] = Neighbor<Scalar>{static_cast<Index>(i), d};
      m += d < worst ? 1u : 0u;
    }
  }

  // An occupied row: its cell coordinates y, z and its first cell; a last entry holds the end.
  struct OccupiedRow {
    std::uint32_t y, z, first;
  };

  double lo_[3] = {0.0, 0.0, 0.0};
  double span_lo_[3] = {0.0, 0.0, 0.0};    // the points' own box (the grid's may be narrower)
  double span_hi_[3] = {0.0, 0.0, 0.0};
  bool open_lo_[3] = {false, false, false};  // points lie below the grid's first cell on axis a
  bool open_hi_[3] = {false, false, false};  // or beyond its last
  double edge_ = 0.0;
  double inv_ = 0.0;
  std::uint32_t dims_[3] = {0, 0, 0};
  std::vector<std::uint32_t> row_first_;   // per row (j + k * dims_y), its first cell; rows + 1
  std::vector<std::uint32_t> cell_x_;      // per occupied cell, its i
  std::vector<std::uint32_t> cell_start_;  // per occupied cell, its first point; cells + 1
  std::vector<OccupiedRow> occupied_;      // the occupied rows in storage order; + 1
  std::uint32_t max_cell_ = 0;             // the most points in one cell
  std::vector<double> sample_;             // build scratch: bulk_box()'s coordinates
  std::vector<std::uint64_t> key_;         // build scratch: per point (row << 32 | i)
  std::vector<std::uint64_t> hash_;        // build scratch: the automatic edge's cell set
  std::vector<std::uint32_t> hits_;        // and the points in each
  std::vector<std::uint32_t> perm_, tmp_, count_;
  std::vector<Scalar> scratch_xyz_;
  std::vector<Index> scratch_index_;
};

}  // namespace detail
}  // namespace surfgrasp
