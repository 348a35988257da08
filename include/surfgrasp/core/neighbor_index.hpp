// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// NeighborIndex: exact k-nearest and radius neighbour search over a PointSpan: by default a grid of
/// cells, built for the per-point stages' many small searches; or nanoflann's kd-tree, or
/// surfgrasp's own kd-tree.

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <type_traits>
#include <vector>

#include "surfgrasp/core/impl/cell_index.hpp"
#include "surfgrasp/core/impl/native_kdtree.hpp"
#include "surfgrasp/core/neighbors.hpp"
#include "surfgrasp/core/point_span.hpp"

// The firmware profile (SURFGRASP_FIRMWARE, core/types.hpp) builds without exceptions, where
// nanoflann does not compile.
#if !SURFGRASP_FIRMWARE && !(defined(__cpp_exceptions) || defined(__EXCEPTIONS))
#error "surfgrasp: built without exceptions, define SURFGRASP_FIRMWARE=1 (cmake -DSURFGRASP_FIRMWARE=ON): nanoflann needs exceptions"
#endif

namespace surfgrasp {

/// What answers a NeighborIndex's queries. All are exact and find the same neighbour sets (the parity
/// tests hold them against each other and against brute force); unsorted lists may come in
/// another order.
enum class NeighborBackend : std::uint8_t {
  nanoflann,  ///< nanoflann's KDTreeSingleIndexAdaptor (not in the firmware profile)
  native,     ///< surfgrasp's own tree (core/impl/native_kdtree.hpp): never throws
  /// Not a tree: a uniform grid of cubic cells of edge NeighborIndexParams::cell_size
  /// (core/impl/cell_index.hpp): an O(N) build and the fastest searches for radii of a few cell
  /// edges and k nearest on surfaces of even density. Any query stays exact. A radius far wider
  /// than the cells visits many of them; the k nearest of an isolated point cost about a pass
  /// over the occupied rows of cells (a tree's cost there is logarithmic); far outliers sit in
  /// the grid's face cells and change nothing else. Never throws. The default.
  cells,
};

/// The backend a NeighborIndex uses unless told otherwise: the cell grid, in every profile. Its lists
/// are the trees' (unsorted ones may come in another order, so sums over them may differ in the
/// last bits).
inline constexpr NeighborBackend kDefaultNeighborBackend = NeighborBackend::cells;

/// Parameters of a NeighborIndex build.
struct NeighborIndexParams {
  /// Maximum points per leaf (nanoflann's leaf_max_size), >= 1. 24 was the fastest of
  /// {8, 12, 24, 48} for 2 cm radius and k = 30 searches on 100k Kinect-density points.
  Index leaf_size = 24;
  /// nanoflann backend: store the points in Morton (Z-curve) order and visit them in that order
  /// in the per-point drivers, cache-friendly for clouds in any input order (O(N) radix sort at
  /// build). The native backend always stores them in its leaves' order, spatially coherent too.
  bool spatial_order = true;
  /// cells backend: the cell edge (m), > 0, or 0 for an automatic one: the edge at which an
  /// occupied cell holds about 16 points, from a count of the cells of a 2 cm grid (one hashing
  /// pass), within [2 mm, 8 cm]; about 8 mm on Kinect-density clouds at 1 m. The grid's row
  /// table is bounded by max(4N, 65536) rows: when the cloud's box does not fit, the grid spans
  /// the box of the bulk of the points (the outliers beyond it go to its face cells), and only
  /// when that does not fit either does the edge grow (cell_edge() tells). Any edge gives the
  /// same answers; it changes only the speed.
  double cell_size = 0.0;
  /// The tree. Asking for nanoflann in the firmware profile is invalid_argument.
  NeighborBackend backend = kDefaultNeighborBackend;
};

namespace detail {
template <class Scalar>
struct NanoflannIndex;  // defined in impl/neighbor_index_impl.hpp
}

/// Exact neighbour search in 3-D, built once over the finite points of a PointSpan.
///
/// The tree keeps a compact copy of the finite points (12 or 24 bytes each, in the input's
/// scalar type) so that searches run over contiguous memory whatever the input stride; it does
/// not keep a reference to the input. Every index it returns is an index into the PointSpan it
/// was built from. Non-finite input points are left out of the tree; non-finite queries find
/// nothing. Distances are squared and computed in `Scalar`, as FLANN does for PCL.
///
/// Queries are const and thread-safe. Single queries write into caller buffers and never
/// allocate; the batch queries allocate only when their Neighborhoods must grow.
///
/// @note Radius search with a cap keeps the `cap` nearest points strictly inside the radius
/// (d^2 < r^2, as FLANN and nanoflann); a list that reached the cap may miss points and is
/// reported by Neighborhoods::saturated().
template <class Scalar>
class NeighborIndex {
 public:
  NeighborIndex();
  ~NeighborIndex();
  NeighborIndex(NeighborIndex&&) noexcept;
  NeighborIndex& operator=(NeighborIndex&&) noexcept;
  NeighborIndex(const NeighborIndex&) = delete;
  NeighborIndex& operator=(const NeighborIndex&) = delete;

