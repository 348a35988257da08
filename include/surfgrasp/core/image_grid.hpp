// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Radius neighbours over the image grid of an organized frame, with the same answer as a
/// kd-tree over the same points.
///
/// A depth sensor's frame is a pinhole grid: pixel (u, v) holds a point p with
/// u ~ fx p.x / p.z + cx and v ~ fy p.y / p.z + cy. fit_grid_projection() finds fx, fy, cx, cy by
/// least squares and measures the slack, the largest distance (px) of a point's projection from
/// its pixel. A point within r of a query q (q.z > r) then lies in an ellipse of the image around
/// q's projection: for d = p - q and t = (q.x, q.y) / q.z,
///   |(p.x/p.z - t.x, p.y/p.z - t.y)| = |(d.x - t.x d.z, d.y - t.y d.z)| / p.z
///                                   <= r sqrt(1 + |t|^2) / (q.z - r),
/// and the pixels add the slack. GridIndex scans only that ellipse, so it finds every point a
/// kd-tree finds (and, through the same capped result set, the same `cap` nearest); a query
/// with q.z <= r scans the whole subset. docs/features.md compares the two.

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#include "surfgrasp/core/kdtree.hpp"

// x86-64 scans cells with SSE2 masks and, where the CPU has it, AVX (GridIndex::moments).
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SURFGRASP_GRID_X86 1
#include <immintrin.h>
#else
#define SURFGRASP_GRID_X86 0
#endif

namespace surfgrasp {

/// How the points of an organized frame sit on its pixels (camera frame, z forward).
struct GridProjection {
  double fx = 0.0, fy = 0.0;  ///< focal lengths (px)
  double cx = 0.0, cy = 0.0;  ///< principal point (px)
  /// Largest |u - (fx x/z + cx)| or |v - (fy y/z + cy)| over the finite points (px).
  double slack = 0.0;
  Index points = 0;           ///< finite points the fit used
  /// ok; invalid_argument (width x height is not the frame); empty_input (fewer than 3 finite
  /// points); degenerate (a finite point at z <= 0, or no positive focal length fits: the points
  /// are not in the frame of a camera looking along +z).
  Status status = Status::empty_input;
};

/// Least-squares pinhole fit of an organized frame (row-major, `width` points per row) and its
/// slack. Two passes over the frame; allocates nothing.
template <class Scalar>
GridProjection fit_grid_projection(PointSpan<Scalar> frame, Index width, Index height);

/// `intrinsics` (fx, fy, cx, cy of an earlier fit, of the same sensor say) with their slack and
/// point count measured on this frame: one pass, for a fixed camera whose fit carries from frame
/// to frame. Status as fit_grid_projection's; invalid_argument also when `intrinsics` is not an
/// ok projection.
template <class Scalar>
GridProjection measure_grid_projection(PointSpan<Scalar> frame, Index width, Index height,
                                       const GridProjection& intrinsics);

/// The same over the pixels `pixels` of the frame only (the points a GridIndex is to be built on:
/// its windows need the slack of the points they index, no other). A slack at most the whole
/// frame's; `points` counts the finite ones among them (a pixel listed twice, twice).
/// invalid_argument also for a pixel out of the frame (checked before any point is).
template <class Scalar>
GridProjection measure_grid_projection(PointSpan<Scalar> frame, Index width, Index height,
                                       const GridProjection& intrinsics, Span<const Index> pixels);

/// A pinhole fit carried from frame to frame for a fixed sensor.
struct CarriedProjection {
  GridProjection fit{};  ///< the last frame's fit
  bool holds = false;    ///< it was within the slack asked for on its frame: the next frame re-measures it
};

/// The projection of the frame's pixels `pixels`, carried: the carried fit re-measured on those
/// pixels (one pass over them), or the whole frame fitted afresh (two passes over every point)
/// when there is none to carry or it no longer holds within `max_slack` (px). Updates `carried`
/// and returns whether its fit holds.
template <class Scalar>
bool carry_grid_projection(PointSpan<Scalar> frame, Index width, Index height, Span<const Index> pixels,
                           double max_slack, CarriedProjection& carried);

namespace detail {
// floor(x) and ceil(x) clamped to [lo, hi], clamped before the conversion (a far-off window edge
// can exceed Index's range). Without -msse4.1, std::floor and std::ceil are library calls.
inline Index floor_clamped(double x, Index lo, Index hi) {
  if (!(x > double(lo))) return lo;
  if (x >= double(hi)) return hi;
  const Index t = static_cast<Index>(x);  // truncation, toward zero
  return double(t) > x ? t - 1 : t;
}
inline Index ceil_clamped(double x, Index lo, Index hi) {
  if (!(x > double(lo))) return lo;
  if (x >= double(hi)) return hi;
  const Index t = static_cast<Index>(x);
  return double(t) < x ? t + 1 : t;
}
// Four floats or two doubles at a time, through the GCC/Clang vector extensions (SSE2 on x86-64,
// NEON on aarch64): the squared distances of a pack of cells, in the scalar expression's order.
template <class Scalar>
struct Pack {
  static constexpr int size = 16 / static_cast<int>(sizeof(Scalar));
  typedef Scalar type __attribute__((vector_size(16)));
  typedef std::conditional_t<sizeof(Scalar) == 4, std::int32_t, std::int64_t> lane;
  typedef lane mask __attribute__((vector_size(16)));
  static unsigned bits(mask m) {  // bit k: lane k set
#if SURFGRASP_GRID_X86
    if constexpr (sizeof(Scalar) == 4)
      return static_cast<unsigned>(_mm_movemask_ps((__m128)m));
    else
      return static_cast<unsigned>(_mm_movemask_pd((__m128d)m));
#else
    unsigned b = 0;
    for (int k = 0; k < size; ++k) b |= static_cast<unsigned>(m[k] & (lane(1) << k));
    return b;
#endif
  }
  static type load(const Scalar* p) {
    type v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  static type sq_dist(const Scalar* x, const Scalar* y, const Scalar* z, Scalar q0, Scalar q1, Scalar q2) {
    const type dx = q0 - load(x), dy = q1 - load(y), dz = q2 - load(z);
    return dx * dx + dy * dy + dz * dz;
  }
};

// The moments of one row's runs of cells within the radius (GridIndex::moments), from the row's
// prefix sums. A cell outside the subset (NaN) has nothing in the prefix sums, so it may sit inside
// a run: only a point at d^2 >= r^2 ends one.
struct RowRuns {
  typedef double D2 __attribute__((vector_size(16)));  // SSE2 / NEON: the sums in five registers
  const std::array<double, 10>* row = nullptr;         // the row's prefix sums
  Index run = -1;                                      // the open run's first cell, or -1
  D2 sum[5] = {};                                      // count, s, ss, as in GridMoments

