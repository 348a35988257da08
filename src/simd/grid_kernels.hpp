// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// The image grid's moment scan (ImageGrid::moments), as a kernel. Internal.
//
// Over the window's rows, the cells of each row's ellipse range split into runs of cells at
// d^2 < r^2 from the query (a NaN cell, outside the subset, never ends a run: it has nothing in
// the prefix sums); each run adds its prefix-sum difference to the ten sums (count, s, ss). The
// specification below scans cell by cell. The AVX version tests eight float cells at a time over
// each row's range widened to whole packs of four and computed in float with a margin: every cell
// it adds is NaN or at least the radius away, so it finds the same runs and adds the same
// differences (tests/simd/test_grid_kernels.cpp).

#include <array>
#include <cstddef>

#include "surfgrasp/core/image_grid.hpp"

namespace surfgrasp::simd {

namespace scalar {

inline void add_run(const std::array<double, 10>* row, Index a, Index b, double sum[10]) {
  const std::array<double, 10>& hi = row[b];
  const std::array<double, 10>& lo = row[a];
  for (int j = 0; j < 10; ++j) sum[j] += hi[j] - lo[j];
}

/// The ten sums of the cells within sqrt(r2) of q over window w.
template <class Scalar>
void grid_moments(const detail::GridCells<Scalar>& g, const detail::GridWindow& w, const Scalar q[3], Scalar r2,
                  double sum[10]) {
  for (int j = 0; j < 10; ++j) sum[j] = 0.0;
  const std::size_t stride = static_cast<std::size_t>(g.width) + 1;
  for (Index v = w.row_lo; v <= w.row_hi; ++v) {
    Index lo, hi;
    w.columns(v, lo, hi);
    const std::size_t c0 = static_cast<std::size_t>(v) * static_cast<std::size_t>(g.width);
    const std::array<double, 10>* row = g.prefix + static_cast<std::size_t>(v) * stride;
    Index run = -1;  // the open run's first cell
    for (Index u = lo; u <= hi; ++u) {
      const std::size_t c = c0 + static_cast<std::size_t>(u);
      const Scalar dx = q[0] - g.x[c], dy = q[1] - g.y[c], dz = q[2] - g.z[c];
      const bool far = dx * dx + dy * dy + dz * dz >= r2;  // false for NaN
      if (!far && run < 0) {
        run = u;
      } else if (far && run >= 0) {
        add_run(row, run, u, sum);
        run = -1;
      }
    }
    if (run >= 0) add_run(row, run, hi + 1, sum);
  }
}

}  // namespace scalar

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SURFGRASP_GRID_AVX 1
namespace x86 {
/// The same, eight float cells at a time (AVX); for the kernel tests.
void grid_moments(const detail::GridCells<float>& g, const detail::GridWindow& w, const float q[3], float r2,
                  double sum[10]);
}  // namespace x86
#else
#define SURFGRASP_GRID_AVX 0
#endif

/// The dispatching forms: AVX for float cells where the CPU has it, else the specification.
void grid_moments(const detail::GridCells<float>& g, const detail::GridWindow& w, const float q[3], float r2,
                  double sum[10]);
inline void grid_moments(const detail::GridCells<double>& g, const detail::GridWindow& w, const double q[3],
                         double r2, double sum[10]) {
  scalar::grid_moments(g, w, q, r2, sum);
}

}  // namespace surfgrasp::simd
