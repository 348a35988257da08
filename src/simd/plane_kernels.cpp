// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
//
// The support plane's kernels four points at a time (x86-64 AVX / AVX2), and their dispatch. Each
// lane computes its specification's expressions (plane_kernels.hpp) in the same order. Only
// intrinsics and plain arrays inside the target("avx2") functions: an inline template compiled
// here with wider instructions could be picked by the linker for the whole program.
#include "plane_kernels.hpp"

#include "cpu.hpp"

#if SURFGRASP_SIMD_X86
#include <immintrin.h>
#endif

namespace surfgrasp::simd {

#if SURFGRASP_SIMD_X86
namespace x86 {
namespace {

// Four points of a float frame, widened to double: the points at four addresses.
struct Four {
  __m256d x, y, z;
};
__attribute__((target("avx2"))) inline Four load_four(const float* p0, const float* p1, const float* p2,
                                                      const float* p3) {
  return {_mm256_cvtps_pd(_mm_set_ps(p3[0], p2[0], p1[0], p0[0])), _mm256_cvtps_pd(_mm_set_ps(p3[1], p2[1], p1[1], p0[1])),
          _mm256_cvtps_pd(_mm_set_ps(p3[2], p2[2], p1[2], p0[2]))};
}
__attribute__((target("avx2"))) inline Four load_indexed(const float* base, std::ptrdiff_t stride, const Index* idx) {
  return load_four(base + stride * idx[0], base + stride * idx[1], base + stride * idx[2], base + stride * idx[3]);
}
__attribute__((target("avx2"))) inline Four load_consecutive(const float* base, std::ptrdiff_t stride, Index i) {
  const float* p = base + stride * i;
  return load_four(p, p + stride, p + 2 * stride, p + 3 * stride);
}
// plane[0] x + plane[1] y + plane[2] z (+ plane[3]), left to right.
__attribute__((target("avx2"))) inline __m256d dot(const Four& f, __m256d a, __m256d b, __m256d c) {
  return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(a, f.x), _mm256_mul_pd(b, f.y)), _mm256_mul_pd(c, f.z));
}
// cell_of of four values: the clamp of a finite q, the truncation, minus one where it rounded up.
__attribute__((target("avx2"))) inline __m128i cells(__m256d w, __m256d cell, __m256d lo, __m256d hi) {
  __m256d q = _mm256_div_pd(w, cell);
  q = _mm256_blendv_pd(q, lo, _mm256_cmp_pd(q, lo, _CMP_LT_OQ));
  q = _mm256_blendv_pd(q, hi, _mm256_cmp_pd(hi, q, _CMP_LT_OQ));
  const __m128i t = _mm256_cvttpd_epi32(q);
  const __m256i above = _mm256_castpd_si256(_mm256_cmp_pd(_mm256_cvtepi32_pd(t), q, _CMP_GT_OQ));
  // The four 64-bit masks' low halves: -1 where the truncation is above q.
  const __m128i minus =
      _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(above, _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7)));
  return _mm_add_epi32(t, minus);
}

}  // namespace