  static D2 load(const double* p) {
    D2 v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  void add(Index a, Index b) {  // cells [a, b)
    const double* hi = row[b].data();
    const double* lo = row[a].data();
    sum[0] += load(hi) - load(lo);
    sum[1] += load(hi + 2) - load(lo + 2);
    sum[2] += load(hi + 4) - load(lo + 4);
    sum[3] += load(hi + 6) - load(lo + 6);
    sum[4] += load(hi + 8) - load(lo + 8);
  }
  std::array<double, 10> sums() const {
    std::array<double, 10> out;
    std::memcpy(out.data(), sum, sizeof out);
    return out;
  }
  // Cells [u, u + n), n <= 64, whose bit k in `far` says cell u + k is at d^2 >= r^2 (NaN is
  // not). A run starts or ends where a cell's state differs from the one before it (from the open
  // run's state, for the first): one step per change, in order, so starts and ends alternate. A
  // row has one run or two as a rule, so the steps' branches are predictable, where a test per
  // pack of cells was not.
  void chunk(Index u, int n, std::uint64_t far) {
    const std::uint64_t all = n >= 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << n) - 1;
    const std::uint64_t in = ~far & all;
    const std::uint64_t before = ((in << 1) | (run >= 0 ? 1u : 0u)) & all;
    for (std::uint64_t changes = in ^ before; changes != 0; changes &= changes - 1) {
      const Index k = u + __builtin_ctzll(changes);
      if (run < 0) {
        run = k;
      } else {
        add(run, k);
        run = -1;
      }
    }
  }
};

// Bit k: cell u + k of a row is at d^2 >= r^2 from the query (NaN is not), for n cells, n <= 64 a
// multiple of 4, a pack at a time.
template <class Scalar>
inline std::uint64_t far_bits(const Scalar* xs, const Scalar* ys, const Scalar* zs, Index u, int n, Scalar q0,
                              Scalar q1, Scalar q2, Scalar r2) {
  using P = Pack<Scalar>;
  static_assert(4 % P::size == 0, "n is a multiple of 4: whole packs");
  std::uint64_t far = 0;
  for (int k = 0; k < n; k += P::size) {
    const typename P::mask m = P::sq_dist(xs + u + k, ys + u + k, zs + u + k, q0, q1, q2) >= r2;
    far |= std::uint64_t(P::bits(m)) << k;
  }
  return far;
}

#if SURFGRASP_GRID_X86
// The same eight floats at a time (AVX). When n is not a multiple of 8, the last eight reach four
// cells past the n (into the next row, or the grid's four cells of padding): their bits are set
// but stand for no cell of the row, and the caller masks them off. The squared distances are the
// scalar expression's (AVX has no fused multiply-add to contract them into), so the bits are the
// same.
__attribute__((target("avx"))) inline std::uint64_t far_bits_avx(const float* xs, const float* ys, const float* zs,
                                                                 Index u, int n, float q0, float q1, float q2,
                                                                 float r2) {
  typedef float V __attribute__((vector_size(32)));
  std::uint64_t far = 0;
  for (int k = 0; k < n; k += 8) {
    V x, y, z;
    std::memcpy(&x, xs + u + k, sizeof x);
    std::memcpy(&y, ys + u + k, sizeof y);
    std::memcpy(&z, zs + u + k, sizeof z);
    const V dx = q0 - x, dy = q1 - y, dz = q2 - z;
    const V d = dx * dx + dy * dy + dz * dz;
    far |= std::uint64_t(static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(d, _mm256_set1_ps(r2), _CMP_GE_OQ))))
           << k;
  }
  return far;
}
#endif

// Whether GridIndex scans float cells eight at a time: the CPU has AVX, and no test asked for the
// four-lane scan (grid_wide_scans = false: a switch for tests and benchmarks, read by build()).
inline std::atomic<bool> grid_wide_scans{true};
inline bool grid_avx() {
#if SURFGRASP_GRID_X86
  return grid_wide_scans.load(std::memory_order_relaxed) && __builtin_cpu_supports("avx");
#else
  return false;
#endif
}
}  // namespace detail

