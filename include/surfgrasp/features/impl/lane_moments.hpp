// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// The moments the per-point estimators sum over a neighbourhood: of three columns of doubles
// (x, y, z), the sums and the sums of the pairwise products, two entries a step in double lanes
// (SSE2 on x86-64, NEON on aarch64), so the sums take half the instructions of a scalar loop.

#include <cstddef>

#include <Eigen/Core>

namespace surfgrasp::detail {

struct LaneMoments {
  using Lanes = Eigen::Array2d;
  Lanes s0 = Lanes::Zero(), s1 = Lanes::Zero(), s2 = Lanes::Zero();
  Lanes c00 = Lanes::Zero(), c01 = Lanes::Zero(), c02 = Lanes::Zero();
  Lanes c11 = Lanes::Zero(), c12 = Lanes::Zero(), c22 = Lanes::Zero();

  // Adds entries [0, m) of the columns: 16-byte aligned, m even (pad with a zero entry, which adds
  // nothing).
  void add(const double* x, const double* y, const double* z, std::size_t m) {
    using Load = Eigen::Map<const Lanes, Eigen::Aligned16>;
    Lanes a0 = s0, a1 = s1, a2 = s2, p00 = c00, p01 = c01, p02 = c02, p11 = c11, p12 = c12, p22 = c22;
    for (std::size_t k = 0; k < m; k += 2) {
      const Lanes u = Load(x + k), v = Load(y + k), w = Load(z + k);
      a0 += u;
      a1 += v;
      a2 += w;
      p00 += u * u;
      p01 += u * v;
      p02 += u * w;
      p11 += v * v;
      p12 += v * w;
      p22 += w * w;
    }
    s0 = a0, s1 = a1, s2 = a2, c00 = p00, c01 = p01, c02 = p02, c11 = p11, c12 = p12, c22 = p22;
  }
  // Sum of (x, y, z).
  Eigen::Vector3d sum() const { return Eigen::Vector3d(s0.sum(), s1.sum(), s2.sum()); }
  // Sum of (x, y, z) (x, y, z)^T.
  Eigen::Matrix3d products() const {
    Eigen::Matrix3d m;
    m << c00.sum(), c01.sum(), c02.sum(),  //
        c01.sum(), c11.sum(), c12.sum(),   //
        c02.sum(), c12.sum(), c22.sum();
    return m;
  }
};

}  // namespace surfgrasp::detail
