// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// A sparse voxel grid over a cloud: the finite points bucketed by cubic cell of edge `leaf`,
/// cell (i, j, k) = floor(p / leaf) per axis, as PCL's VoxelGrid assigns them. Each occupied
/// cell (a voxel) knows its points and their centroid; cells are found by integer coordinates.
///
/// The grid doubles as a radius search for queries whose radius is at most a few leaves: every
/// point within R of a query in cell c lies in the cells c + [-m, m]^3, m = ceil(R / leaf).
/// Building it is a counting sort (O(N + cells)) when the bounding box is small against N, else
/// a comparison sort; rebuilding reuses the buffers, so a loop over similar clusters stops
/// allocating.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "surfgrasp/core/assert.hpp"
#include "surfgrasp/core/neighbors.hpp"
#include "surfgrasp/core/point_span.hpp"

namespace surfgrasp {

/// Integer coordinates of a cell.
using Cell = Eigen::Matrix<std::int32_t, 3, 1>;

template <class Scalar>
class VoxelGrid {
 public:
  /// Bucket the finite points of `points` into cells of edge `leaf`.
  /// @return ok; empty_input when no point is finite (the grid is empty); invalid_argument for
  /// a leaf that is not positive and finite, or a cloud whose extent over leaf exceeds 2^20 cells
  /// per axis.
  [[nodiscard]] Status build(PointSpan<Scalar> points, Scalar leaf);

  Scalar leaf() const { return leaf_; }
  /// Number of occupied cells.
  Index size() const { return static_cast<Index>(cells_.size()); }
  /// Integer coordinates of voxel `v`.
  const Cell& cell(Index v) const { return cells_[static_cast<std::size_t>(v)]; }
  /// Centroid of voxel `v`'s points (accumulated in double).
  const Vector3<Scalar>& centroid(Index v) const { return centroids_[static_cast<std::size_t>(v)]; }
  /// Indices (into the built span) of voxel `v`'s points.
  Span<const Index> points_of(Index v) const {
    const auto b = start_[static_cast<std::size_t>(v)];
    return Span<const Index>(order_.data() + b, static_cast<std::size_t>(start_[static_cast<std::size_t>(v) + 1] - b));
  }
  /// The voxel at cell `c`, or -1 when the cell is empty or outside the grid.
  Index find(const Cell& c) const;
  /// The cell of a position, as build() assigns points.
  Cell cell_of(const Vector3<Scalar>& p) const {
    return Cell(cell_coord(p.x()), cell_coord(p.y()), cell_coord(p.z()));
  }

  /// Neighbours of `q` strictly within `radius` among the built points, unsorted, into `out`
  /// (cleared first; it keeps its capacity): voxel by voxel, each voxel's points in order.
  /// `points` is the span the grid was built on; the grid tests its own copy of their coordinates,
  /// kept contiguous in voxel order.
  void radius(PointSpan<Scalar> points, const Vector3<Scalar>& q, Scalar radius,
              std::vector<Neighbor<Scalar>>& out) const;

 private:
  // build()'s stages: the cells' box (lo_, dims_) and the valid points' count; the points grouped
  // by voxel (order_, start_, keys_) by a counting sort over a dense cell table or a sort of
  // (cell, point) pairs; each voxel's cell and centroid and the coordinates in voxel order.
  Status cell_bounds(PointSpan<Scalar> points, Index& finite);
  void group_dense(std::size_t cells, Index finite);
  void group_sparse(Index finite);
  void finish_voxels(PointSpan<Scalar> points);

  std::int32_t cell_coord(Scalar x) const { return static_cast<std::int32_t>(std::floor(x * inv_leaf_)); }
  std::int64_t linear(const Cell& c) const {
    return (static_cast<std::int64_t>(c.z() - lo_.z()) * dims_.y() + (c.y() - lo_.y())) * dims_.x() +
           (c.x() - lo_.x());
  }
  bool inside(const Cell& c) const {
    return (c.array() >= lo_.array()).all() && (c.array() < (lo_ + dims_).array()).all();
  }