/// Moments of a neighbourhood about a fixed origin o: n points, s = sum (p - o),
/// ss = sum (p - o)(p - o)^T as xx, xy, xz, yy, yz, zz.
struct GridMoments {
  Index n = 0;
  std::array<double, 3> s{};
  std::array<double, 6> ss{};
  /// The 1/N covariance, C = ss/N - m m^T with m = s/N (n > 0).
  Eigen::Matrix3d covariance() const {
    const double inv = 1.0 / double(n);
    const Eigen::Vector3d m(s[0] * inv, s[1] * inv, s[2] * inv);
    Eigen::Matrix3d c;
    c << ss[0] * inv, ss[1] * inv, ss[2] * inv, ss[1] * inv, ss[3] * inv, ss[4] * inv, ss[2] * inv, ss[4] * inv,
        ss[5] * inv;
    c.noalias() -= m * m.transpose();
    return c;
  }
};

/// An anchor of the strided normals (GridRadiusSearch::stride) as the points it serves share it:
/// its moments and, once the first of them has solved them, the normal (as the eigensolver gives
/// it, before each point turns it towards the viewpoint), the curvature and the status.
struct GridAnchor {
  GridMoments moments{-1};  ///< n = -1: not yet taken
  bool solved = false;
  PointStatus status = PointStatus::ok;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double curvature = 0.0;
};

/// A subset of an organized frame's points (one object cluster, say) on the image grid, for
/// radius searches: the subset's bounding box of pixels, its points copied in raster order with
/// NaN where a pixel is not in the subset. Rebuilt per subset, it keeps its buffers' capacity.
template <class Scalar>
class GridIndex {
 public:
  /// Index the points frame.col(pixels[k]); neighbour indices are then k.
  /// @return ok; invalid_argument (width x height is not the frame, a pixel out of range or
  /// repeated, or a projection that is not ok)
  [[nodiscard]] Status build(PointSpan<Scalar> frame, Index width, Index height, Span<const Index> pixels,
                             const GridProjection& projection);

  /// Number of points indexed (the subset's size, finite or not).
  Index source_size() const { return source_size_; }
  /// Number of finite points indexed.
  Index size() const { return static_cast<Index>(order_.size()); }
  /// The finite points in raster order (a cache-friendly visiting order).
  const std::vector<Index>& storage_order() const { return order_; }

  /// The points within `radius` of `query` (strictly: d^2 < radius^2, as the kd-tree), at most
  /// `cap` (the nearest; ties by index), sorted nearest first or, unsorted, with the nearest
  /// entry first, exactly as KdTree::radius. Returns the count written to `out` (room for cap).
  Index radius(const Vector3<Scalar>& query, Scalar radius, Index cap, Neighbor<Scalar>* out,
               bool sorted = false) const;

  /// The count, sum and sum of outer products of the points within `radius` of `query`
  /// (d^2 < radius^2, no cap), relative to origin(); see GridMoments.
  void moments(const Vector3<Scalar>& query, Scalar radius, GridMoments& out) const;
  /// The point the moments are taken about: the subset's mean.
  const Eigen::Vector3d& origin() const { return origin_; }

  /// The anchor of subset point k at stride s >= 1: the subset point at the pixel nearest k's
  /// among those whose column and row (in the image) are multiples of s, rounding halves up:
  /// (u + s/2) / s * s; that one pixel only. k itself when that pixel is outside the subset or
  /// its point is not finite (then `pixel` gets k's own pixel), and when k is not finite or not
  /// a subset index (then `pixel` gets {-1, -1}). Otherwise `pixel` gets the anchor's image
  /// column and row.
  Index anchor(Index k, Index stride, std::array<Index, 2>& pixel) const {
    const Index c = k >= 0 && k < source_size_ ? cell_of_[static_cast<std::size_t>(k)] : -1;
    if (c < 0) {
      pixel = {-1, -1};
      return k;
    }
    const Index u = u0_ + c % bw_, v = v0_ + c / bw_;
    pixel = {u, v};
    if (stride <= 1) return k;
    const Index au = (u + stride / 2) / stride * stride - u0_, av = (v + stride / 2) / stride * stride - v0_;
    if (au < 0 || av < 0 || au >= bw_ || av >= bh_) return k;  // the pixel is outside the box
    const Index a = local_[static_cast<std::size_t>(av) * static_cast<std::size_t>(bw_) + static_cast<std::size_t>(au)];
    if (a < 0 || cell_of_[static_cast<std::size_t>(a)] < 0) return k;
    pixel = {u0_ + au, v0_ + av};
    return a;
  }
  /// The box's first column and its width, in pixels.
  Index box_u0() const { return u0_; }
  Index box_width() const { return bw_; }

