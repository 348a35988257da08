// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "cylinder_kernels.hpp"

#include "cpu.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define SURFGRASP_CYLINDER_AVX 1
#else
#define SURFGRASP_CYLINDER_AVX 0
#endif

namespace surfgrasp::simd {

#if SURFGRASP_CYLINDER_AVX
namespace {

// Four points at a time: each lane computes cylinder_residual's expressions (q = p - point,
// qd = q . axis, w = q - qd axis, rho = |w|, u = w / rho or 0, J = (-u.e1, -u.e2, -qd u.e1,
// -qd u.e2, -1), r = rho - radius), the dot products left to right. Then each point's row goes
// into the sums in turn: sum[a] lane b is J^T J (a, b) for a, b < 4, sum[4] the radius' column,
// sum[5] J^T r's first four entries, sum[6] (J4 J4, J4 r, r r, 0).
__attribute__((target("avx"))) std::size_t rows_avx(const double cyl[7], const double e1[3], const double e2[3],
                                                    const double* x, std::size_t n, bool fixed_axis,
                                                    CylinderRowSums& out) {
  const __m256d cx = _mm256_set1_pd(cyl[0]), cy = _mm256_set1_pd(cyl[1]), cz = _mm256_set1_pd(cyl[2]);
  const __m256d ax = _mm256_set1_pd(cyl[3]), ay = _mm256_set1_pd(cyl[4]), az = _mm256_set1_pd(cyl[5]);
  const __m256d radius = _mm256_set1_pd(cyl[6]), minus_one = _mm256_set1_pd(-1.0);
  const __m256d f0 = _mm256_set1_pd(e1[0]), f1 = _mm256_set1_pd(e1[1]), f2 = _mm256_set1_pd(e1[2]);
  const __m256d g0 = _mm256_set1_pd(e2[0]), g1 = _mm256_set1_pd(e2[1]), g2 = _mm256_set1_pd(e2[2]);
  const __m256d zero = _mm256_setzero_pd();
  __m256d sum[7];
  for (__m256d& s : sum) s = zero;
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const __m256d qx = _mm256_sub_pd(_mm256_loadu_pd(x + k), cx);
    const __m256d qy = _mm256_sub_pd(_mm256_loadu_pd(x + n + k), cy);
    const __m256d qz = _mm256_sub_pd(_mm256_loadu_pd(x + 2 * n + k), cz);
    const __m256d qd = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(qx, ax), _mm256_mul_pd(qy, ay)), _mm256_mul_pd(qz, az));
    const __m256d wx = _mm256_sub_pd(qx, _mm256_mul_pd(qd, ax));
    const __m256d wy = _mm256_sub_pd(qy, _mm256_mul_pd(qd, ay));
    const __m256d wz = _mm256_sub_pd(qz, _mm256_mul_pd(qd, az));
    const __m256d rho =
        _mm256_sqrt_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(wx, wx), _mm256_mul_pd(wy, wy)), _mm256_mul_pd(wz, wz)));
    const __m256d pos = _mm256_cmp_pd(rho, zero, _CMP_GT_OQ);  // else u = 0 (rho 0 or NaN)
    const __m256d ux = _mm256_and_pd(_mm256_div_pd(wx, rho), pos);
    const __m256d uy = _mm256_and_pd(_mm256_div_pd(wy, rho), pos);
    const __m256d uz = _mm256_and_pd(_mm256_div_pd(wz, rho), pos);
    const __m256d d1 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(ux, f0), _mm256_mul_pd(uy, f1)), _mm256_mul_pd(uz, f2));
    const __m256d d2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(ux, g0), _mm256_mul_pd(uy, g1)), _mm256_mul_pd(uz, g2));
    const __m256d nqd = _mm256_sub_pd(zero, qd);
    double J[4][4], r[4];  // J[a][point]
    _mm256_storeu_pd(J[0], _mm256_sub_pd(zero, d1));
    _mm256_storeu_pd(J[1], _mm256_sub_pd(zero, d2));
    _mm256_storeu_pd(J[2], fixed_axis ? zero : _mm256_mul_pd(nqd, d1));
    _mm256_storeu_pd(J[3], fixed_axis ? zero : _mm256_mul_pd(nqd, d2));
    _mm256_storeu_pd(r, _mm256_sub_pd(rho, radius));
    for (int p = 0; p < 4; ++p) {
      const __m256d row = _mm256_setr_pd(J[0][p], J[1][p], J[2][p], J[3][p]);
      for (int a = 0; a < 4; ++a) sum[a] = _mm256_add_pd(sum[a], _mm256_mul_pd(_mm256_set1_pd(J[a][p]), row));
      sum[4] = _mm256_add_pd(sum[4], _mm256_mul_pd(row, minus_one));
      sum[5] = _mm256_add_pd(sum[5], _mm256_mul_pd(row, _mm256_set1_pd(r[p])));
      sum[6] = _mm256_add_pd(sum[6], _mm256_mul_pd(_mm256_setr_pd(-1.0, -1.0, r[p], 0.0), _mm256_setr_pd(-1.0, r[p], r[p], 0.0)));
    }
  }
  double acc[7][4];
  for (int e = 0; e < 7; ++e) _mm256_storeu_pd(acc[e], sum[e]);
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i <= j; ++i) out.JtJ[i][j] = acc[i][j];
    out.JtJ[j][4] = acc[4][j];
    out.Jtr[j] = acc[5][j];
  }
  out.JtJ[4][4] = acc[6][0];
  out.Jtr[4] = acc[6][1];
  out.ss = acc[6][2];
  return k;
}

}  // namespace
#endif

std::size_t cylinder_rows(const double cylinder[7], const double e1[3], const double e2[3], const double* cols,
                          std::size_t n, bool fixed_axis, CylinderRowSums& out) {
#if SURFGRASP_CYLINDER_AVX
  if (n >= 4 && has(Isa::avx)) return rows_avx(cylinder, e1, e2, cols, n, fixed_axis, out);
#endif
  (void)cylinder, (void)e1, (void)e2, (void)cols, (void)n, (void)fixed_axis, (void)out;
  return 0;
}

}  // namespace surfgrasp::simd
