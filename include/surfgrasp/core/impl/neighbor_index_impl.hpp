// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// Template bodies of core/neighbor_index.hpp. Either tree (nanoflann, or the native one of
// native_kdtree.hpp) feeds one result set that serves both k-nearest and capped radius search
// without allocating. For nanoflann this file adds a dataset adaptor over the compact copy and a
// version shim (1.4.x SearchParams vs >= 1.5 SearchParameters); the firmware profile leaves
// nanoflann out.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>

#if !SURFGRASP_FIRMWARE
#include <nanoflann.hpp>
#endif

namespace surfgrasp {
namespace detail {

#if !SURFGRASP_FIRMWARE

// Points to the compact copy's heap buffer (not to the vector object), so that moving a NeighborIndex,
// which moves the vector and keeps its buffer, leaves the index valid.
template <class Scalar>
struct CompactCloudAdaptor {
  const Scalar* xyz;
  std::size_t count;
  std::size_t kdtree_get_point_count() const { return count; }
  Scalar kdtree_get_pt(std::uint32_t i, std::size_t dim) const { return xyz[3 * i + dim]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};

#if NANOFLANN_VERSION >= 0x150
using NanoflannSearchParams = nanoflann::SearchParameters;
inline NanoflannSearchParams make_search_params() { return NanoflannSearchParams(0.0f, false); }
#else
using NanoflannSearchParams = nanoflann::SearchParams;
inline NanoflannSearchParams make_search_params() { return NanoflannSearchParams(32, 0.0f, false); }
#endif
#endif  // !SURFGRASP_FIRMWARE

template <class Scalar>
inline bool neighbor_less(const Neighbor<Scalar>& a, const Neighbor<Scalar>& b) {
  return a.sq_dist < b.sq_dist || (a.sq_dist == b.sq_dist && a.index < b.index);
}

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
// The same order for float in one compare: a Neighbor<float> read as a little-endian uint64 is
// (distance bits << 32 | index), and the bits of non-negative floats (+0 to +inf: squared
// distances) rise with their value. Sorting and selection then run without branches on ties.
static_assert(sizeof(Neighbor<float>) == 8 && offsetof(Neighbor<float>, sq_dist) == 4,
              "Neighbor<float> is {int32 index, float sq_dist}");
template <>
inline bool neighbor_less<float>(const Neighbor<float>& a, const Neighbor<float>& b) {
  std::uint64_t ka, kb;
  std::memcpy(&ka, &a, sizeof ka);
  std::memcpy(&kb, &b, sizeof kb);
  return ka < kb;
}
#endif

// A comparator object (a function pointer would not be inlined by std::sort and the heap).
struct NeighborLess {
  template <class Scalar>
  bool operator()(const Neighbor<Scalar>& a, const Neighbor<Scalar>& b) const {
    return neighbor_less(a, b);
  }
};

// Unsorted lists still start with their nearest entry (ties: smallest index): the reference of
// PCL's RSD, and the query itself when it is in the cloud. One linear pass.
template <class Scalar>
inline void nearest_first(Neighbor<Scalar>* out, Index n) {
  Index best = 0;
  for (Index i = 1; i < n; ++i)
    if (neighbor_less(out[i], out[best])) best = i;
  if (best != 0) std::swap(out[0], out[best]);
}

// A radius list as the searches return it: sorted nearest first, or unsorted with the nearest
// entry first. Returns n.
template <class Scalar>
inline Index finish_radius_list(Neighbor<Scalar>* out, Index n, bool sorted) {
  if (sorted) {
    std::sort(out, out + n, NeighborLess{});
  } else {
    nearest_first(out, n);
  }
  return n;
}

// Keeps the `cap` nearest points with d^2 < bound. While it is not full it accepts everything
// under the bound; once full it is a max-heap on (distance, index) (worst on top), so each later
// point costs O(log cap) and the search prunes with the current worst distance. The trees hand
// it compact indices; it stores source indices (`original`), so that ties between equally
// distant points resolve by the caller's index whatever the tree's storage order.
template <class Scalar>
class CappedResultSet {
 public:
  using DistanceType = Scalar;
  CappedResultSet(Neighbor<Scalar>* out, std::uint32_t cap, Scalar bound, const Index* original)
      : out_(out), original_(original), cap_(cap), bound_(bound) {}