 private:
  struct Window {  // the box's rows, and the ellipse that bounds each row's columns
    bool bounded = false;
    double uq = 0, vq = 0, reach = 0;  // the query's projection (box px) and the ellipse's radius
    double reach2 = 0, inv_fy = 0;
    Index row_lo = 0, row_hi = -1, col_lo = 0, col_hi = -1;
  };
  Window window(const Vector3<Scalar>& query, Scalar radius) const;
  // The sums of the window's runs of cells within the radius (moments()): the row loop, inlined
  // into a plain function and, for float cells on a CPU with AVX, into one compiled for AVX, so
  // that the eight-lane scan inlines too and the sums stay in registers across rows.
  template <bool kWide>
  __attribute__((always_inline)) inline void moment_rows(const Window& w, const Vector3<Scalar>& query, Scalar r2,
                                                         std::array<double, 10>& sum) const;
  void moment_rows_narrow(const Window& w, const Vector3<Scalar>& query, Scalar r2, std::array<double, 10>& sum) const;
#if SURFGRASP_GRID_X86
  __attribute__((target("avx"))) void moment_rows_wide(const Window& w, const Vector3<Scalar>& query, Scalar r2,
                                                       std::array<double, 10>& sum) const;
#endif
  // Row v's columns inside the ellipse, [lo, hi] (empty when lo > hi). Called once per row of
  // every query: defined here, to be inlined.
  void columns(const Window& w, Index v, Index& lo, Index& hi) const {
    if (!w.bounded) {
      lo = w.col_lo, hi = w.col_hi;
      return;
    }
    const double a = (double(v) - w.vq) * w.inv_fy;
    const double t = w.reach2 - a * a;
    const double half = t > 0.0 ? proj_.fx * std::sqrt(t) : 0.0;
    lo = detail::ceil_clamped(w.uq - half, 0, bw_);
    hi = detail::floor_clamped(w.uq + half, -1, bw_ - 1);
  }

#if SURFGRASP_GRID_X86
  // Row ranges holding columns()' for rows v0 .. v0 + n - 1 of a bounded window, eight rows at a
  // time in float (AVX) with a margin for float's rounding: as a rule the same, now and then a
  // column wider at an end.
  // A wider range changes no sum: it holds every cell within the radius, and the cells it adds
  // (NaN, or at least the radius away) either end a run, as before, or sit at its ends where the
  // row's prefix sums do not change across them, so every run adds the same difference.
  __attribute__((target("avx"))) void columns_avx(const Window& w, Index v0, Index n, Index* lo, Index* hi) const;
#endif

  // The box's cells in raster order, one plane per coordinate, NaN outside the subset.
  std::vector<Scalar> x_, y_, z_;
  std::vector<Index> local_;   // box cell -> subset index, -1 outside
  std::vector<Index> order_;   // finite subset points in raster order
  std::vector<Index> cell_of_; // subset index -> box cell, -1 for a point that is not finite
  // Per row, prefix sums of the point count, (p - origin_) and its outer products' six entries
  // (bw_ + 1 per row): a run of cells within the radius costs one subtraction, not one sum per
  // cell.
  std::vector<std::array<double, 10>> prefix_;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  GridProjection proj_{};
  Index u0_ = 0, v0_ = 0, bw_ = 0, bh_ = 0;  // the box: first pixel, width and height
  Index source_size_ = 0;
  bool avx_ = false;  // scan float cells eight at a time (detail::grid_avx(), when built)
};

/// A neighbour source for the per-point estimators (as RadiusSearch, over a GridIndex).
template <class Scalar>
struct GridRadiusSearch {
  const GridIndex<Scalar>& grid;
  Scalar radius;       ///< search radius (m), > 0
  Index cap = 4096;    ///< per-query cap (a list that reaches it may miss points)
  bool sorted = false; ///< sort each list; unsorted lists still start with the nearest entry
  std::vector<Neighbor<Scalar>>* scratch = nullptr;  ///< as RadiusSearch::scratch
  /// Normals only (estimate_normals), an approximation for frame rate: with stride s > 1, the
  /// neighbourhoods are those of the anchors, the subset's points on every s-th pixel of every
  /// s-th row of the image (see GridIndex::anchor). Each point takes its anchor's covariance (so
  /// its anchor's normal and curvature), turned towards the viewpoint from its own position; a
  /// point without an anchor takes its own. About s^2 fewer neighbourhoods, except that one over
  /// `cap` is listed again for every point it serves. 1: every point's own, exact.
  /// docs/features.md measures the difference.
  Index stride = 1;
  /// The anchors of the current image row (their moments and normals), kept by the first thread's
  /// cursor: with it, a serial strided estimate allocates nothing once it has grown (as
  /// `scratch`; the other threads' cursors allocate their own, as they do their lists).
  std::vector<GridAnchor>* moment_scratch = nullptr;
  const GridIndex<Scalar>& index() const { return grid; }  ///< as RadiusSearch::index
};

// ---------------------------------------------------------------------------------------------


template <class Scalar>
GridProjection fit_grid_projection(PointSpan<Scalar> frame, Index width, Index height) {
  GridProjection g;
  if (width < 1 || height < 1 || static_cast<std::int64_t>(width) * height != frame.cols()) {
    g.status = Status::invalid_argument;
    return g;
  }
  // u on t = x/z and v on s = y/z: two independent lines, from sums centred on the first point's
  // values to keep the normal equations well conditioned.
  double t0 = 0, s0 = 0, u0 = 0, v0 = 0;
  double st = 0, stt = 0, su = 0, stu = 0, ss = 0, sss = 0, sv = 0, ssv = 0;
  Index n = 0;
  for (Index i = 0; i < frame.cols(); ++i) {
    const auto p = frame.col(i);
    if (!is_valid_point(p)) continue;
    if (!(p.z() > Scalar(0))) {
      g.status = Status::degenerate;
      return g;
    }
    const double t = double(p.x()) / double(p.z()), s = double(p.y()) / double(p.z());
    const double u = double(i % width), v = double(i / width);  // (a fit afresh: a change of camera)
    if (n == 0) {
      t0 = t, s0 = s, u0 = u, v0 = v;
    }
    const double dt = t - t0, ds = s - s0, du = u - u0, dv = v - v0;
    st += dt, stt += dt * dt, su += du, stu += dt * du;
    ss += ds, sss += ds * ds, sv += dv, ssv += ds * dv;
    ++n;
  }
  g.points = n;
  if (n < 3) {
    g.status = Status::empty_input;
    return g;
  }
  const double nn = double(n);
  const double dtt = nn * stt - st * st, dss = nn * sss - ss * ss;
  if (!(dtt > 0.0) || !(dss > 0.0)) {
    g.status = Status::degenerate;
    return g;
  }
  g.fx = (nn * stu - st * su) / dtt;
  g.fy = (nn * ssv - ss * sv) / dss;
  g.cx = u0 + (su - g.fx * st) / nn - g.fx * t0;
  g.cy = v0 + (sv - g.fy * ss) / nn - g.fy * s0;
  if (!(g.fx > 0.0) || !(g.fy > 0.0) || !std::isfinite(g.fx + g.fy + g.cx + g.cy)) {
    g.status = Status::degenerate;
    return g;
  }
  g.status = Status::ok;
  return measure_grid_projection(frame, width, height, g);
}