  Scalar leaf_ = Scalar(0);
  Scalar inv_leaf_ = Scalar(0);
  Cell lo_ = Cell::Zero();
  Cell dims_ = Cell::Zero();
  bool is_dense_ = false;
  std::vector<Cell> cells_;                 // per voxel, in increasing linear order
  std::vector<std::int64_t> keys_;          // per voxel: linear index (sparse mode lookup)
  std::vector<Index> cell_table_;                // per cell: voxel or -1 (dense mode lookup)
  std::vector<Index> start_;                // per voxel: first entry in order_ (size + 1)
  std::vector<Index> order_;                // point indices grouped by voxel
  std::vector<Scalar> xs_, ys_, zs_;        // their coordinates, in the same order (radius())
  Index built_cols_ = 0;                    // the built span's size
  std::vector<Vector3<Scalar>> centroids_;  // per voxel
  std::vector<std::int64_t> point_key_;     // scratch: per point linear index or -1
  std::vector<std::pair<std::int64_t, Index>> pairs_;  // scratch of the sparse build
};

template <class Scalar>
Status VoxelGrid<Scalar>::build(PointSpan<Scalar> points, Scalar leaf) {
  cells_.clear();
  keys_.clear();
  start_.assign(1, 0);
  order_.clear();
  centroids_.clear();
  if (!(leaf > Scalar(0)) || !std::isfinite(leaf)) return Status::invalid_argument;
  leaf_ = leaf;
  inv_leaf_ = Scalar(1) / leaf;
  Index finite = 0;
  const Status bounded = cell_bounds(points, finite);
  if (bounded != Status::ok) return bounded;
  const Index n = static_cast<Index>(points.cols());
  point_key_.resize(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) {
    const Vector3<Scalar> p = points.col(i);
    point_key_[static_cast<std::size_t>(i)] = is_valid_point(p) ? linear(cell_of(p)) : -1;
  }
  order_.resize(static_cast<std::size_t>(finite));
  const double total = double(dims_.x()) * double(dims_.y()) * double(dims_.z());
  is_dense_ = total <= 16.0 * double(finite) + 65536.0;
  if (is_dense_)
    group_dense(static_cast<std::size_t>(total), finite);
  else
    group_sparse(finite);
  finish_voxels(points);
  return Status::ok;
}

template <class Scalar>
Status VoxelGrid<Scalar>::cell_bounds(PointSpan<Scalar> points, Index& finite) {
  Cell lo = Cell::Constant(std::numeric_limits<std::int32_t>::max());
  Cell hi = Cell::Constant(std::numeric_limits<std::int32_t>::min());
  constexpr double kMaxCells = double(1 << 20);
  finite = 0;
  for (Index i = 0; i < static_cast<Index>(points.cols()); ++i) {
    const Vector3<Scalar> p = points.col(i);
    if (!is_valid_point(p)) continue;
    for (int a = 0; a < 3; ++a) {
      const double c = std::floor(static_cast<double>(p(a) * inv_leaf_));
      if (!(std::abs(c) < kMaxCells)) return Status::invalid_argument;
    }
    const Cell c = cell_of(p);
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
    ++finite;
  }
  if (finite == 0) {
    dims_ = Cell::Zero();
    return Status::empty_input;
  }
  lo_ = lo;
  dims_ = hi - lo + Cell::Ones();
  if ((dims_.array() > std::int32_t(1 << 20)).any()) return Status::invalid_argument;
  return Status::ok;
}

template <class Scalar>
void VoxelGrid<Scalar>::group_dense(std::size_t cells, Index finite) {
  // Counting sort by linear cell index; the per-cell table then answers find() in O(1).
  const Index n = static_cast<Index>(point_key_.size());
  cell_table_.assign(cells, 0);
  for (const std::int64_t key : point_key_)
    if (key >= 0) ++cell_table_[static_cast<std::size_t>(key)];
  Index offset = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    const Index count = cell_table_[c];
    if (count == 0) {
      cell_table_[c] = -1;
      continue;
    }
    cell_table_[c] = static_cast<Index>(keys_.size());
    keys_.push_back(static_cast<std::int64_t>(c));
    offset += count;
    start_.push_back(offset);
  }
  // start_[v + 1] is the end of voxel v; filling from the back (stable) moves it to the voxel's
  // beginning, which is where start_[v] belongs: shift the array down by one.
  for (Index i = n - 1; i >= 0; --i) {
    const auto key = point_key_[static_cast<std::size_t>(i)];
    if (key < 0) continue;
    const auto v = static_cast<std::size_t>(cell_table_[static_cast<std::size_t>(key)]);
    order_[static_cast<std::size_t>(--start_[v + 1])] = i;
  }
  for (std::size_t v = 0; v < keys_.size(); ++v) start_[v] = start_[v + 1];
  start_[keys_.size()] = finite;
}