  std::size_t size() const { return count_; }
  bool full() const { return count_ == cap_; }
  // Forget every point (the cell grid's unbounded search widens its reach and starts again).
  void clear() {
    count_ = 0;
    worst_ = bound_;
    descending_ = false;
  }
  // Offers m points at once, each with d^2 < worstDist() (compact indices in `batch`, which this
  // may reorder and overwrite): the same set as m addPoint calls. Into an empty set that they
  // overfill, one selection (nth_element) keeps the `cap` best instead of a heap update per point.
  void add_batch(Neighbor<Scalar>* batch, std::uint32_t m) {
    if (count_ + m < cap_) {  // still not full after them: no heap yet
      for (std::uint32_t j = 0; j < m; ++j)
        out_[count_ + j] = Neighbor<Scalar>{original_[batch[j].index], batch[j].sq_dist};
      count_ += m;
      return;
    }
    if (count_ == 0 && m > cap_) {
      for (std::uint32_t j = 0; j < m; ++j) batch[j].index = original_[batch[j].index];
      std::nth_element(batch, batch + (cap_ - 1), batch + m, NeighborLess{});
      // Worst first: an array sorted from the worst down is a max-heap too, and sorted() reverses it.
      std::sort(batch, batch + cap_, [](const Neighbor<Scalar>& a, const Neighbor<Scalar>& b) {
        return neighbor_less(b, a);
      });
      std::copy(batch, batch + cap_, out_);
      count_ = cap_;
      descending_ = true;
      worst_ = above(out_[0].sq_dist);
      return;
    }
    for (std::uint32_t j = 0; j < m; ++j)
      if (batch[j].sq_dist < worst_) addPoint(batch[j].sq_dist, static_cast<std::uint32_t>(batch[j].index));
  }
  // The trees offer a point only when d^2 < worstDist() (nanoflann's leaf test). Once full, a
  // point at exactly the worst distance can still win its tie by index, so the bound is the next
  // value above the worst distance; before, it is the strict radius bound itself.
  Scalar worstDist() const { return worst_; }  // NOLINT

  bool addPoint(Scalar dist, std::uint32_t index) {  // NOLINT(readability-identifier-naming)
    if (count_ < cap_) {
      if (!(dist < bound_)) return true;
      out_[count_++] = Neighbor<Scalar>{original_[index], dist};
      if (count_ == cap_) {
        std::make_heap(out_, out_ + cap_, NeighborLess{});
        worst_ = above(out_[0].sq_dist);
      }
      return true;
    }
    const Neighbor<Scalar> cand{original_[index], dist};
    if (neighbor_less(cand, out_[0])) {
      descending_ = false;
      std::pop_heap(out_, out_ + cap_, NeighborLess{});
      out_[cap_ - 1] = cand;
      std::push_heap(out_, out_ + cap_, NeighborLess{});
      worst_ = above(out_[0].sq_dist);
    }
    return true;
  }

 // The points found, nearest first (ties by index); returns their count.
  std::size_t sort() {
    if (descending_)
      std::reverse(out_, out_ + count_);
    else
      std::sort(out_, out_ + count_, NeighborLess{});
    descending_ = false;
    return count_;
  }

 private:
  static Scalar above(Scalar d) { return std::nextafter(d, std::numeric_limits<Scalar>::infinity()); }