__attribute__((target("avx"))) void plane_sums(const double* xs, const double* ys, const double* zs, std::size_t n4,
                                               const double plane[4], double threshold, PlaneLanes& out) {
  const __m256d nx = _mm256_set1_pd(plane[0]), ny = _mm256_set1_pd(plane[1]), nz = _mm256_set1_pd(plane[2]);
  const __m256d d = _mm256_set1_pd(plane[3]), t = _mm256_set1_pd(threshold), zero = _mm256_setzero_pd();
  __m256d sx = zero, sy = zero, sz = zero, xx = zero, xy = zero, xz = zero, yy = zero, yz = zero, zz = zero;
  __m256d count = zero;  // in double: exact far beyond any frame
  const __m256d one = _mm256_set1_pd(1.0);
  for (std::size_t k = 0; k < n4; k += 4) {
    const __m256d x = _mm256_loadu_pd(xs + k), y = _mm256_loadu_pd(ys + k), z = _mm256_loadu_pd(zs + k);
    const __m256d r =
        _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(nx, x), _mm256_mul_pd(ny, y)), _mm256_mul_pd(nz, z)), d);
    const __m256d in = _mm256_and_pd(_mm256_cmp_pd(r, t, _CMP_LT_OQ),
                                     _mm256_cmp_pd(_mm256_sub_pd(zero, r), t, _CMP_LT_OQ));
    const __m256d wx = _mm256_and_pd(x, in), wy = _mm256_and_pd(y, in), wz = _mm256_and_pd(z, in);
    count = _mm256_add_pd(count, _mm256_and_pd(one, in));
    sx = _mm256_add_pd(sx, wx), sy = _mm256_add_pd(sy, wy), sz = _mm256_add_pd(sz, wz);
    xx = _mm256_add_pd(xx, _mm256_mul_pd(wx, wx)), xy = _mm256_add_pd(xy, _mm256_mul_pd(wx, wy));
    xz = _mm256_add_pd(xz, _mm256_mul_pd(wx, wz)), yy = _mm256_add_pd(yy, _mm256_mul_pd(wy, wy));
    yz = _mm256_add_pd(yz, _mm256_mul_pd(wy, wz)), zz = _mm256_add_pd(zz, _mm256_mul_pd(wz, wz));
  }
  _mm256_storeu_pd(out.sx, sx), _mm256_storeu_pd(out.sy, sy), _mm256_storeu_pd(out.sz, sz);
  _mm256_storeu_pd(out.xx, xx), _mm256_storeu_pd(out.xy, xy), _mm256_storeu_pd(out.xz, xz);
  _mm256_storeu_pd(out.yy, yy), _mm256_storeu_pd(out.yz, yz), _mm256_storeu_pd(out.zz, zz);
  double c[4];
  _mm256_storeu_pd(c, count);
  for (int j = 0; j < 4; ++j) out.count[j] = static_cast<std::int64_t>(c[j]);
}

__attribute__((target("avx2"))) void gather_shifted(const float* base, std::ptrdiff_t stride, const Index* idx,
                                                    std::size_t n, const double shift[3], double* xs, double* ys,
                                                    double* zs) {
  const __m256d sx = _mm256_set1_pd(shift[0]), sy = _mm256_set1_pd(shift[1]), sz = _mm256_set1_pd(shift[2]);
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const Four f = load_indexed(base, stride, idx + k);
    _mm256_storeu_pd(xs + k, _mm256_sub_pd(f.x, sx));
    _mm256_storeu_pd(ys + k, _mm256_sub_pd(f.y, sy));
    _mm256_storeu_pd(zs + k, _mm256_sub_pd(f.z, sz));
  }
  scalar::gather_shifted(base, stride, idx + k, n - k, shift, xs + k, ys + k, zs + k);
}

__attribute__((target("avx2"))) void plane_residuals(const float* base, std::ptrdiff_t stride, const Index* idx,
                                                     std::size_t n, const double plane[4], double* r) {
  const __m256d a = _mm256_set1_pd(plane[0]), b = _mm256_set1_pd(plane[1]), c = _mm256_set1_pd(plane[2]);
  const __m256d d = _mm256_set1_pd(plane[3]), sign = _mm256_set1_pd(-0.0);
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4)
    _mm256_storeu_pd(r + k, _mm256_andnot_pd(sign, _mm256_add_pd(dot(load_indexed(base, stride, idx + k), a, b, c), d)));
  scalar::plane_residuals(base, stride, idx + k, n - k, plane, r + k);
}

