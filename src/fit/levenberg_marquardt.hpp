// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// Internal to the compiled fits: a small dense Levenberg-Marquardt and the covariance it implies.

#include <algorithm>
#include <limits>
#include <type_traits>
#include <vector>

#include <Eigen/Dense>

#include "surfgrasp/core/assert.hpp"
#include "surfgrasp/core/types.hpp"

namespace surfgrasp::fit_internal {

// The refinement rounds fit on an evenly strided subset of at most this many inliers (a sphere
// or a cylinder has 4-5 parameters, a box 6: a thousand points pin them to well under the
// noise), and the final fit runs on every inlier.
inline constexpr std::size_t kRoundPoints = 1000;
// A cylinder's rounds select their inliers among an evenly strided subset of at most this many
// candidates (about half of a cluster's points are on the side its view shows).
inline constexpr std::size_t kRoundCandidates = 2000;

inline const std::vector<Index>& strided_subset(const std::vector<Index>& in, std::size_t max,
                                                std::vector<Index>& buf) {
  if (in.size() <= max) return in;
  buf.clear();
  const double step = double(in.size()) / double(max);
  for (std::size_t k = 0; k < max; ++k) buf.push_back(in[static_cast<std::size_t>(double(k) * step)]);
  return buf;
}

// --- Levenberg-Marquardt over a residual functor ----------------------------------------------
// f(i, params, J) returns residual i and writes its Jacobian row; `apply` moves the model by a
// step of the minimal parameters (and enforces constraints). Returns the final sum of squares.
//
// `hold(model, k, s)` says whether parameter k of the model must stay where it is when the step
// would move it by s: a parameter at a bound, the step pushing it past (apply clamps it). The step
// is then solved again without that parameter, so the others move as they would with it fixed,
// instead of as if it had moved (which leaves LM creeping along the bound by steps it keeps
// shortening). The default holds nothing.
struct HoldNothing {
  template <class Model>
  bool operator()(const Model&, int, double) const { return false; }
};

// How the Jacobian's rows come, for the normal equations. AllColumns: f(model, i, J) writes all N
// entries. Columns<mask>: the same, and the columns outside the mask (bit k: column k) are zeros by
// construction (a cylinder along a given axis has no tilt), left out. SparseRows: f(model, i, J,
// cols, count) writes only the entries that can be nonzero, J[k] for column cols[k], k < count,
// in ascending column order (a box's row touches the yaw and one face; asserted). The terms left
// out are exact zeros for finite rows (a row with an infinite or NaN entry would put NaN in the
// dense sums' other entries, and leaves them 0 here), and every sum adds the same terms in the
// same order, so the sums are the dense ones bit for bit.
template <unsigned kMask>
struct Columns {
  static constexpr unsigned mask = kMask;
  static constexpr bool sparse = false;
};
using AllColumns = Columns<~0u>;
struct SparseRows {
  static constexpr unsigned mask = ~0u;
  static constexpr bool sparse = true;
};

// The iteration over a normal-equations functor: `evaluate(model, JtJ, Jtr)` writes the whole
// J^T J and J^T r of the model over its points and returns their sum of squares (a fit that sums
// them in bulk, several points at a time; levenberg_marquardt below sums a residual's rows).
template <int N, class Model, class Equations, class Apply, class Hold = HoldNothing>
double levenberg_marquardt_with(Model& m, Equations evaluate, Apply apply, Eigen::Matrix<double, N, N>& JtJ_out,
                                Hold hold = {}) {
  using Mat = Eigen::Matrix<double, N, N>;
  using Vec = Eigen::Matrix<double, N, 1>;
  // The step from `at` for the damped normal matrix A and gradient Jtr, its held parameters out.
  const auto solve = [&hold](const Model& at, const Mat& A, const Vec& Jtr) {
    static_cast<void>(hold);  // used by the held form only (if constexpr below)
    Vec step = A.ldlt().solve(-Jtr);
    if constexpr (!std::is_same<Hold, HoldNothing>::value) {
      Mat B = A;
      Vec g = -Jtr;
      bool held = false;
      for (int k = 0; k < N; ++k)
        if (step.allFinite() && hold(at, k, step(k))) {
          B.row(k).setZero();
          B.col(k).setZero();
          B(k, k) = 1.0;
          g(k) = 0.0;
          held = true;
        }
      if (held) step = B.ldlt().solve(g);
    }
    return step;
  };
  Mat JtJ;
  Vec Jtr;
  double ss = evaluate(m, JtJ, Jtr);
  double lambda = 1e-3;
  for (int it = 0; it < 50; ++it) {
    Mat A = JtJ;
    A.diagonal() *= (1.0 + lambda);
    A.diagonal().array() += 1e-12;
    const Vec step = solve(m, A, Jtr);
    if (!step.allFinite() || step.norm() < 1e-9) break;  // nothing left to move (m, rad)
    Model trial = m;
    apply(trial, step);
    Mat JtJ2;
    Vec Jtr2;
    const double ss2 = evaluate(trial, JtJ2, Jtr2);
    if (ss2 < ss) {
      m = trial;
      JtJ = JtJ2;
      Jtr = Jtr2;
      // Converged when the cost fell by under 1e-8 of itself, or when the next Gauss-Newton step
      // would lower it by less than that (its predicted decrease is -step.Jtr, no evaluation
      // needed): what is left to move is then under 3 % of the parameters' standard errors for
      // up to 1e5 points. Or when the step is below 1e-9 (m, rad).
      Mat G = JtJ;
      G.diagonal().array() += 1e-12;
      const Vec next = solve(m, G, Jtr);
      const bool converged = ss - ss2 < 1e-8 * ss || step.norm() < 1e-9 ||
                             (next.allFinite() && -next.dot(Jtr) < 1e-8 * ss2);
      ss = ss2;
      lambda = std::max(lambda * 0.3, 1e-9);
      if (converged) break;
    } else {
      // A step that changes the cost only at rounding level: at the minimum already.
      if (ss2 - ss <= 1e-12 * ss) break;
      lambda *= 10.0;
      if (lambda > 1e8) break;
    }
  }
  JtJ_out = JtJ;
  return ss;
}

template <int N, class Model, class Residual, class Apply, class Hold = HoldNothing, class Cols = AllColumns>
double levenberg_marquardt(Model& m, const std::vector<Index>& in, Residual f, Apply apply,
                           Eigen::Matrix<double, N, N>& JtJ_out, Hold hold = {}, Cols = {}) {
  using Mat = Eigen::Matrix<double, N, N>;
  using Vec = Eigen::Matrix<double, N, 1>;
  const auto evaluate = [&](const Model& mm, Mat& JtJ, Vec& Jtr) {
    JtJ.setZero();
    Jtr.setZero();
    double ss = 0.0;
    double J[N];
    // The upper triangle only (the same products, in the same order), mirrored at the end.
    for (const Index i : in) {
      double r;
      if constexpr (Cols::sparse) {
        int cols[N];
        int count = 0;
        r = f(mm, i, J, cols, count);
        SURFGRASP_ASSERT(count >= 0 && count <= N);
        for (int jb = 0; jb < count; ++jb) {
          SURFGRASP_ASSERT(cols[jb] >= 0 && cols[jb] < N && (jb == 0 || cols[jb] > cols[jb - 1]));  // ascending
          const int b = cols[jb];
          for (int ja = 0; ja <= jb; ++ja) JtJ(cols[ja], b) += J[ja] * J[jb];
          Jtr(b) += J[jb] * r;
        }
      } else {
        r = f(mm, i, J);
        for (int b = 0; b < N; ++b) {
          if (!((Cols::mask >> b) & 1u)) continue;  // known at compile time: the loops unroll without it
          for (int a = 0; a <= b; ++a)
            if ((Cols::mask >> a) & 1u) JtJ(a, b) += J[a] * J[b];
          Jtr(b) += J[b] * r;
        }
      }
      ss += r * r;
    }
    JtJ.template triangularView<Eigen::StrictlyLower>() = JtJ.transpose();
    return ss;
  };
  return levenberg_marquardt_with<N>(m, evaluate, apply, JtJ_out, hold);
}

// sigma^2 (J^T J)^+, sigma^2 = ss / (n - N). The pseudo-inverse from the symmetric
// eigendecomposition, eigenvalues below N * eps * the largest taken as 0 (a parameter held fixed
// has a zero row and column): fixed-size throughout, so nothing is allocated (Eigen's complete
// orthogonal decomposition allocates a temporary for a rank-deficient matrix).
template <int N>
Eigen::Matrix<double, N, N> covariance_from(const Eigen::Matrix<double, N, N>& JtJ, double ss, std::size_t n) {
  const double dof = double(n) > N ? double(n) - N : 1.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> es(JtJ);
  const Eigen::Matrix<double, N, 1>& lambda = es.eigenvalues();
  const double cut = double(N) * std::numeric_limits<double>::epsilon() * lambda.cwiseAbs().maxCoeff();
  Eigen::Matrix<double, N, 1> inv;
  for (int i = 0; i < N; ++i) inv(i) = lambda(i) > cut ? 1.0 / lambda(i) : 0.0;
  const Eigen::Matrix<double, N, N> cov = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  return cov * (ss / dof);
}

}  // namespace surfgrasp::fit_internal
