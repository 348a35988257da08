// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
//
// The image grid's moment scan eight float cells at a time (x86-64 AVX), and its dispatch.
#include "grid_kernels.hpp"

#include <cmath>
#include <cstdint>

#include "cpu.hpp"

#if SURFGRASP_GRID_AVX
#include <immintrin.h>
#endif

namespace surfgrasp::simd {

#if SURFGRASP_GRID_AVX
namespace x86 {
namespace {

// The ten sums as five pairs, kept in registers across a query's rows.
struct RunSums {
  __m128d s[5];
};

__attribute__((target("avx"))) inline void add_run(RunSums& acc, const std::array<double, 10>* row, Index a,
                                                   Index b) {
  const double* hi = row[b].data();
  const double* lo = row[a].data();
  for (int j = 0; j < 5; ++j)
    acc.s[j] = _mm_add_pd(acc.s[j], _mm_sub_pd(_mm_loadu_pd(hi + 2 * j), _mm_loadu_pd(lo + 2 * j)));
}

// Bit k: cell u + k of the row at d^2 >= r^2 from q (NaN is not), for n cells, n <= 64 a multiple
// of 4. The last eight may reach four cells past n (into the next row or the padding): their bits
// are set but stand for no cell, and the caller masks them off.
__attribute__((target("avx"))) inline std::uint64_t far_bits(const float* xs, const float* ys, const float* zs,
                                                             Index u, int n, __m256 q0, __m256 q1, __m256 q2,
                                                             __m256 r2) {
  std::uint64_t far = 0;
  for (int k = 0; k < n; k += 8) {
    const __m256 dx = _mm256_sub_ps(q0, _mm256_loadu_ps(xs + u + k));
    const __m256 dy = _mm256_sub_ps(q1, _mm256_loadu_ps(ys + u + k));
    const __m256 dz = _mm256_sub_ps(q2, _mm256_loadu_ps(zs + u + k));
    const __m256 d = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)), _mm256_mul_ps(dz, dz));
    far |= std::uint64_t(static_cast<unsigned>(_mm256_movemask_ps(_mm256_cmp_ps(d, r2, _CMP_GE_OQ)))) << k;
  }
  return far;
}

// Cells [u, u + n) of a row, n <= 64, whose bit k in `far` says cell u + k is far. A run starts or
// ends where a cell's state differs from the one before it (from the open run's, for the first):
// one step per change, in order, so starts and ends alternate.
__attribute__((target("avx"))) inline void step_runs(RunSums& acc, const std::array<double, 10>* row, Index& run,
                                                     Index u, int n, std::uint64_t far) {
  const std::uint64_t all = n >= 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << n) - 1;
  const std::uint64_t in = ~far & all;
  const std::uint64_t before = ((in << 1) | (run >= 0 ? 1u : 0u)) & all;
  for (std::uint64_t changes = in ^ before; changes != 0; changes &= changes - 1) {
    const Index k = u + __builtin_ctzll(changes);
    if (run < 0) {
      run = k;
    } else {
      add_run(acc, row, run, k);
      run = -1;
    }
  }
}

// Ranges holding w.columns() for rows v0 .. v0 + n - 1 of a bounded window, eight rows a step in
// float. The ellipse's centre is split into an integer, exact in float, and a fraction, so that a
// row's offset and a column's position lose no more than float's rounding of numbers their own
// size. That moves a half-width by at most about 6e-4 of the largest one and a range's ends by
// under 5e-4 px below 8192 px; the margin, 0.02 px and 1e-3 of the largest half-width, is wider
// than both. A window centred or reaching farther takes the double formula.
__attribute__((target("avx"))) void column_ranges(const detail::GridWindow& w, Index v0, Index n, Index* lo,
                                                  Index* hi) {
  if (!(std::abs(w.uq) < 4096.0 && std::abs(w.vq) < 4096.0 && w.fx * w.reach < 4096.0 &&
        w.reach / w.inv_fy < 4096.0)) {
    for (Index k = 0; k < n; ++k) w.columns(v0 + k, lo[k], hi[k]);
    return;
  }
  const double v_int = std::floor(w.vq), u_int = std::floor(w.uq);
  const __m256 v_frac = _mm256_set1_ps(float(w.vq - v_int)), u_frac = _mm256_set1_ps(float(w.uq - u_int));
  const __m256 u_base = _mm256_set1_ps(float(u_int)), inv_fy = _mm256_set1_ps(float(w.inv_fy));
  const __m256 reach2 = _mm256_set1_ps(float(w.reach2)), fx = _mm256_set1_ps(float(w.fx));
  const __m256 margin = _mm256_set1_ps(float(0.02 + 1e-3 * w.fx * w.reach));
  const __m256 lo_min = _mm256_setzero_ps(), lo_max = _mm256_set1_ps(float(w.width));
  const __m256 hi_min = _mm256_set1_ps(-1.0f), hi_max = _mm256_set1_ps(float(w.width - 1));
  const __m256 step = _mm256_setr_ps(0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f);
  Index k = 0;
  for (; k + 8 <= n; k += 8) {
    const __m256 row = _mm256_add_ps(_mm256_set1_ps(float(double(v0 + k) - v_int)), step);
    const __m256 a = _mm256_mul_ps(_mm256_sub_ps(row, v_frac), inv_fy);  // (v - vq) / fy
    const __m256 t = _mm256_sub_ps(reach2, _mm256_mul_ps(a, a));
    const __m256 half = _mm256_add_ps(_mm256_mul_ps(fx, _mm256_sqrt_ps(_mm256_max_ps(t, _mm256_setzero_ps()))), margin);
    const __m256 xl = _mm256_add_ps(_mm256_sub_ps(u_frac, half), u_base);
    const __m256 xh = _mm256_add_ps(_mm256_add_ps(u_frac, half), u_base);
    // ceil clamped to [0, width] and floor clamped to [-1, width - 1], as GridWindow::columns.
    __m256 l = _mm256_round_ps(xl, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);
    l = _mm256_blendv_ps(lo_min, l, _mm256_cmp_ps(xl, lo_min, _CMP_GT_OQ));
    l = _mm256_blendv_ps(l, lo_max, _mm256_cmp_ps(xl, lo_max, _CMP_GE_OQ));
    __m256 h = _mm256_round_ps(xh, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    h = _mm256_blendv_ps(hi_min, h, _mm256_cmp_ps(xh, hi_min, _CMP_GT_OQ));
    h = _mm256_blendv_ps(h, hi_max, _mm256_cmp_ps(xh, hi_max, _CMP_GE_OQ));
    static_assert(sizeof(Index) == 4, "eight 32-bit column indices a store");
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(lo + k), _mm256_cvttps_epi32(l));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(hi + k), _mm256_cvttps_epi32(h));
  }
  for (; k < n; ++k) w.columns(v0 + k, lo[k], hi[k]);
}