  Neighbor<Scalar>* out_;
  const Index* original_;
  std::uint32_t cap_;
  std::uint32_t count_ = 0;
  Scalar bound_;
  Scalar worst_ = bound_;
  bool descending_ = false;  // out_ is sorted from the worst down (after one add_batch)
};

// Appends every point with d^2 < bound to a vector (source indices).
template <class Scalar>
class UnboundedResultSet {
 public:
  using DistanceType = Scalar;
  UnboundedResultSet(std::vector<Neighbor<Scalar>>& out, Scalar bound, const Index* original)
      : out_(out), original_(original), bound_(bound) {}
  std::size_t size() const { return out_.size(); }
  bool full() const { return true; }
  void clear() { out_.clear(); }
  void add_batch(const Neighbor<Scalar>* batch, std::uint32_t m) {
    for (std::uint32_t j = 0; j < m; ++j)
      if (batch[j].sq_dist < bound_) out_.push_back(Neighbor<Scalar>{original_[batch[j].index], batch[j].sq_dist});
  }
  Scalar worstDist() const { return bound_; }  // NOLINT
  bool addPoint(Scalar dist, std::uint32_t index) {  // NOLINT
    if (dist < bound_) out_.push_back(Neighbor<Scalar>{original_[index], dist});
    return true;
  }

 private:
  std::vector<Neighbor<Scalar>>& out_;
  const Index* original_;
  Scalar bound_;
};

#if !SURFGRASP_FIRMWARE
template <class Scalar>
struct NanoflannIndex {
  using Adaptor = CompactCloudAdaptor<Scalar>;
  using Metric = nanoflann::L2_Simple_Adaptor<Scalar, Adaptor, Scalar, std::uint32_t>;
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<Metric, Adaptor, 3, std::uint32_t>;

  Adaptor adaptor;
  Tree tree;
  NanoflannIndex(const std::vector<Scalar>& xyz, std::size_t leaf)
      : adaptor{xyz.data(), xyz.size() / 3},
        tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(leaf)) {}

  template <class ResultSet>
  void search(ResultSet& rs, const Scalar* q) const {
    tree.findNeighbors(rs, q, make_search_params());
  }
};
#endif  // !SURFGRASP_FIRMWARE

// Spreads the low 10 bits of v so that two zero bits separate each (for a 30-bit Morton code).
inline std::uint32_t spread_bits_10(std::uint32_t v) {
  v &= 0x3FFu;
  v = (v | (v << 16)) & 0x030000FFu;
  v = (v | (v << 8)) & 0x0300F00Fu;
  v = (v | (v << 4)) & 0x030C30C3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

// Reorders the compact copy along a Morton (Z-order) curve over its bounding box, 1024 cells per
// axis: points close in space become close in memory, so the leaf scans and the per-point
// drivers (which visit points in this order) stay in cache. Two 16-bit LSD radix passes: O(N).
template <class Scalar>
void morton_reorder(std::vector<Scalar>& xyz, std::vector<Index>& original) {
  const std::size_t n = original.size();
  if (n < 2) return;
  Scalar lo[3], hi[3];
  for (int k = 0; k < 3; ++k) lo[k] = hi[k] = xyz[static_cast<std::size_t>(k)];
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      const Scalar v = xyz[3 * i + static_cast<std::size_t>(k)];
      lo[k] = std::min(lo[k], v);
      hi[k] = std::max(hi[k], v);
    }
  double scale[3];
  for (int k = 0; k < 3; ++k) {
    const double ext = static_cast<double>(hi[k]) - static_cast<double>(lo[k]);
    scale[k] = ext > 0.0 ? 1023.0 / ext : 0.0;
  }
  std::vector<std::uint32_t> key(n), key_tmp(n);
  std::vector<std::uint32_t> idx(n), idx_tmp(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t c[3];
    for (int k = 0; k < 3; ++k)
      c[k] = static_cast<std::uint32_t>(
          (static_cast<double>(xyz[3 * i + static_cast<std::size_t>(k)]) - static_cast<double>(lo[k])) * scale[k]);
    key[i] = spread_bits_10(c[0]) | (spread_bits_10(c[1]) << 1) | (spread_bits_10(c[2]) << 2);
    idx[i] = static_cast<std::uint32_t>(i);
  }
  for (int shift : {0, 16}) {  // stable counting sort on each 16-bit digit
    std::vector<std::uint32_t> count(65537, 0);
    for (std::size_t i = 0; i < n; ++i) ++count[((key[i] >> shift) & 0xFFFFu) + 1];
    for (std::size_t d = 1; d < count.size(); ++d) count[d] += count[d - 1];
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t pos = count[(key[i] >> shift) & 0xFFFFu]++;
      key_tmp[pos] = key[i];
      idx_tmp[pos] = idx[i];
    }
    key.swap(key_tmp);
    idx.swap(idx_tmp);
  }
  std::vector<Scalar> xyz_sorted(xyz.size());
  std::vector<Index> original_sorted(n);
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t i = idx[j];
    for (int k = 0; k < 3; ++k) xyz_sorted[3 * j + static_cast<std::size_t>(k)] = xyz[3 * i + static_cast<std::size_t>(k)];
    original_sorted[j] = original[i];
  }
  xyz.swap(xyz_sorted);
  original.swap(original_sorted);
}

}  // namespace detail

