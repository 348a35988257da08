// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// The support plane's passes over a frame (segment/support_plane.cpp), as kernels. Internal.
//
// A plane is four doubles {nx, ny, nz, d}: the height of q is n . q + d. Points are read from a
// column-major 3 x N array `base` whose columns are `stride` values apart (a PointSpan's data and
// outer stride), by index or consecutively.
//
// `scalar::` holds the specification of each kernel in plain C++. The dispatching forms below it run
// an AVX or AVX2 version on float frames where the CPU has it; each computes the same expressions
// in the same order in each lane (no fused multiply-add), so the tests in tests/simd/ expect the
// specification's values to within 1e-12 relative (in practice the same bits).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "surfgrasp/core/types.hpp"

namespace surfgrasp::simd {

/// The least-squares sums of a plane's inliers, kept in four partial sums: point k's terms go to
/// lane k % 4.
struct PlaneLanes {
  double sx[4], sy[4], sz[4], xx[4], xy[4], xz[4], yy[4], yz[4], zz[4];
  std::int64_t count[4];
};

namespace scalar {

/// Over the points (xs[k], ys[k], zs[k]), k < n4 (a multiple of 4; NaN padding is never in), the
/// sums of those with |height| < threshold.
inline void plane_sums(const double* xs, const double* ys, const double* zs, std::size_t n4, const double plane[4],
                       double threshold, PlaneLanes& out) {
  out = PlaneLanes{};
  for (std::size_t k = 0; k < n4; ++k) {
    const double x = xs[k], y = ys[k], z = zs[k];
    const double r = plane[0] * x + plane[1] * y + plane[2] * z + plane[3];
    if (!(r < threshold && -r < threshold)) continue;
    const std::size_t j = k % 4;
    out.sx[j] += x, out.sy[j] += y, out.sz[j] += z;
    out.xx[j] += x * x, out.xy[j] += x * y, out.xz[j] += x * z;
    out.yy[j] += y * y, out.yz[j] += y * z, out.zz[j] += z * z;
    ++out.count[j];
  }
}

/// Point idx[k] minus `shift`, in double, into xs[k], ys[k], zs[k], for k < n.
template <class Scalar>
void gather_shifted(const Scalar* base, std::ptrdiff_t stride, const Index* idx, std::size_t n, const double shift[3],
                    double* xs, double* ys, double* zs) {
  for (std::size_t k = 0; k < n; ++k) {
    const Scalar* p = base + stride * idx[k];
    xs[k] = double(p[0]) - shift[0], ys[k] = double(p[1]) - shift[1], zs[k] = double(p[2]) - shift[2];
  }
}

/// |height| of point idx[k] into r[k], k < n.
template <class Scalar>
void plane_residuals(const Scalar* base, std::ptrdiff_t stride, const Index* idx, std::size_t n, const double plane[4],
                     double* r) {
  for (std::size_t k = 0; k < n; ++k) {
    const Scalar* p = base + stride * idx[k];
    r[k] = std::abs(plane[0] * double(p[0]) + plane[1] * double(p[1]) + plane[2] * double(p[2]) + plane[3]);
  }
}

/// floor(u / cell), clamped to +-1e9 first.
inline std::int32_t cell_of(double u, double cell) {
  const double x = std::clamp(u / cell, -1e9, 1e9);
  const auto t = static_cast<std::int32_t>(x);  // toward zero
  return double(t) > x ? t - 1 : t;
}

/// A cell (cu, cv) as one 64-bit key (cu high, cv low; negative coordinates too).
inline std::uint64_t pack_cell(std::int32_t cu, std::int32_t cv) {
  return (std::uint64_t(std::uint32_t(cu)) << 32) | std::uint64_t(std::uint32_t(cv));
}

/// The in-plane coordinates of point idx[k], k < n: uv[2k] = q . e1, uv[2k + 1] = q . e2; its cell's
/// key (cell_of each, pack_cell); and the cells' range, range = {u_lo, u_hi, v_lo, v_hi}, widened.
template <class Scalar>
void plane_coords(const Scalar* base, std::ptrdiff_t stride, const Index* idx, std::size_t n, const double e1[3],
                  const double e2[3], double cell, double* uv, std::uint64_t* keys, std::int32_t range[4]) {
  for (std::size_t k = 0; k < n; ++k) {
    const Scalar* p = base + stride * idx[k];
    const double x = double(p[0]), y = double(p[1]), z = double(p[2]);
    const double u = e1[0] * x + e1[1] * y + e1[2] * z, v = e2[0] * x + e2[1] * y + e2[2] * z;
    uv[2 * k] = u, uv[2 * k + 1] = v;
    const std::int32_t cu = cell_of(u, cell), cv = cell_of(v, cell);
    keys[k] = pack_cell(cu, cv);
    range[0] = std::min(range[0], cu), range[1] = std::max(range[1], cu);
    range[2] = std::min(range[2], cv), range[3] = std::max(range[3], cv);
  }
}

/// The points i in [begin, end) whose height is in (lo, hi), ascending, into `hits`; returns how
/// many. (A point that is not finite has no such height.)
template <class Scalar>
std::size_t heights_in_band(const Scalar* base, std::ptrdiff_t stride, Index begin, Index end, const double plane[4],
                            double lo, double hi, Index* hits) {
  std::size_t found = 0;
  for (Index i = begin; i < end; ++i) {
    const Scalar* p = base + stride * i;
    const double h = plane[0] * double(p[0]) + plane[1] * double(p[1]) + plane[2] * double(p[2]) + plane[3];
    if (h > lo && h < hi) hits[found++] = i;
  }
  return found;
}

/// The row of each in-plane point, k < n: min(last, floor((uv[2k + 1] - lo) / height)), for
/// v >= lo (a v a rounding below lo is row 0).
inline void patch_rows(const double* uv, std::size_t n, double lo, double height, std::int32_t last,
                       std::int32_t* row) {
  for (std::size_t k = 0; k < n; ++k) {
    const double q = (uv[2 * k + 1] - lo) / height;
    row[k] = q >= double(last) ? last : static_cast<std::int32_t>(q);
  }
}

}  // namespace scalar

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SURFGRASP_SIMD_X86 1
/// The wide versions, for the kernel tests; callers use the dispatching forms. Each does every
/// point (its tail through the specification). plane_sums needs AVX, the others AVX2.
namespace x86 {
void plane_sums(const double* xs, const double* ys, const double* zs, std::size_t n4, const double plane[4],
                double threshold, PlaneLanes& out);
void gather_shifted(const float* base, std::ptrdiff_t stride, const Index* idx, std::size_t n, const double shift[3],
                    double* xs, double* ys, double* zs);
void plane_residuals(const float* base, std::ptrdiff_t stride, const Index* idx, std::size_t n, const double plane[4],
                     double* r);
void plane_coords(const float* base, std::ptrdiff_t stride, const Index* idx, std::size_t n, const double e1[3],
                  const double e2[3], double cell, double* uv, std::uint64_t* keys, std::int32_t range[4]);
std::size_t heights_in_band(const float* base, std::ptrdiff_t stride, Index begin, Index end, const double plane[4],
                            double lo, double hi, Index* hits);
void patch_rows(const double* uv, std::size_t n, double lo, double height, std::int32_t last, std::int32_t* row);
}  // namespace x86
#else
#define SURFGRASP_SIMD_X86 0
#endif

// The dispatching forms: the specification's contract, the widest version the CPU runs.
void plane_sums(const double* xs, const double* ys, const double* zs, std::size_t n4, const double plane[4],
                double threshold, PlaneLanes& out);
void gather_shifted(const float* base, std::ptrdiff_t stride, const Index* idx, std::size_t n, const double shift[3],
                    double* xs, double* ys, double* zs);
void plane_residuals(const float* base, std::ptrdiff_t stride, const Index* idx, std::size_t n, const double plane[4],
                     double* r);
void plane_coords(const float* base, std::ptrdiff_t stride, const Index* idx, std::size_t n, const double e1[3],
                  const double e2[3], double cell, double* uv, std::uint64_t* keys, std::int32_t range[4]);
std::size_t heights_in_band(const float* base, std::ptrdiff_t stride, Index begin, Index end, const double plane[4],
                            double lo, double hi, Index* hits);
void patch_rows(const double* uv, std::size_t n, double lo, double height, std::int32_t last, std::int32_t* row);

// Double frames have no wide versions: the specification.
inline void gather_shifted(const double* base, std::ptrdiff_t stride, const Index* idx, std::size_t n,
                           const double shift[3], double* xs, double* ys, double* zs) {
  scalar::gather_shifted(base, stride, idx, n, shift, xs, ys, zs);
}
inline void plane_residuals(const double* base, std::ptrdiff_t stride, const Index* idx, std::size_t n,
                            const double plane[4], double* r) {
  scalar::plane_residuals(base, stride, idx, n, plane, r);
}
inline void plane_coords(const double* base, std::ptrdiff_t stride, const Index* idx, std::size_t n, const double e1[3],
                         const double e2[3], double cell, double* uv, std::uint64_t* keys, std::int32_t range[4]) {
  scalar::plane_coords(base, stride, idx, n, e1, e2, cell, uv, keys, range);
}
inline std::size_t heights_in_band(const double* base, std::ptrdiff_t stride, Index begin, Index end,
                                   const double plane[4], double lo, double hi, Index* hits) {
  return scalar::heights_in_band(base, stride, begin, end, plane, lo, hi, hits);
}

}  // namespace surfgrasp::simd