  /// Build over the finite points of `points`. Replaces any previous index.
  /// @return Status::ok; Status::empty_input when no point is finite (the tree is then empty and
  /// every query finds nothing); Status::invalid_argument for leaf_size < 1, or (cells backend)
  /// a cell_size neither 0 nor within [1e-6, 1e3] m, or a box wider than double can measure;
  /// Status::capacity_exceeded if memory runs out (nanoflann backend; the firmware profile
  /// aborts on exhausted memory, as any build without exceptions).
  [[nodiscard]] Status build(PointSpan<Scalar> points, const NeighborIndexParams& params = {});

  /// Number of points in the tree (the finite input points).
  Index size() const { return static_cast<Index>(original_.size()); }
  /// Number of points of the span the tree was built from (finite or not).
  Index source_size() const { return source_size_; }
  /// The backend of the last successful build.
  NeighborBackend backend() const { return backend_; }
  /// cells backend: the edge of the cells built (NeighborIndexParams::cell_size or the automatic one,
  /// or larger: see there); else 0.
  Scalar cell_edge() const { return cells_.empty() ? Scalar(0) : cells_.cell_edge(); }
  /// Internal, for the per-point cursors: the cell grid (nullptr unless the cells backend built
  /// one) and the compact points in storage order (xyz triples; storage_order() has their
  /// source indices).
  const detail::CellIndex<Scalar>* cell_index() const {
    return backend_ == NeighborBackend::cells && !cells_.empty() ? &cells_ : nullptr;
  }
  const Scalar* compact_points() const { return points_.data(); }
  /// Source indices of the finite points in the tree's storage order (spatially coherent when
  /// built with spatial_order): the order in which the per-point drivers visit them.
  Span<const Index> storage_order() const {
    return Span<const Index>(original_.data(), original_.size());
  }

  /// The `k` nearest points to `query`, nearest first (ties by index), into `out[0..k)`.
  /// Only points with d^2 < `bound_sq` are considered (default: all); a bound that is too
  /// small shows as a count below min(k, size()).
  /// @return the number found: min(k, size()) without a bound, or 0 for a non-finite query.
  Index knn(const Vector3<Scalar>& query, Index k, Neighbor<Scalar>* out,
            Scalar bound_sq = std::numeric_limits<Scalar>::infinity()) const;

  /// Points strictly within `radius` of `query`: at most `cap` of them, the nearest ones, into
  /// `out[0..cap)`: sorted by distance (ties by index) when `sorted`, else in tree order with the
  /// nearest entry first (sorting costs ~3x the search itself for lists of ~300).
  /// @return the number found (== cap means the list may be truncated).
  Index radius(const Vector3<Scalar>& query, Scalar radius, Index cap, Neighbor<Scalar>* out,
               bool sorted = true) const;

  /// All points strictly within `radius` of `query` into `out` (cleared first; it keeps its
  /// capacity, so repeated calls stop allocating once it is large enough). Unsorted.
  void radius_unbounded(const Vector3<Scalar>& query, Scalar radius,
                        std::vector<Neighbor<Scalar>>& out) const;

  /// k nearest neighbours of every query point (query i's list is out[i]).
  [[nodiscard]] Status knn_all(PointSpan<Scalar> queries, Index k, Neighborhoods<Scalar>& out) const;

  /// Radius neighbours of every query point, at most `cap` each (see radius()).
  [[nodiscard]] Status radius_all(PointSpan<Scalar> queries, Scalar radius, Index cap,
                                  Neighborhoods<Scalar>& out, bool sorted = true) const;