__attribute__((target("avx2"))) void plane_coords(const float* base, std::ptrdiff_t stride, const Index* idx,
                                                  std::size_t n, const double e1[3], const double e2[3], double cell,
                                                  double* uv, std::uint64_t* keys, std::int32_t range[4]) {
  const __m256d a0 = _mm256_set1_pd(e1[0]), a1 = _mm256_set1_pd(e1[1]), a2 = _mm256_set1_pd(e1[2]);
  const __m256d b0 = _mm256_set1_pd(e2[0]), b1 = _mm256_set1_pd(e2[1]), b2 = _mm256_set1_pd(e2[2]);
  const __m256d c = _mm256_set1_pd(cell), lo = _mm256_set1_pd(-1e9), hi = _mm256_set1_pd(1e9);
  __m128i umin = _mm_set1_epi32(range[0]), umax = _mm_set1_epi32(range[1]);
  __m128i vmin = _mm_set1_epi32(range[2]), vmax = _mm_set1_epi32(range[3]);
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const Four f = load_indexed(base, stride, idx + k);
    const __m256d u = dot(f, a0, a1, a2), v = dot(f, b0, b1, b2);
    const __m128i cu = cells(u, c, lo, hi), cv = cells(v, c, lo, hi);
    umin = _mm_min_epi32(umin, cu), umax = _mm_max_epi32(umax, cu);
    vmin = _mm_min_epi32(vmin, cv), vmax = _mm_max_epi32(vmax, cv);
    // The keys: cu in the high half, cv in the low half of each 64-bit lane.
    const __m256i key = _mm256_or_si256(_mm256_slli_epi64(_mm256_cvtepu32_epi64(cu), 32), _mm256_cvtepu32_epi64(cv));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(keys + k), key);
    // (u, v) pairs: (u0 v0 u2 v2) and (u1 v1 u3 v3), then in order.
    const __m256d even = _mm256_unpacklo_pd(u, v), odd = _mm256_unpackhi_pd(u, v);
    _mm256_storeu_pd(uv + 2 * k, _mm256_permute2f128_pd(even, odd, 0x20));
    _mm256_storeu_pd(uv + 2 * k + 4, _mm256_permute2f128_pd(even, odd, 0x31));
  }
  alignas(16) std::int32_t r[4][4];
  _mm_store_si128(reinterpret_cast<__m128i*>(r[0]), umin);
  _mm_store_si128(reinterpret_cast<__m128i*>(r[1]), umax);
  _mm_store_si128(reinterpret_cast<__m128i*>(r[2]), vmin);
  _mm_store_si128(reinterpret_cast<__m128i*>(r[3]), vmax);
  for (int j = 0; j < 4; ++j) {
    range[0] = r[0][j] < range[0] ? r[0][j] : range[0], range[1] = r[1][j] > range[1] ? r[1][j] : range[1];
    range[2] = r[2][j] < range[2] ? r[2][j] : range[2], range[3] = r[3][j] > range[3] ? r[3][j] : range[3];
  }
  scalar::plane_coords(base, stride, idx + k, n - k, e1, e2, cell, uv + 2 * k, keys + k, range);
}

__attribute__((target("avx2"))) std::size_t heights_in_band(const float* base, std::ptrdiff_t stride, Index begin,
                                                            Index end, const double plane[4], double lo, double hi,
                                                            Index* hits) {
  const __m256d a = _mm256_set1_pd(plane[0]), b = _mm256_set1_pd(plane[1]), c = _mm256_set1_pd(plane[2]);
  const __m256d d = _mm256_set1_pd(plane[3]), l = _mm256_set1_pd(lo), h = _mm256_set1_pd(hi);
  std::size_t found = 0;
  Index i = begin;
  for (; i + 4 <= end; i += 4) {
    const __m256d ht = _mm256_add_pd(dot(load_consecutive(base, stride, i), a, b, c), d);
    int in = _mm256_movemask_pd(_mm256_and_pd(_mm256_cmp_pd(ht, l, _CMP_GT_OQ), _mm256_cmp_pd(ht, h, _CMP_LT_OQ)));
    for (int j = 0; in != 0; ++j, in >>= 1)
      if (in & 1) hits[found++] = i + j;
  }
  return found + scalar::heights_in_band(base, stride, i, end, plane, lo, hi, hits + found);
}

