// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "support/catch.hpp"

#include <limits>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "surfgrasp/core/impl/smallest_eigen.hpp"

using surfgrasp::detail::smallest_eigen_psd;
using surfgrasp::detail::SmallestEigen;

namespace {
// R diag(l) R^T for a random rotation R.
Eigen::Matrix3d with_spectrum(std::mt19937_64& rng, const Eigen::Vector3d& l) {
  std::normal_distribution<double> g;
  const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
  const Eigen::Matrix3d r = q.toRotationMatrix();
  const Eigen::Matrix3d a = r * l.asDiagonal() * r.transpose();
  return 0.5 * (a + a.transpose());
}
}  // namespace

TEST_CASE("smallest eigenpair: the closed form's, to rounding, on surface-like spectra", "[eigen]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int solved = 0;
  for (int k = 0; k < 4000; ++k) {
    // A patch of a surface: lambda_2 >= lambda_1 well above lambda_0 (noise across the surface,
    // curvature); the scale spans millimetres to metres.
    const double scale = std::pow(10.0, -8.0 + 8.0 * u(rng));
    const double l2 = scale * (0.5 + u(rng));
    const double l1 = l2 * (0.05 + 0.95 * u(rng));
    const double l0 = l1 * std::pow(10.0, -12.0 * u(rng)) * 0.9;
    const Eigen::Matrix3d a = with_spectrum(rng, Eigen::Vector3d(l0, l1, l2));
    SmallestEigen se;
    if (!smallest_eigen_psd(a, se)) continue;  // (lambda_1 - lambda_0 under 1e-3 of the trace)
    ++solved;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(a);
    const Eigen::Vector3d ref = es.eigenvectors().col(0).normalized();
    const double tr = a.trace();
    INFO("spectrum " << l0 << " " << l1 << " " << l2);
    REQUIRE(se.vector.norm() == Approx(1.0).margin(1e-14));
    CHECK(se.vector.cross(ref).norm() < 1e-11);                            // the same line
    CHECK(std::abs(se.lambda(0) - es.eigenvalues()(0)) < 1e-13 * tr);      // the curvature's numerator
    CHECK(std::abs(se.lambda(1) - es.eigenvalues()(1)) < 1e-12 * tr);
    CHECK(std::abs(se.lambda(2) - es.eigenvalues()(2)) < 1e-12 * tr);
    CHECK((a * se.vector - se.lambda(0) * se.vector).norm() < 1e-13 * tr);  // an eigenpair of a
  }
  CHECK(solved > 3900);  // the fast path is the common one
}

TEST_CASE("smallest eigenpair: ill-conditioned input is left to the general solver", "[eigen]") {
  std::mt19937_64 rng(5);
  SmallestEigen se;
  // Close lowest pair (a line-like or isotropic blob: the vector is ill-defined).
  CHECK_FALSE(smallest_eigen_psd(with_spectrum(rng, Eigen::Vector3d(0.3, 0.30001, 0.4)), se));
  // Rank one (collinear neighbours) and rank zero.
  CHECK_FALSE(smallest_eigen_psd(with_spectrum(rng, Eigen::Vector3d(0.0, 0.0, 1.0)), se));
  CHECK_FALSE(smallest_eigen_psd(Eigen::Matrix3d::Zero(), se));
  // Not positive semi-definite, not finite.
  CHECK_FALSE(smallest_eigen_psd(-Eigen::Matrix3d::Identity(), se));
  Eigen::Matrix3d nan = Eigen::Matrix3d::Identity();
  nan(0, 1) = nan(1, 0) = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(smallest_eigen_psd(nan, se));
  // Repeated largest pair (a disc of points): solved, lambda_0 isolated.
  REQUIRE(smallest_eigen_psd(with_spectrum(rng, Eigen::Vector3d(1e-6, 0.5, 0.5)), se));
  CHECK(se.lambda(0) == Approx(1e-6).epsilon(1e-8));
}

TEST_CASE("smallest eigenpair: a plane's covariance gives its normal, rounding far below zero", "[eigen]") {
  // A flat patch: lambda_0 is rounding (slightly negative at times); the normal is the plane's.
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-0.02, 0.02);
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.5, 0.8).normalized();
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    const int count = 200;
    for (int k = 0; k < count; ++k) {
      const Eigen::Vector3d p = u(rng) * e1 + u(rng) * e2;
      s += p * p.transpose();
      m += p;
    }
    m /= count;
    const Eigen::Matrix3d cov = s / count - m * m.transpose();
    SmallestEigen se;
    REQUIRE(smallest_eigen_psd(cov, se));
    CHECK(se.vector.cross(n).norm() < 1e-12);
    CHECK(std::abs(se.lambda(0)) < 1e-15 * cov.trace());
  }
}