 private:
  void clear() noexcept;  // no points, no backend's index (the buffers keep their memory)
  // Offers the points to a nanoflann-style result set, on whichever tree was built.
  template <class ResultSet>
  void search(ResultSet& rs, const Scalar* query) const;

  std::vector<Scalar> points_;    // compact xyz of the finite points
  std::vector<Index> original_;   // compact index -> index in the source span
#if !SURFGRASP_FIRMWARE
  std::unique_ptr<detail::NanoflannIndex<Scalar>> index_;
#endif
  detail::NativeKdIndex<Scalar> native_;
  detail::CellIndex<Scalar> cells_;
  NeighborBackend backend_ = kDefaultNeighborBackend;
  Index source_size_ = 0;
  friend struct detail::NanoflannIndex<Scalar>;
};

using NeighborIndexf = NeighborIndex<float>;
using NeighborIndexd = NeighborIndex<double>;

}  // namespace surfgrasp

#include "surfgrasp/core/impl/neighbor_index_impl.hpp"
#include "surfgrasp/core/impl/cell_block.hpp"

namespace surfgrasp {

/// A neighbour source that searches on demand: every point's neighbours within `radius` (at most
/// `cap`, sorted nearest first). Per-point estimators accept it in place of a Neighborhoods, so
/// that nothing but one list of `cap` entries is held at a time (PCL's way, bounded memory).
template <class Scalar>
struct RadiusSearch {
  const NeighborIndex<Scalar>& tree;
  Scalar radius;       ///< search radius (m), > 0
  Index cap = 4096;    ///< per-query cap (a list that reaches it may miss points)
  bool sorted = false; ///< sort each list; unsorted lists still start with the nearest entry
  /// Memory for the one list, kept between calls (a frame loop's): nullptr, one is allocated per
  /// batch call. The calls that share one scratch list must not run at the same time (a parallel
  /// Execution is fine: its other threads use lists of their own).
  std::vector<Neighbor<Scalar>>* scratch = nullptr;
  /// What is searched (the radius cursor's common interface with GridRadiusSearch).
  const NeighborIndex<Scalar>& index() const { return tree; }
};

/// A neighbour source that searches on demand: every point's `k` nearest neighbours.
template <class Scalar>
struct KnnSearch {
  const NeighborIndex<Scalar>& tree;
  Index k;  ///< neighbours per point (the point itself included), > 0
  std::vector<Neighbor<Scalar>>* scratch = nullptr;  ///< as RadiusSearch::scratch
};

namespace detail {

// One interface over the three neighbour sources for the per-point drivers: `get(i, q)` returns
// point i's list. The on-demand cursors hold one list: the source's scratch, or their own,
// allocated when the cursor is made (once per batch call), never per point. Over the cell grid
// the cursors also keep a CellBlock, whose copies grow within a call up to its largest block.
template <class Source>
class NeighborCursor;

template <class Scalar>
class NeighborCursor<Neighborhoods<Scalar>> {
 public:
  explicit NeighborCursor(const Neighborhoods<Scalar>& nb, bool = true) : nb_(nb) {}
  bool valid_for(Index n) const { return nb_.size() == n; }
  // Visiting order: every point, in index order.
  Index order_size(Index n) const { return n; }
  Index order_at(Index k) const { return k; }
  Span<const Neighbor<Scalar>> get(Index i, const Vector3<Scalar>&) { return nb_[i]; }
  Index max_count() const {
    Index m = 0;
    for (Index i = 0; i < nb_.size(); ++i) m = std::max(m, nb_.count(i));
    return m;
  }

 private:
  const Neighborhoods<Scalar>& nb_;
};

// The on-demand radius sources (RadiusSearch over a kd-tree, GridRadiusSearch over an image
// grid): their index() has radius(q, r, cap, out, sorted), source_size(), size() and
// storage_order().
template <class Source, class Scalar>
class RadiusCursor {
 public:
  // use_scratch false: a list of its own (a second thread's cursor over the same source).
  explicit RadiusCursor(const Source& s, bool use_scratch = true)
      : s_(s), buf_(s.scratch && use_scratch ? *s.scratch : own_) {
    buf_.resize(static_cast<std::size_t>(std::max<Index>(s.cap, 0)));
  }
  RadiusCursor(const RadiusCursor&) = delete;  // buf_ may refer to own_
  RadiusCursor& operator=(const RadiusCursor&) = delete;
  bool valid_for(Index n) const { return s_.index().source_size() == n && s_.cap > 0 && s_.radius > 0; }
  // Visiting order: the finite points in the index's storage order (the others are left to the
  // caller's initial "invalid" fill).
  Index order_size(Index) const { return s_.index().size(); }
  Index order_at(Index k) const { return s_.index().storage_order()[static_cast<std::size_t>(k)]; }
  Span<const Neighbor<Scalar>> get(Index, const Vector3<Scalar>& q) {
    const Index n = s_.index().radius(q, s_.radius, s_.cap, buf_.data(), s_.sorted);
    return Span<const Neighbor<Scalar>>(buf_.data(), static_cast<std::size_t>(n));
  }
  Index max_count() const { return s_.cap; }
  const Source& source() const { return s_; }