template <class Scalar>
NeighborIndex<Scalar>::NeighborIndex() = default;
template <class Scalar>
NeighborIndex<Scalar>::~NeighborIndex() = default;
template <class Scalar>
NeighborIndex<Scalar>::NeighborIndex(NeighborIndex&&) noexcept = default;
template <class Scalar>
NeighborIndex<Scalar>& NeighborIndex<Scalar>::operator=(NeighborIndex&&) noexcept = default;

template <class Scalar>
template <class ResultSet>
void NeighborIndex<Scalar>::search(ResultSet& rs, const Scalar* query) const {
#if !SURFGRASP_FIRMWARE
  if (index_) {
    index_->search(rs, query);
    return;
  }
#endif
  if (backend_ == NeighborBackend::cells) {
    cells_.search(rs, points_.data(), query);
    return;
  }
  native_.search(rs, points_.data(), query);
}

template <class Scalar>
void NeighborIndex<Scalar>::clear() noexcept {
#if !SURFGRASP_FIRMWARE
  index_.reset();
#endif
  native_.clear();
  cells_.clear();
  points_.clear();
  original_.clear();
}

template <class Scalar>
Status NeighborIndex<Scalar>::build(PointSpan<Scalar> points, const NeighborIndexParams& params) {
  detail::check_scalar<Scalar>();
  clear();
  source_size_ = static_cast<Index>(points.cols());
  if (params.leaf_size < 1) return Status::invalid_argument;
  const bool cells = params.backend == NeighborBackend::cells;
  // 0 (automatic) or within [1 um, 1 km]: an edge the Scalar holds, far from its limits.
  if (cells && !(params.cell_size == 0.0 || (params.cell_size >= 1e-6 && params.cell_size <= 1e3)))
    return Status::invalid_argument;
#if SURFGRASP_FIRMWARE
  if (params.backend != NeighborBackend::native && !cells) return Status::invalid_argument;
#else
  if (params.backend != NeighborBackend::native && params.backend != NeighborBackend::nanoflann && !cells)
    return Status::invalid_argument;
#endif
#if defined(__cpp_exceptions) || defined(__EXCEPTIONS)
  try {
#endif
    // The finite points, compact, with their indices in the source.
    points_.reserve(3 * static_cast<std::size_t>(points.cols()));
    original_.reserve(static_cast<std::size_t>(points.cols()));
    for (Index i = 0; i < source_size_; ++i) {
      const auto p = points.col(i);
      if (!is_valid_point(p)) continue;
      points_.push_back(p(0));
      points_.push_back(p(1));
      points_.push_back(p(2));
      original_.push_back(i);
    }
    if (original_.empty()) return Status::empty_input;
    backend_ = params.backend;
    if (cells) {
      if (!cells_.build(points_, original_, static_cast<Scalar>(params.cell_size))) {
        clear();
        return Status::invalid_argument;  // a box wider than double can measure
      }
    } else if (params.backend == NeighborBackend::native) {
      native_.build(points_, original_, params.leaf_size);
    } else {
#if !SURFGRASP_FIRMWARE
      if (params.spatial_order) detail::morton_reorder(points_, original_);
      index_ = std::make_unique<detail::NanoflannIndex<Scalar>>(
          points_, static_cast<std::size_t>(params.leaf_size));
#endif
    }
#if defined(__cpp_exceptions) || defined(__EXCEPTIONS)
  } catch (const std::bad_alloc&) {
    clear();
    return Status::capacity_exceeded;
  }
#endif
  return Status::ok;
}