namespace detail {
// The slack pass of measure_grid_projection: |u - (fx x / z + cx)| and |v - (fy y / z + cy)| in
// the two lanes of one vector (SSE2, NEON), one division for both, each lane the scalar
// expression; the largest of them (the order of a maximum does not matter).
struct SlackPass {
  typedef double D2 __attribute__((vector_size(16)));
  typedef std::int64_t M2 __attribute__((vector_size(16)));
  D2 focal, centre;
  M2 magnitude = {std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::max()};
  D2 worst = {0.0, 0.0};
  Index n = 0;
  explicit SlackPass(const GridProjection& g) : focal{g.fx, g.fy}, centre{g.cx, g.cy} {}
  // false: a finite point at z <= 0.
  template <class P>
  bool add(const P& p, Index u, Index v) {
    if (!is_valid_point(p)) return true;
    if (!(p.z() > 0)) return false;
    const double z = double(p.z());
    const D2 q = focal * D2{double(p.x()), double(p.y())} / D2{z, z} + centre;
    const D2 off = (D2)((M2)(D2{double(u), double(v)} - q) & magnitude);  // the absolute value
    worst = off > worst ? off : worst;
    ++n;
    return true;
  }
  void finish(GridProjection& g) const {
    g.points = n;
    g.slack = std::max(worst[0], worst[1]);
    g.status = n < 3 ? Status::empty_input : Status::ok;
  }
};
// g = the intrinsics, nothing measured yet; false (g invalid_argument) for a frame that is not
// width x height or intrinsics that are not an ok projection.
template <class Scalar>
bool start_measure(PointSpan<Scalar> frame, Index width, Index height, const GridProjection& intrinsics,
                   GridProjection& g) {
  g = intrinsics;
  g.slack = 0.0;
  g.points = 0;
  const bool ok = width >= 1 && height >= 1 && static_cast<std::int64_t>(width) * height == frame.cols() &&
                  intrinsics.status == Status::ok && intrinsics.fx > 0.0 && intrinsics.fy > 0.0 &&
                  std::isfinite(intrinsics.fx + intrinsics.fy + intrinsics.cx + intrinsics.cy);
  if (!ok) g.status = Status::invalid_argument;
  return ok;
}
}  // namespace detail

template <class Scalar>
GridProjection measure_grid_projection(PointSpan<Scalar> frame, Index width, Index height,
                                       const GridProjection& intrinsics) {
  GridProjection g;
  if (!detail::start_measure(frame, width, height, intrinsics, g)) return g;
  // Row by row, the pixel's column and row counted rather than divided out of the index.
  detail::SlackPass pass(g);
  for (Index v = 0, i = 0; v < height; ++v)
    for (Index u = 0; u < width; ++u, ++i)
      if (!pass.add(frame.col(i), u, v)) {
        g.status = Status::degenerate;
        return g;
      }
  pass.finish(g);
  return g;
}

template <class Scalar>
GridProjection measure_grid_projection(PointSpan<Scalar> frame, Index width, Index height,
                                       const GridProjection& intrinsics, Span<const Index> pixels) {
  GridProjection g;
  if (!detail::start_measure(frame, width, height, intrinsics, g)) return g;
  for (const Index px : pixels)
    if (px < 0 || px >= frame.cols()) {
      g.status = Status::invalid_argument;
      return g;
    }
  detail::SlackPass pass(g);
  for (const Index px : pixels) {
    if (!pass.add(frame.col(px), px % width, px / width)) {
      g.status = Status::degenerate;
      return g;
    }
  }
  pass.finish(g);
  return g;
}

