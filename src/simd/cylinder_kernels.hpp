// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// The cylinder Levenberg-Marquardt's normal equations, four points at a time. Internal.
//
// The specification is the row loop of fit_detail::cylinder_normal_equations (src/fit/primitives.cpp):
// for each point, r and J of fit_detail::cylinder_residual, then J^T J's upper triangle, J^T r and
// r^2 summed point after point. The kernel computes the same expressions in each lane and adds
// the four points' terms to each entry in point order: the same sums (tests/fit/test_primitives.cpp
// compares them).

#include <cstddef>

namespace surfgrasp::simd {

/// Sums over rows: JtJ's upper triangle (i <= j), Jtr, the sum of r^2.
struct CylinderRowSums {
  double JtJ[5][5];
  double Jtr[5];
  double ss;
};

/// Over the first n - n % 4 points of `cols` (x, y, z as three columns of n), the sums of the
/// cylinder {px, py, pz, ax, ay, az, radius} in the basis e1, e2 of its perturbation (with
/// `fixed_axis`, J2 = J3 = 0). Returns the points done: 0 where the CPU has no AVX, and `out`
/// is then untouched.
std::size_t cylinder_rows(const double cylinder[7], const double e1[3], const double e2[3], const double* cols,
                          std::size_t n, bool fixed_axis, CylinderRowSums& out);

}  // namespace surfgrasp::simd