 protected:
  Neighbor<Scalar>* list() { return buf_.data(); }

 private:
  Source s_;
  std::vector<Neighbor<Scalar>> own_;
  std::vector<Neighbor<Scalar>>& buf_;
};

// Over the cell grid, a radius of at most kMaxBlockReach cell edges is answered from the block
// of cells around the query's (CellBlock: the same lists), copied once per cell; the k nearest
// from the 3 x 3 x 3 cells around, when the k-th is within (almost) an edge.
inline constexpr double kMaxBlockReach = 6.0;

template <class Scalar>
class NeighborCursor<RadiusSearch<Scalar>> : public RadiusCursor<RadiusSearch<Scalar>, Scalar> {
  using Base = RadiusCursor<RadiusSearch<Scalar>, Scalar>;

 public:
  explicit NeighborCursor(const RadiusSearch<Scalar>& s, bool use_scratch = true) : Base(s, use_scratch) {
    const CellIndex<Scalar>* cells = s.tree.cell_index();
    if (cells && s.radius > Scalar(0) && s.cap > 0 &&
        static_cast<double>(s.radius) <= kMaxBlockReach * static_cast<double>(cells->cell_edge())) {
      cells_ = cells;
      reach_ = static_cast<double>(s.radius) * (1.0 + 1e-5);  // r^2 in Scalar stays within it
    }
  }
  Span<const Neighbor<Scalar>> get(Index i, const Vector3<Scalar>& q) {
    if (cells_) {
      const RadiusSearch<Scalar>& s = this->source();
      block_.load(*cells_, s.tree.compact_points(), s.tree.storage_order().data(), q.data(), reach_);
      const Index n = block_.radius(q.data(), s.radius, s.cap, this->list(), s.sorted);
      if (n >= 0) return Span<const Neighbor<Scalar>>(this->list(), static_cast<std::size_t>(n));
    }
    return Base::get(i, q);
  }

 private:
  const CellIndex<Scalar>* cells_ = nullptr;
  double reach_ = 0.0;
  CellBlock<Scalar> block_;
};

template <class Scalar>
class NeighborCursor<KnnSearch<Scalar>> {
 public:
  explicit NeighborCursor(const KnnSearch<Scalar>& s, bool use_scratch = true)
      : s_(s), buf_(s.scratch && use_scratch ? *s.scratch : own_), cells_(s.tree.cell_index()) {
    buf_.resize(static_cast<std::size_t>(std::max<Index>(s.k, 0)));
  }
  NeighborCursor(const NeighborCursor&) = delete;  // buf_ may refer to own_
  NeighborCursor& operator=(const NeighborCursor&) = delete;
  bool valid_for(Index n) const { return s_.tree.source_size() == n && s_.k > 0; }
  Index order_size(Index) const { return s_.tree.size(); }
  Index order_at(Index k) const { return s_.tree.storage_order()[static_cast<std::size_t>(k)]; }
  // A search bounded by b that finds k points has found the exact k nearest (every other point
  // is at b or beyond). Consecutive queries in storage order are close and see about the same
  // density, so the first bound is the previous k-th distance and a quarter. If it admits fewer
  // than k points, the next is the triangle inequality's (previous k-th distance + step), which
  // holds the k nearest but for rounding; then none: the result is always the exact k nearest.
  Span<const Neighbor<Scalar>> get(Index, const Vector3<Scalar>& q) {
    const Index want = std::min(s_.k, s_.tree.size());
    Index n = 0;
    if (cells_) {  // the block of cells around the query's: exact when it holds the k nearest
      block_.load(*cells_, s_.tree.compact_points(), s_.tree.storage_order().data(), q.data(),
                  0.999 * static_cast<double>(cells_->cell_edge()));  // the 3 x 3 x 3 cells
      n = block_.knn(q.data(), s_.k, have_prev_ ? prev_kth_sq_ * Scalar(1.5625) : Scalar(0), buf_.data());
    }
    if (n < want && have_prev_) {
      const Scalar guess = prev_kth_sq_ * Scalar(1.5625);
      n = s_.tree.knn(q, s_.k, buf_.data(), guess);
      const Scalar reach = std::sqrt(prev_kth_sq_) + (q - prev_q_).norm();
      const Scalar wide = reach * reach * Scalar(1.0001);
      if (n < want && wide > guess) n = s_.tree.knn(q, s_.k, buf_.data(), wide);
    }
    if (n < want) n = s_.tree.knn(q, s_.k, buf_.data());
    have_prev_ = n == s_.k && std::isfinite(buf_[static_cast<std::size_t>(n - 1)].sq_dist);
    if (have_prev_) {
      prev_kth_sq_ = buf_[static_cast<std::size_t>(n - 1)].sq_dist;
      prev_q_ = q;
    }
    return Span<const Neighbor<Scalar>>(buf_.data(), static_cast<std::size_t>(n));
  }
  Index max_count() const { return s_.k; }