template <class Scalar>
Status GridIndex<Scalar>::build(PointSpan<Scalar> frame, Index width, Index height, Span<const Index> pixels,
                                const GridProjection& projection) {
  source_size_ = 0;
  order_.clear();
  bw_ = bh_ = 0;
  if (width < 1 || height < 1 || static_cast<std::int64_t>(width) * height != frame.cols() ||
      projection.status != Status::ok || !(projection.slack >= 0.0))
    return Status::invalid_argument;
  Index umin = width, umax = -1, vmin = height, vmax = -1;
  for (const Index px : pixels) {
    if (px < 0 || px >= frame.cols()) return Status::invalid_argument;
    const Index u = px % width, v = px / width;
    umin = std::min(umin, u), umax = std::max(umax, u);
    vmin = std::min(vmin, v), vmax = std::max(vmax, v);
  }
  proj_ = projection;
  if (pixels.size() == 0) return Status::ok;
  // The width a multiple of 4 (the columns beyond the subset's are NaN): a row's packs of cells
  // then start at multiples of the pack size and none is short (moments()).
  u0_ = umin, v0_ = vmin, bw_ = (umax - umin + 4) / 4 * 4, bh_ = vmax - vmin + 1;
  const std::size_t cells = static_cast<std::size_t>(bw_) * static_cast<std::size_t>(bh_);
  // Four NaN cells past the last row: the eight-lane scan of a row's last pack reads them.
  x_.assign(cells + 4, constants::nan<Scalar>);
  y_.assign(cells + 4, constants::nan<Scalar>);
  z_.assign(cells + 4, constants::nan<Scalar>);
  local_.assign(cells, Index(-1));
  cell_of_.assign(pixels.size(), Index(-1));
  for (std::size_t k = 0; k < pixels.size(); ++k) {
    const Index px = pixels[k];
    const std::size_t c =
        static_cast<std::size_t>(px / width - v0_) * static_cast<std::size_t>(bw_) + static_cast<std::size_t>(px % width - u0_);
    if (local_[c] >= 0) {
      bw_ = bh_ = 0;
      return Status::invalid_argument;
    }
    local_[c] = static_cast<Index>(k);
    const auto p = frame.col(px);
    if (!is_valid_point(p)) continue;  // stays NaN: never within any radius
    x_[c] = p.x(), y_[c] = p.y(), z_[c] = p.z();
    cell_of_[k] = static_cast<Index>(c);
  }
  origin_.setZero();
  for (std::size_t c = 0; c < cells; ++c)
    if (local_[c] >= 0 && !std::isnan(x_[c])) {
      order_.push_back(local_[c]);
      origin_ += Eigen::Vector3d(double(x_[c]), double(y_[c]), double(z_[c]));
    }
  if (!order_.empty()) origin_ /= double(order_.size());
  const std::size_t stride = static_cast<std::size_t>(bw_) + 1;
  prefix_.resize(stride * static_cast<std::size_t>(bh_));
  for (Index v = 0; v < bh_; ++v) {
    std::array<double, 10> acc{};
    std::array<double, 10>* out = prefix_.data() + static_cast<std::size_t>(v) * stride;
    out[0] = acc;
    for (Index u = 0; u < bw_; ++u) {
      const std::size_t c = static_cast<std::size_t>(v) * static_cast<std::size_t>(bw_) + static_cast<std::size_t>(u);
      if (!std::isnan(x_[c])) {
        const double x = double(x_[c]) - origin_.x(), y = double(y_[c]) - origin_.y(), z = double(z_[c]) - origin_.z();
        acc[0] += 1.0;
        acc[1] += x, acc[2] += y, acc[3] += z;
        acc[4] += x * x, acc[5] += x * y, acc[6] += x * z, acc[7] += y * y, acc[8] += y * z, acc[9] += z * z;
      }
      out[u + 1] = acc;
    }
  }
  source_size_ = static_cast<Index>(pixels.size());
  avx_ = detail::grid_avx();
  return Status::ok;
}

template <class Scalar>
typename GridIndex<Scalar>::Window GridIndex<Scalar>::window(const Vector3<Scalar>& query, Scalar radius) const {
  Window w;
  w.row_hi = bh_ - 1;
  w.col_hi = bw_ - 1;
  const double qz = double(query.z()), r = double(radius) * (1.0 + 1e-4);  // covers d^2's rounding
  w.bounded = qz - r > 0.0;
  if (!w.bounded) return w;  // within the radius of z = 0: the whole box
  const double tx = double(query.x()) / qz, ty = double(query.y()) / qz;
  w.reach = r * std::sqrt(1.0 + tx * tx + ty * ty) / (qz - r) +
            (proj_.slack + 1e-3) * std::sqrt(1.0 / (proj_.fx * proj_.fx) + 1.0 / (proj_.fy * proj_.fy));
  w.reach2 = w.reach * w.reach;
  w.inv_fy = 1.0 / proj_.fy;
  w.uq = proj_.fx * tx + proj_.cx - double(u0_);
  w.vq = proj_.fy * ty + proj_.cy - double(v0_);
  const double dv = proj_.fy * w.reach;
  w.row_lo = detail::ceil_clamped(w.vq - dv, 0, bh_);
  w.row_hi = detail::floor_clamped(w.vq + dv, -1, bh_ - 1);
  return w;
}

template <class Scalar>
Index GridIndex<Scalar>::radius(const Vector3<Scalar>& query, Scalar radius, Index cap, Neighbor<Scalar>* out,
                                bool sorted) const {
  if (order_.empty() || cap <= 0 || !(radius > Scalar(0)) || !is_finite_point(query)) return 0;
  const Window w = window(query, radius);
  detail::CappedResultSet<Scalar> rs(out, static_cast<std::uint32_t>(cap), radius * radius, local_.data());
  Scalar worst = rs.worstDist();
  const Scalar q0 = query.x(), q1 = query.y(), q2 = query.z();
  for (Index v = w.row_lo; v <= w.row_hi; ++v) {
    Index lo, hi;
    columns(w, v, lo, hi);
    const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(bw_);
    for (Index u = lo; u <= hi; ++u) {
      const std::size_t c = row + static_cast<std::size_t>(u);
      // The kd-tree's expression, term for term: the same d^2 decides the same ties.
      const Scalar dx = q0 - x_[c];
      const Scalar dy = q1 - y_[c];
      const Scalar dz = q2 - z_[c];
      const Scalar d = dx * dx + dy * dy + dz * dz;
      if (d < worst) {  // false for NaN: cells outside the subset
        rs.addPoint(d, static_cast<std::uint32_t>(c));
        worst = rs.worstDist();
      }
    }
  }
  return detail::finish_radius_list(out, static_cast<Index>(rs.size()), sorted);
}