// One row's runs over cells [u, end), end - u a multiple of 4.
__attribute__((target("avx"))) inline void scan_row(RunSums& acc, const std::array<double, 10>* row,
                                                    const float* xs, const float* ys, const float* zs, Index u,
                                                    Index end, __m256 q0, __m256 q1, __m256 q2, __m256 r2) {
  Index run = -1;
  for (; u < end; u += 64) {  // 64 cells' bits at a time
    const int n = static_cast<int>(end - u < 64 ? end - u : 64);
    const std::uint64_t far = far_bits(xs, ys, zs, u, n, q0, q1, q2, r2);
    if (n == end - u && run < 0) {
      // The rest of the row in this mask and no run open (as a rule the whole row): when its cells
      // within the radius are none or one run, add it without stepping through the changes.
      const std::uint64_t in = ~far & (n >= 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << n) - 1);
      if (in == 0) return;
      const int first = __builtin_ctzll(in);
      const std::uint64_t tail = in >> first;
      if ((tail & (tail + 1)) == 0) {  // ones from `first` on, then zeros: one run
        add_run(acc, row, u + first, u + first + (64 - __builtin_clzll(tail)));
        return;
      }
    }
    step_runs(acc, row, run, u, n, far);
  }
  if (run >= 0) add_run(acc, row, run, end);
}

}  // namespace

__attribute__((target("avx"))) void grid_moments(const detail::GridCells<float>& g, const detail::GridWindow& w,
                                                 const float q[3], float r2, double sum[10]) {
  const __m256 q0 = _mm256_set1_ps(q[0]), q1 = _mm256_set1_ps(q[1]), q2 = _mm256_set1_ps(q[2]);
  const __m256 rr = _mm256_set1_ps(r2);
  const std::size_t stride = static_cast<std::size_t>(g.width) + 1;
  RunSums acc;
  for (__m128d& s : acc.s) s = _mm_setzero_pd();
  // The rows' column ranges a chunk at a time, ahead of the scans: their square roots then
  // overlap instead of each stalling its row.
  constexpr Index kChunk = 64;
  Index lo_of[kChunk], hi_of[kChunk];
  for (Index v0 = w.row_lo; v0 <= w.row_hi; v0 += kChunk) {
    const Index v1 = w.row_hi < v0 + kChunk - 1 ? w.row_hi : v0 + kChunk - 1;
    if (w.bounded) {
      column_ranges(w, v0, v1 - v0 + 1, lo_of, hi_of);
    } else {
      for (Index v = v0; v <= v1; ++v) w.columns(v, lo_of[v - v0], hi_of[v - v0]);
    }
    for (Index v = v0; v <= v1; ++v) {
      const Index lo = lo_of[v - v0], hi = hi_of[v - v0];
      if (lo > hi) continue;
      // Whole packs of four (the box's width is a multiple of 4).
      const std::size_t c0 = static_cast<std::size_t>(v) * static_cast<std::size_t>(g.width);
      scan_row(acc, g.prefix + static_cast<std::size_t>(v) * stride, g.x + c0, g.y + c0, g.z + c0, lo / 4 * 4,
               (hi | 3) + 1, q0, q1, q2, rr);
    }
  }
  for (int j = 0; j < 5; ++j) _mm_storeu_pd(sum + 2 * j, acc.s[j]);
}

}  // namespace x86
#endif

void grid_moments(const detail::GridCells<float>& g, const detail::GridWindow& w, const float q[3], float r2,
                  double sum[10]) {
#if SURFGRASP_GRID_AVX
  if (has(Isa::avx)) return x86::grid_moments(g, w, q, r2, sum);
#endif
  scalar::grid_moments(g, w, q, r2, sum);
}

}  // namespace surfgrasp::simd
