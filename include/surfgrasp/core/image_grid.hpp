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
/// and the pixels add the slack. ImageGrid scans only that ellipse, so it finds every point a
/// kd-tree finds (and, through the same capped result set, the same `cap` nearest); a query
/// with q.z <= r scans the whole subset. docs/features.md compares the two.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "surfgrasp/core/neighbor_index.hpp"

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

/// The same over the pixels `pixels` of the frame only (the points a ImageGrid is to be built on:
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

/// The part of the image a radius search around q scans (ImageGrid::window): rows [row_lo, row_hi]
/// of the subset's box and, in each, the columns inside the ellipse that bounds the projections of
/// the points within the radius (`bounded`), or the whole row [col_lo, col_hi] (a query within the
/// radius of z = 0).
struct GridWindow {
  bool bounded = false;
  double uq = 0, vq = 0, reach = 0;  ///< the query's projection (box px) and the ellipse's radius
  double reach2 = 0, inv_fy = 0, fx = 0;
  Index width = 0;                   ///< the box's width (cells)
  Index row_lo = 0, row_hi = -1, col_lo = 0, col_hi = -1;
  /// Row v's columns inside the ellipse, [lo, hi] (empty when lo > hi).
  void columns(Index v, Index& lo, Index& hi) const {
    if (!bounded) {
      lo = col_lo, hi = col_hi;
      return;
    }
    const double a = (double(v) - vq) * inv_fy;
    const double t = reach2 - a * a;
    const double half = t > 0.0 ? fx * std::sqrt(t) : 0.0;
    lo = ceil_clamped(uq - half, 0, width);
    hi = floor_clamped(uq + half, -1, width - 1);
  }
};

/// A ImageGrid's cells as its moment scan reads them (src/simd/grid_kernels.hpp): the box's cells
/// in raster order, one array per coordinate, NaN outside the subset, with 4 NaN cells of padding
/// after the last; and per row the prefix sums of the count, (p - origin) and its outer products
/// (width + 1 entries a row).
template <class Scalar>
struct GridCells {
  const Scalar* x = nullptr;
  const Scalar* y = nullptr;
  const Scalar* z = nullptr;
  const std::array<double, 10>* prefix = nullptr;
  Index width = 0;
};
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
class ImageGrid {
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
  /// entry first, exactly as NeighborIndex::radius. Returns the count written to `out` (room for cap).
  Index radius(const Vector3<Scalar>& query, Scalar radius, Index cap, Neighbor<Scalar>* out,
               bool sorted = false) const;

  /// The count, sum and sum of outer products of the points within `radius` of `query`
  /// (d^2 < radius^2, no cap), relative to origin(); see GridMoments. Compiled in the library
  /// (src/core/image_grid.cpp: the scan is a kernel, src/simd/grid_kernels.hpp).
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

  /// The part of the image a radius search around `query` scans, and the cells as the moment scan
  /// reads them: what the kernel of moments() takes (and its tests).
  detail::GridWindow window(const Vector3<Scalar>& query, Scalar radius) const;
  detail::GridCells<Scalar> cells() const { return {x_.data(), y_.data(), z_.data(), prefix_.data(), bw_}; }

 private:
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
};

/// A neighbour source for the per-point estimators (as RadiusSearch, over a ImageGrid).
template <class Scalar>
struct GridRadiusSearch {
  const ImageGrid<Scalar>& grid;
  Scalar radius;       ///< search radius (m), > 0
  Index cap = 4096;    ///< per-query cap (a list that reaches it may miss points)
  bool sorted = false; ///< sort each list; unsorted lists still start with the nearest entry
  std::vector<Neighbor<Scalar>>* scratch = nullptr;  ///< as RadiusSearch::scratch
  /// Normals only (estimate_normals), an approximation for frame rate: with stride s > 1, the
  /// neighbourhoods are those of the anchors, the subset's points on every s-th pixel of every
  /// s-th row of the image (see ImageGrid::anchor). Each point takes its anchor's covariance (so
  /// its anchor's normal and curvature), turned towards the viewpoint from its own position; a
  /// point without an anchor takes its own. About s^2 fewer neighbourhoods, except that one over
  /// `cap` is listed again for every point it serves. 1: every point's own, exact.
  /// docs/features.md measures the difference.
  Index stride = 1;
  /// The anchors of the current image row (their moments and normals), kept by the first thread's
  /// cursor: with it, a serial strided estimate allocates nothing once it has grown (as
  /// `scratch`; the other threads' cursors allocate their own, as they do their lists).
  std::vector<GridAnchor>* moment_scratch = nullptr;
  const ImageGrid<Scalar>& index() const { return grid; }  ///< as RadiusSearch::index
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
// The slack pass of measure_grid_projection: the largest |u - (fx x / z + cx)| and
// |v - (fy y / z + cy)| over the valid points.
struct SlackPass {
  double fx, fy, cx, cy;
  double worst = 0.0;
  Index n = 0;
  explicit SlackPass(const GridProjection& g) : fx(g.fx), fy(g.fy), cx(g.cx), cy(g.cy) {}
  // false: a finite point at z <= 0.
  template <class P>
  bool add(const P& p, Index u, Index v) {
    if (!is_valid_point(p)) return true;
    if (!(p.z() > 0)) return false;
    const double inv_z = 1.0 / double(p.z());
    const double du = std::abs(double(u) - (fx * double(p.x()) * inv_z + cx));
    const double dv = std::abs(double(v) - (fy * double(p.y()) * inv_z + cy));
    worst = std::max(worst, std::max(du, dv));
    ++n;
    return true;
  }
  void finish(GridProjection& g) const {
    g.points = n;
    g.slack = worst;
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
Status ImageGrid<Scalar>::build(PointSpan<Scalar> frame, Index width, Index height, Span<const Index> pixels,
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
  return Status::ok;
}

template <class Scalar>
detail::GridWindow ImageGrid<Scalar>::window(const Vector3<Scalar>& query, Scalar radius) const {
  detail::GridWindow w;
  w.width = bw_;
  w.fx = proj_.fx;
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
Index ImageGrid<Scalar>::radius(const Vector3<Scalar>& query, Scalar radius, Index cap, Neighbor<Scalar>* out,
                                bool sorted) const {
  if (order_.empty() || cap <= 0 || !(radius > Scalar(0)) || !is_finite_point(query)) return 0;
  const detail::GridWindow w = window(query, radius);
  detail::CappedResultSet<Scalar> rs(out, static_cast<std::uint32_t>(cap), radius * radius, local_.data());
  Scalar worst = rs.worstDist();
  const Scalar q0 = query.x(), q1 = query.y(), q2 = query.z();
  for (Index v = w.row_lo; v <= w.row_hi; ++v) {
    Index lo, hi;
    w.columns(v, lo, hi);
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

namespace detail {

template <class Scalar>
class NeighborCursor<GridRadiusSearch<Scalar>> : public RadiusCursor<GridRadiusSearch<Scalar>, Scalar> {
  using Base = RadiusCursor<GridRadiusSearch<Scalar>, Scalar>;

 public:
  explicit NeighborCursor(const GridRadiusSearch<Scalar>& s, bool use_scratch = true)
      : Base(s, use_scratch), row_(s.moment_scratch && use_scratch ? *s.moment_scratch : own_row_) {}
  bool valid_for(Index n) const { return Base::valid_for(n) && this->source().stride >= 1; }

  /// Subset point i's anchor (ImageGrid::anchor) at the source's stride, its moments taken: the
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