 private:
  KnnSearch<Scalar> s_;
  std::vector<Neighbor<Scalar>> own_;
  std::vector<Neighbor<Scalar>>& buf_;
  bool have_prev_ = false;
  Scalar prev_kth_sq_ = 0;
  Vector3<Scalar> prev_q_ = Vector3<Scalar>::Zero();
  const CellIndex<Scalar>* cells_;
  CellBlock<Scalar> block_;
};

template <class T>
struct is_neighbor_source : std::false_type {};
template <class S>
struct is_neighbor_source<Neighborhoods<S>> : std::true_type {};
template <class S>
struct is_neighbor_source<RadiusSearch<S>> : std::true_type {};
template <class S>
struct is_neighbor_source<KnnSearch<S>> : std::true_type {};

}  // namespace detail

/// Every point's neighbours, one list at a time: `visit(i, list)` for each finite point i of
/// `points`, the span the source's tree was built from, in the tree's storage order (the order
/// the per-point estimators use). The lists are what the source's single queries return (k
/// nearest, or radius with its cap and sort), from the same one buffer, valid until the next
/// call. Over the cell grid (NeighborBackend::cells) consecutive points share their block of cells.
/// Allocates only the cursor's buffers: the one list (none with `scratch`) and, over the cell
/// grid, the block's copies, which grow within the call up to the largest block (amortised, not
/// per point).
/// @return ok; invalid_argument when the source does not fit `points` (another size, k or cap
/// not positive, radius not positive).
template <class Source, class Scalar, class Visit>
Status for_each_neighborhood(PointSpan<Scalar> points, const Source& source, Visit&& visit) {
  static_assert(std::is_same_v<Source, KnnSearch<Scalar>> || std::is_same_v<Source, RadiusSearch<Scalar>>,
                "for_each_neighborhood: a KnnSearch or RadiusSearch over the same scalar");
  detail::NeighborCursor<Source> cursor(source);
  const Index n = static_cast<Index>(points.cols());
  if (!cursor.valid_for(n)) return Status::invalid_argument;
  const Index visits = cursor.order_size(n);
  for (Index k = 0; k < visits; ++k) {
    const Index i = cursor.order_at(k);
    visit(i, cursor.get(i, points.col(i)));
  }
  return Status::ok;
}

}  // namespace surfgrasp

// Compiled in the library for float and double (src/instantiate.cpp, the same list): a user of
// surfgrasp::surfgrasp (which defines SURFGRASP_EXTERN_TEMPLATES) links these rather than compiles
// them again; a user of the header-only surfgrasp::headers compiles them.
#if defined(SURFGRASP_EXTERN_TEMPLATES) && SURFGRASP_EXTERN_TEMPLATES
namespace surfgrasp {
#define SURFGRASP_EXTERN_NEIGHBOR_INDEX(S) extern template class NeighborIndex<S>;
SURFGRASP_EXTERN_NEIGHBOR_INDEX(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_EXTERN_NEIGHBOR_INDEX(double)
#endif
#undef SURFGRASP_EXTERN_NEIGHBOR_INDEX
}  // namespace surfgrasp
#endif