template <class Scalar>
template <bool kWide>
inline void GridIndex<Scalar>::moment_rows(const Window& w, const Vector3<Scalar>& query, Scalar r2,
                                           std::array<double, 10>& sum) const {
  const Scalar q0 = query.x(), q1 = query.y(), q2 = query.z();
  const std::size_t stride = static_cast<std::size_t>(bw_) + 1;
  detail::RowRuns runs;  // a local: the compiler keeps its sums in registers
  // The rows' column ranges a chunk at a time, ahead of the scans: their square roots then overlap
  // instead of each stalling its row.
  constexpr Index kChunk = 64;
  Index lo_of[kChunk], hi_of[kChunk];
  for (Index v0 = w.row_lo; v0 <= w.row_hi; v0 += kChunk) {
    const Index v1 = std::min(w.row_hi, v0 + kChunk - 1);
    bool done = false;
#if SURFGRASP_GRID_X86
    if constexpr (kWide) {
      if (w.bounded) {
        columns_avx(w, v0, v1 - v0 + 1, lo_of, hi_of);
        done = true;
      }
    }
#endif
    if (!done)
      for (Index v = v0; v <= v1; ++v) columns(w, v, lo_of[v - v0], hi_of[v - v0]);
    for (Index v = v0; v <= v1; ++v) {
      // Whole packs of four: the cells added outside the ellipse are NaN or farther than the radius.
      if (lo_of[v - v0] > hi_of[v - v0]) continue;
      Index u = lo_of[v - v0] / 4 * 4;
      const Index end = (hi_of[v - v0] | 3) + 1;
      const std::size_t c0 = static_cast<std::size_t>(v) * static_cast<std::size_t>(bw_);
      const Scalar* xs = x_.data() + c0;
      const Scalar* ys = y_.data() + c0;
      const Scalar* zs = z_.data() + c0;
      runs.row = prefix_.data() + static_cast<std::size_t>(v) * stride;
      runs.run = -1;
      for (; u < end; u += 64) {  // 64 cells' bits at a time (end - u is a multiple of 4)
        const int n = static_cast<int>(std::min<Index>(64, end - u));
        std::uint64_t far;
#if SURFGRASP_GRID_X86
        if constexpr (kWide && std::is_same<Scalar, float>::value)
          far = detail::far_bits_avx(xs, ys, zs, u, n, q0, q1, q2, r2);
        else
#endif
          far = detail::far_bits(xs, ys, zs, u, n, q0, q1, q2, r2);
        if (n == end - u && runs.run < 0) {
          // The rest of the row in this mask, no run open, as a rule the whole row: when its cells
          // within the radius are none or one run, that run is added without stepping through the
          // changes (the same add, so the same sums).
          const std::uint64_t in = ~far & (n >= 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << n) - 1);
          if (in == 0) break;
          const int first = __builtin_ctzll(in);
          const std::uint64_t tail = in >> first;
          if ((tail & (tail + 1)) == 0) {  // ones from `first` on, then zeros: one run
            runs.add(u + first, u + first + (64 - __builtin_clzll(tail)));
            break;
          }
        }
        runs.chunk(u, n, far);
      }
      if (runs.run >= 0) runs.add(runs.run, end);
    }
  }
  sum = runs.sums();
}

#if SURFGRASP_GRID_X86
template <class Scalar>
__attribute__((target("avx"))) void GridIndex<Scalar>::columns_avx(const Window& w, Index v0, Index n, Index* lo,
                                                                   Index* hi) const {
  // In float, eight rows a step. The ellipse's centre is split into an integer, exact in float,
  // and a fraction, so that a row's offset from it and a column's position lose no more than
  // float's rounding of numbers of their own size, however far into the image the box lies. Float's
  // rounding then moves a half-width by at most about 6e-4 of the largest one (the square root of
  // t = reach^2 - a^2 near 0 magnifies t's error of about 3e-7 reach^2) and a range's ends by
  // under 5e-4 px for positions below 8192 px; the margin, 0.02 px and 1e-3 of the largest
  // half-width, is wider than both, so each range holds the double formula's. A window centred or
  // reaching farther (a query close to z = r) takes the double formula.
  if (!(std::abs(w.uq) < 4096.0 && std::abs(w.vq) < 4096.0 && proj_.fx * w.reach < 4096.0 &&
        proj_.fy * w.reach < 4096.0)) {
    for (Index k = 0; k < n; ++k) columns(w, v0 + k, lo[k], hi[k]);
    return;
  }
  typedef float V __attribute__((vector_size(32)));
  const double v_int = std::floor(w.vq), u_int = std::floor(w.uq);
  const float v_frac = float(w.vq - v_int), u_frac = float(w.uq - u_int), u_base = float(u_int);
  const float inv_fy = float(w.inv_fy), reach2 = float(w.reach2), fx = float(proj_.fx);
  const float margin = float(0.02 + 1e-3 * proj_.fx * w.reach);
  const V lo_min = V{} + 0.0f, lo_max = V{} + float(bw_), hi_min = V{} - 1.0f, hi_max = V{} + float(bw_ - 1);
  const V step = {0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f};
  Index k = 0;
  for (; k + 8 <= n; k += 8) {
    const V a = ((float(double(v0 + k) - v_int) + step) - v_frac) * inv_fy;  // (v - vq) / fy
    const V t = reach2 - a * a;
    const V half = fx * (V)_mm256_sqrt_ps(_mm256_max_ps((__m256)t, _mm256_setzero_ps())) + margin;
    const V xl = (u_frac - half) + u_base, xh = (u_frac + half) + u_base;
    // ceil_clamped(xl, 0, bw) and floor_clamped(xh, -1, bw - 1).
    V l = (V)_mm256_round_ps((__m256)xl, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);
    l = (V)_mm256_blendv_ps((__m256)lo_min, (__m256)l, _mm256_cmp_ps((__m256)xl, (__m256)lo_min, _CMP_GT_OQ));
    l = (V)_mm256_blendv_ps((__m256)l, (__m256)lo_max, _mm256_cmp_ps((__m256)xl, (__m256)lo_max, _CMP_GE_OQ));
    V h = (V)_mm256_round_ps((__m256)xh, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    h = (V)_mm256_blendv_ps((__m256)hi_min, (__m256)h, _mm256_cmp_ps((__m256)xh, (__m256)hi_min, _CMP_GT_OQ));
    h = (V)_mm256_blendv_ps((__m256)h, (__m256)hi_max, _mm256_cmp_ps((__m256)xh, (__m256)hi_max, _CMP_GE_OQ));
    static_assert(sizeof(Index) == 4, "eight 32-bit column indices a store");
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(lo + k), _mm256_cvttps_epi32((__m256)l));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(hi + k), _mm256_cvttps_epi32((__m256)h));
  }
  for (; k < n; ++k) columns(w, v0 + k, lo[k], hi[k]);
}
#endif