__attribute__((target("avx2"))) void patch_rows(const double* uv, std::size_t n, double lo, double height,
                                                std::int32_t last, std::int32_t* row) {
  const __m256d l = _mm256_set1_pd(lo), h = _mm256_set1_pd(height), top = _mm256_set1_pd(double(last));
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const __m256d a = _mm256_loadu_pd(uv + 2 * k), b = _mm256_loadu_pd(uv + 2 * k + 4);  // (u0 v0 u1 v1), (u2 v2 u3 v3)
    const __m256d v = _mm256_permute4x64_pd(_mm256_unpackhi_pd(a, b), 0xD8);            // (v0 v1 v2 v3)
    const __m256d q = _mm256_div_pd(_mm256_sub_pd(v, l), h);
    const __m256d capped = _mm256_blendv_pd(q, top, _mm256_cmp_pd(q, top, _CMP_GE_OQ));  // q >= last ? last : q
    _mm_storeu_si128(reinterpret_cast<__m128i*>(row + k), _mm256_cvttpd_epi32(capped));
  }
  scalar::patch_rows(uv + 2 * k, n - k, lo, height, last, row + k);
}

}  // namespace x86
#endif

void plane_sums(const double* xs, const double* ys, const double* zs, std::size_t n4, const double plane[4],
                double threshold, PlaneLanes& out) {
#if SURFGRASP_SIMD_X86
  if (has(Isa::avx)) return x86::plane_sums(xs, ys, zs, n4, plane, threshold, out);
#endif
  scalar::plane_sums(xs, ys, zs, n4, plane, threshold, out);
}

void gather_shifted(const float* base, std::ptrdiff_t stride, const Index* idx, std::size_t n, const double shift[3],
                    double* xs, double* ys, double* zs) {
#if SURFGRASP_SIMD_X86
  if (has(Isa::avx2)) return x86::gather_shifted(base, stride, idx, n, shift, xs, ys, zs);
#endif
  scalar::gather_shifted(base, stride, idx, n, shift, xs, ys, zs);
}

void plane_residuals(const float* base, std::ptrdiff_t stride, const Index* idx, std::size_t n, const double plane[4],
                     double* r) {
#if SURFGRASP_SIMD_X86
  if (has(Isa::avx2)) return x86::plane_residuals(base, stride, idx, n, plane, r);
#endif
  scalar::plane_residuals(base, stride, idx, n, plane, r);
}

void plane_coords(const float* base, std::ptrdiff_t stride, const Index* idx, std::size_t n, const double e1[3],
                  const double e2[3], double cell, double* uv, std::uint64_t* keys, std::int32_t range[4]) {
#if SURFGRASP_SIMD_X86
  if (has(Isa::avx2)) return x86::plane_coords(base, stride, idx, n, e1, e2, cell, uv, keys, range);
#endif
  scalar::plane_coords(base, stride, idx, n, e1, e2, cell, uv, keys, range);
}

std::size_t heights_in_band(const float* base, std::ptrdiff_t stride, Index begin, Index end, const double plane[4],
                            double lo, double hi, Index* hits) {
#if SURFGRASP_SIMD_X86
  if (has(Isa::avx2)) return x86::heights_in_band(base, stride, begin, end, plane, lo, hi, hits);
#endif
  return scalar::heights_in_band(base, stride, begin, end, plane, lo, hi, hits);
}

void patch_rows(const double* uv, std::size_t n, double lo, double height, std::int32_t last, std::int32_t* row) {
#if SURFGRASP_SIMD_X86
  if (has(Isa::avx2)) return x86::patch_rows(uv, n, lo, height, last, row);
#endif
  scalar::patch_rows(uv, n, lo, height, last, row);
}

}  // namespace surfgrasp::simd
