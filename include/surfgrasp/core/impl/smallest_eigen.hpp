// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// The smallest eigenvalue of a symmetric positive semi-definite 3x3 matrix and its eigenvector,
// without trigonometry: Halley's method on the characteristic polynomial from 0, then the
// eigenvector as the longest cross product of two rows of A - lambda_0 I. A surface patch's
// covariance has a small, well separated lambda_0, where this converges in a few steps; the
// cases it does not resolve well (lambda_0 close to lambda_1, a rank-one matrix, no
// convergence) are reported, and the caller takes the general solver (docs/features.md).

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()

namespace surfgrasp::detail {

struct SmallestEigen {
  Eigen::Vector3d vector = Eigen::Vector3d::Zero();  ///< unit eigenvector of lambda(0)
  Eigen::Vector3d lambda = Eigen::Vector3d::Zero();  ///< eigenvalues, ascending (lambda(1), lambda(2) from the deflated quadratic)
};

/// @return false when the matrix is outside the well-conditioned case: a trace that is not
/// positive and finite, lambda_1 - lambda_0 under 1e-3 of the trace, c1 (the sum of the three
/// pairwise products of the eigenvalues) under 1e-6 of the trace squared, or no convergence.
/// `out` is then unspecified. The eigenvector's error grows as the gap closes: ~1e-12 rad at a
/// gap of 1e-2 of the trace, ~1e-10 rad at the 1e-3 limit.
inline bool smallest_eigen_psd(const Eigen::Matrix3d& a, SmallestEigen& out) {
  const double trace = a(0, 0) + a(1, 1) + a(2, 2);
  if (!(trace > 0.0) || !std::isfinite(trace)) return false;
  // Scaled to unit trace: the eigenvalues then lie in [0, 1] (up to rounding) and sum to 1.
  const double s = 1.0 / trace;
  const double x00 = a(0, 0) * s, x11 = a(1, 1) * s, x22 = a(2, 2) * s;
  const double x01 = a(0, 1) * s, x02 = a(0, 2) * s, x12 = a(1, 2) * s;
  // det(lambda I - X) = lambda^3 - c2 lambda^2 + c1 lambda - c0.
  const double m00 = x11 * x22 - x12 * x12, m11 = x00 * x22 - x02 * x02, m22 = x00 * x11 - x01 * x01;
  const double c2 = x00 + x11 + x22;
  const double c1 = m00 + m11 + m22;
  const double c0 = x00 * m00 - x01 * (x01 * x22 - x12 * x02) + x02 * (x01 * x12 - x11 * x02);
  // c1 >= lambda_1 lambda_2 and lambda_2 <= 1: a small c1 means a nearly rank-one matrix.
  if (!(c1 > 1e-6)) return false;
  // For lambda at most lambda_0 (<= c2 / 3) the polynomial is concave and increasing: from 0 (a
  // lower bound, or just above lambda_0 when rounding made it slightly negative) Halley's steps
  // climb to it, converging cubically. A step whose square, times the curvature of the
  // polynomial over twice its slope (what is left after a Newton step), is below 4e-16 of
  // lambda (or 1e-17 of the trace) is the last one. Had a step passed lambda_0 and settled on
  // lambda_1, the deflated pair below would hold lambda_0, under it: rejected.
  double lam = 0.0;
  bool converged = false;
  for (int it = 0; it < 40; ++it) {
    const double p = ((lam - c2) * lam + c1) * lam - c0;
    const double dp = (3.0 * lam - 2.0 * c2) * lam + c1;
    if (!(dp > 0.0)) return false;
    const double d2p = 6.0 * lam - 2.0 * c2;
    const double step = 2.0 * p * dp / (2.0 * dp * dp - p * d2p);  // Halley's
    lam -= step;
    if (0.5 * std::abs(d2p) / dp * step * step <= 1e-17 + 4e-16 * std::abs(lam)) {
      converged = true;
      break;
    }
  }
  if (!converged) return false;
  // The other two: lambda_1 + lambda_2 = c2 - lambda_0, lambda_1 lambda_2 = c1 - lambda_0 (c2 - lambda_0).
  const double sum = c2 - lam;
  const double prod = c1 - lam * sum;
  const double disc = std::sqrt(std::max(0.0, sum * sum - 4.0 * prod));
  const double l2 = 0.5 * (sum + disc);
  const double l1 = l2 > 0.0 ? prod / l2 : 0.0;
  if (!(l1 - lam > 1e-3)) return false;
  // Rows of X - lambda_0 I span the plane orthogonal to the eigenvector: the longest of the three
  // cross products is the best conditioned.
  const Eigen::Vector3d r0(x00 - lam, x01, x02), r1(x01, x11 - lam, x12), r2(x02, x12, x22 - lam);
  const Eigen::Vector3d v01 = r0.cross(r1), v02 = r0.cross(r2), v12 = r1.cross(r2);
  const double n01 = v01.squaredNorm(), n02 = v02.squaredNorm(), n12 = v12.squaredNorm();
  const Eigen::Vector3d& v = n01 >= n02 ? (n01 >= n12 ? v01 : v12) : (n02 >= n12 ? v02 : v12);
  const double len2 = std::max({n01, n02, n12});
  if (!(len2 > 0.0) || !std::isfinite(len2)) return false;
  out.vector = v / std::sqrt(len2);
  out.lambda = Eigen::Vector3d(lam, l1, l2) * trace;
  return true;
}

}  // namespace surfgrasp::detail