template <class Scalar>
Index NeighborIndex<Scalar>::knn(const Vector3<Scalar>& query, Index k, Neighbor<Scalar>* out,
                          Scalar bound_sq) const {
  // A bound of 0 or less (or NaN) admits no point (d^2 < bound).
  if (original_.empty() || k <= 0 || !is_finite_point(query) || !(bound_sq > Scalar(0))) return 0;
  detail::CappedResultSet<Scalar> rs(out, static_cast<std::uint32_t>(k), bound_sq, original_.data());
  search(rs, query.data());
  return static_cast<Index>(rs.sort());
}

template <class Scalar>
Index NeighborIndex<Scalar>::radius(const Vector3<Scalar>& query, Scalar radius, Index cap,
                             Neighbor<Scalar>* out, bool sorted) const {
  if (original_.empty() || cap <= 0 || !(radius > Scalar(0)) || !is_finite_point(query)) return 0;
  detail::CappedResultSet<Scalar> rs(out, static_cast<std::uint32_t>(cap), radius * radius, original_.data());
  search(rs, query.data());
  return detail::finish_radius_list(out, static_cast<Index>(rs.size()), sorted);
}

template <class Scalar>
void NeighborIndex<Scalar>::radius_unbounded(const Vector3<Scalar>& query, Scalar radius,
                                      std::vector<Neighbor<Scalar>>& out) const {
  out.clear();
  if (original_.empty() || !(radius > Scalar(0)) || !is_finite_point(query)) return;
  detail::UnboundedResultSet<Scalar> rs(out, radius * radius, original_.data());
  search(rs, query.data());
}

template <class Scalar>
Status NeighborIndex<Scalar>::knn_all(PointSpan<Scalar> queries, Index k, Neighborhoods<Scalar>& out) const {
  if (k <= 0) return Status::invalid_argument;
  const Index nq = static_cast<Index>(queries.cols());
  if (Status s = out.begin_fill(nq, k); s != Status::ok) return s;
  std::vector<Neighbor<Scalar>> scratch(static_cast<std::size_t>(k));
  for (Index q = 0; q < nq; ++q) {
    const Index n = knn(queries.col(q), k, scratch.data());
    if (Status s = out.append(scratch.data(), n); s != Status::ok) return s;
  }
  return Status::ok;
}

template <class Scalar>
Status NeighborIndex<Scalar>::radius_all(PointSpan<Scalar> queries, Scalar r, Index cap,
                                  Neighborhoods<Scalar>& out, bool sorted) const {
  if (cap <= 0 || !(r > Scalar(0))) return Status::invalid_argument;
  const Index nq = static_cast<Index>(queries.cols());
  if (Status s = out.begin_fill(nq, cap); s != Status::ok) return s;
  std::vector<Neighbor<Scalar>> scratch(static_cast<std::size_t>(cap));
  for (Index q = 0; q < nq; ++q) {
    const Index n = radius(queries.col(q), r, cap, scratch.data(), sorted);
    if (Status s = out.append(scratch.data(), n); s != Status::ok) return s;
  }
  return Status::ok;
}

}  // namespace surfgrasp