template <class Scalar>
void GridIndex<Scalar>::moment_rows_narrow(const Window& w, const Vector3<Scalar>& query, Scalar r2,
                                           std::array<double, 10>& sum) const {
  moment_rows<false>(w, query, r2, sum);
}

#if SURFGRASP_GRID_X86
template <class Scalar>
__attribute__((target("avx"))) void GridIndex<Scalar>::moment_rows_wide(const Window& w, const Vector3<Scalar>& query,
                                                                        Scalar r2, std::array<double, 10>& sum) const {
  moment_rows<true>(w, query, r2, sum);
}
#endif

template <class Scalar>
void GridIndex<Scalar>::moments(const Vector3<Scalar>& query, Scalar radius, GridMoments& out) const {
  out = GridMoments{};
  if (order_.empty() || !(radius > Scalar(0)) || !is_finite_point(query)) return;
  const Window w = window(query, radius);
  std::array<double, 10> sum;
#if SURFGRASP_GRID_X86
  if (std::is_same<Scalar, float>::value && avx_)
    moment_rows_wide(w, query, radius * radius, sum);
  else
#endif
    moment_rows_narrow(w, query, radius * radius, sum);
  out.n = static_cast<Index>(sum[0]);
  std::copy(sum.begin() + 1, sum.begin() + 4, out.s.begin());
  std::copy(sum.begin() + 4, sum.end(), out.ss.begin());
}

namespace detail {

template <class Scalar>
class NeighborCursor<GridRadiusSearch<Scalar>> : public RadiusCursor<GridRadiusSearch<Scalar>, Scalar> {
  using Base = RadiusCursor<GridRadiusSearch<Scalar>, Scalar>;

 public:
  explicit NeighborCursor(const GridRadiusSearch<Scalar>& s, bool use_scratch = true)
      : Base(s, use_scratch), row_(s.moment_scratch && use_scratch ? *s.moment_scratch : own_row_) {}
  bool valid_for(Index n) const { return Base::valid_for(n) && this->source().stride >= 1; }

  /// Subset point i's anchor (GridIndex::anchor) at the source's stride, its moments taken: the
  /// slot kept for it in the current anchor row, which the points it serves share. nullptr at
  /// stride 1, and for a point without an anchor: it takes its own neighbourhood. Points are
  /// visited in raster order, so the rows sharing an anchor row come one after another.
  GridAnchor* anchor(PointSpan<Scalar> points, Index i, Index& a) {
    const GridRadiusSearch<Scalar>& s = this->source();
    a = i;
    if (s.stride <= 1) return nullptr;
    std::array<Index, 2> px;
    a = s.grid.anchor(i, s.stride, px);
    if (a == i && (px[0] % s.stride != 0 || px[1] % s.stride != 0)) return nullptr;  // no anchor
    if (px[1] != row_key_) {
      row_key_ = px[1];
      row_.assign(static_cast<std::size_t>(s.grid.box_width() / s.stride + 2), GridAnchor{});
    }
    GridAnchor& slot = row_[static_cast<std::size_t>(px[0] / s.stride - s.grid.box_u0() / s.stride)];
    if (slot.moments.n < 0) s.grid.moments(points.col(a), s.radius, slot.moments);
    return &slot;
  }

 private:
  std::vector<GridAnchor> own_row_;
  std::vector<GridAnchor>& row_;
  Index row_key_ = -1;
};

template <class S>
struct is_neighbor_source<GridRadiusSearch<S>> : std::true_type {};

}  // namespace detail
template <class Scalar>
bool carry_grid_projection(PointSpan<Scalar> frame, Index width, Index height, Span<const Index> pixels,
                           double max_slack, CarriedProjection& carried) {
  const auto within = [max_slack](const GridProjection& g) { return g.status == Status::ok && g.slack <= max_slack; };
  if (carried.holds) carried.fit = measure_grid_projection(frame, width, height, carried.fit, pixels);
  if (!within(carried.fit)) carried.fit = fit_grid_projection(frame, width, height);
  carried.holds = within(carried.fit);
  return carried.holds;
}

}  // namespace surfgrasp

#undef SURFGRASP_GRID_X86