template <class Scalar>
void VoxelGrid<Scalar>::group_sparse(Index finite) {
  // Sort (cell, point) pairs; the voxels' keys then answer find() by binary search.
  pairs_.clear();
  pairs_.reserve(static_cast<std::size_t>(finite));
  for (std::size_t i = 0; i < point_key_.size(); ++i)
    if (point_key_[i] >= 0) pairs_.emplace_back(point_key_[i], static_cast<Index>(i));
  std::sort(pairs_.begin(), pairs_.end());
  for (std::size_t e = 0; e < pairs_.size(); ++e) {
    if (e == 0 || pairs_[e].first != pairs_[e - 1].first) {
      if (e > 0) start_.push_back(static_cast<Index>(e));
      keys_.push_back(pairs_[e].first);
    }
    order_[e] = pairs_[e].second;
  }
  start_.push_back(static_cast<Index>(pairs_.size()));
}

template <class Scalar>
void VoxelGrid<Scalar>::finish_voxels(PointSpan<Scalar> points) {
  // Each voxel's cell and centroid, then the points' coordinates in voxel order (radius()).
  cells_.resize(keys_.size());
  centroids_.resize(keys_.size());
  for (std::size_t v = 0; v < keys_.size(); ++v) {
    std::int64_t k = keys_[v];
    const auto x = static_cast<std::int32_t>(k % dims_.x());
    k /= dims_.x();
    const auto y = static_cast<std::int32_t>(k % dims_.y());
    const auto z = static_cast<std::int32_t>(k / dims_.y());
    cells_[v] = lo_ + Cell(x, y, z);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    const auto pts = points_of(static_cast<Index>(v));
    for (const Index i : pts) sum += points.col(i).template cast<double>();
    centroids_[v] = (sum / static_cast<double>(pts.size())).template cast<Scalar>();
  }
  built_cols_ = static_cast<Index>(points.cols());
  xs_.resize(order_.size());
  ys_.resize(order_.size());
  zs_.resize(order_.size());
  for (std::size_t e = 0; e < order_.size(); ++e) {
    const auto p = points.col(order_[e]);
    xs_[e] = p.x(), ys_[e] = p.y(), zs_[e] = p.z();
  }
}

namespace detail {
// The entries [b, e) of a grid's coordinate arrays within r2 of q, appended to `out` in order as
// {order[k], d^2}, d = p - q.
template <class Scalar>
inline void scan_entries(const Scalar* xs, const Scalar* ys, const Scalar* zs, const Index* order, Index b, Index e,
                         Scalar qx, Scalar qy, Scalar qz, Scalar r2, std::vector<Neighbor<Scalar>>& out) {
  for (Index k = b; k < e; ++k) {
    const Scalar dx = xs[k] - qx, dy = ys[k] - qy, dz = zs[k] - qz;
    const Scalar s = dx * dx + dy * dy + dz * dz;
    if (s < r2) out.push_back(Neighbor<Scalar>{order[k], s});
  }
}
}  // namespace detail

template <class Scalar>
Index VoxelGrid<Scalar>::find(const Cell& c) const {
  if (cells_.empty() || !inside(c)) return -1;
  const std::int64_t key = linear(c);
  if (is_dense_) return cell_table_[static_cast<std::size_t>(key)];
  const auto it = std::lower_bound(keys_.begin(), keys_.end(), key);
  return it != keys_.end() && *it == key ? static_cast<Index>(it - keys_.begin()) : -1;
}

template <class Scalar>
void VoxelGrid<Scalar>::radius(PointSpan<Scalar> points, const Vector3<Scalar>& q, Scalar radius,
                               std::vector<Neighbor<Scalar>>& out) const {
  out.clear();
  if (cells_.empty() || !is_finite_point(q) || !(radius > Scalar(0))) return;
  // Cells within ceil(R / leaf) of the query's cell, clipped to the grid (a huge radius costs
  // at most the whole grid).
  const double reach = std::min(std::ceil(static_cast<double>(radius) / static_cast<double>(leaf_)), double(1 << 21));
  const auto m = static_cast<std::int64_t>(reach);
  Cell lo, hi;
  for (int a = 0; a < 3; ++a) {
    const double qd = std::clamp(std::floor(static_cast<double>(q(a)) * static_cast<double>(inv_leaf_)), -1e15, 1e15);
    const auto qc = static_cast<std::int64_t>(qd);
    lo(a) = static_cast<std::int32_t>(std::max<std::int64_t>(qc - m, lo_(a)));
    hi(a) = static_cast<std::int32_t>(std::min<std::int64_t>(qc + m, std::int64_t(lo_(a)) + dims_(a) - 1));
    if (lo(a) > hi(a)) return;  // the ball misses the grid
  }
  SURFGRASP_ASSERT(static_cast<Index>(points.cols()) == built_cols_);  // the span the grid was built on
  (void)points;  // the grid tests its copy of those points
  const Scalar r2 = radius * radius;
  const auto scan = [&](Index v) {
    const Index b = start_[static_cast<std::size_t>(v)], e = start_[static_cast<std::size_t>(v) + 1];
    detail::scan_entries(xs_.data(), ys_.data(), zs_.data(), order_.data(), b, e, q.x(), q.y(), q.z(), r2, out);
  };
  const double box_cells = double(hi.x() - lo.x() + 1) * double(hi.y() - lo.y() + 1) * double(hi.z() - lo.z() + 1);
  if (box_cells > double(size())) {  // fewer voxels than cells in the box: test the voxels
    for (Index v = 0; v < size(); ++v) {
      const Cell& c = cells_[static_cast<std::size_t>(v)];
      if ((c.array() >= lo.array()).all() && (c.array() <= hi.array()).all()) scan(v);
    }
    return;
  }
  Cell cc;
  for (cc.z() = lo.z(); cc.z() <= hi.z(); ++cc.z())
    for (cc.y() = lo.y(); cc.y() <= hi.y(); ++cc.y())
      for (cc.x() = lo.x(); cc.x() <= hi.x(); ++cc.x()) {
        const Index v = find(cc);
        if (v >= 0) scan(v);
      }
}

}  // namespace surfgrasp

// Compiled in the library for float and double (src/instantiate.cpp, the same list): a user of
// surfgrasp::surfgrasp (which defines SURFGRASP_EXTERN_TEMPLATES) links these rather than compiles
// them again; a user of the header-only surfgrasp::headers compiles them.
#if defined(SURFGRASP_EXTERN_TEMPLATES) && SURFGRASP_EXTERN_TEMPLATES
namespace surfgrasp {
#define SURFGRASP_EXTERN_VOXELS(S) extern template class VoxelGrid<S>;
SURFGRASP_EXTERN_VOXELS(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_EXTERN_VOXELS(double)
#endif
#undef SURFGRASP_EXTERN_VOXELS
}  // namespace surfgrasp
#endif
