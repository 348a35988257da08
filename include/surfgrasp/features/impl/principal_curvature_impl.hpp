// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// Template bodies of features/principal_curvature.hpp.

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Geometry>

#include "surfgrasp/core/impl/visit_points.hpp"
#include "surfgrasp/features/impl/lane_moments.hpp"

namespace surfgrasp {

namespace detail {

// Neighbours are gathered this many at a time into double arrays on the stack (the per-point
// math then runs on contiguous, aligned lanes; no workspace, no heap).
inline constexpr std::size_t kCurvatureChunk = 128;

// The two eigenvalues (descending) of the symmetric 2x2 [[a, b], [b, c]] and the unit eigenvector
// (x, y) of the larger, without trigonometry. An isotropic matrix gives (1, 0).
inline void symmetric_eigen_2x2(double a, double b, double c, double& hi, double& lo, double& x, double& y) {
  const double half = 0.5 * (a + c);
  const double disc = std::hypot(0.5 * (a - c), b);
  hi = half + disc;
  lo = half - disc;
  // (b, hi - a) and (hi - c, b) both solve (M - hi I) v = 0; take the longer (the stabler).
  double u = b, v = hi - a;
  if (std::abs(hi - c) > std::abs(v)) {
    u = hi - c;
    v = b;
  }
  const double len = std::hypot(u, v);
  if (!(len > 0.0)) {
    x = 1.0;
    y = 0.0;
    return;
  }
  x = u / len;
  y = v / len;
}

}  // namespace detail

template <class Scalar>
PointStatus principal_curvature_at(const Vector3<Scalar>& q_in, const Vector3<Scalar>& nq_in,
                                   PointSpan<Scalar> points, PointSpan<Scalar> normals,
                                   Span<const Neighbor<Scalar>> nbrs,
                                   PrincipalCurvature<Scalar>& out) {
  const Scalar nan = constants::nan<Scalar>;
  out.pc1 = out.pc2 = out.k1 = out.k2 = nan;
  out.direction.setConstant(nan);
  if (!is_valid_point(q_in) || !is_finite_point(nq_in)) return PointStatus::invalid_point;
  const Eigen::Vector3d q = q_in.template cast<double>();
  const double nq_len = nq_in.template cast<double>().norm();
  if (!(nq_len > 0.0)) return PointStatus::invalid_point;
  const Eigen::Vector3d nq = nq_in.template cast<double>() / nq_len;
  // The tangent plane's basis: the projection I - n n^T is E E^T with E = [e1 e2].
  const Eigen::Vector3d e1 = nq.unitOrthogonal();
  const Eigen::Vector3d e2 = nq.cross(e1);

  // The projection is the same for every neighbour, so the sums run over the raw normals a_j and
  // offsets d_j = p_j - q and are projected once at the end:
  //   Cov(E^T a_j) = E^T Cov(a_j) E,   sum E^T d_j = E^T sum d_j,
  //   sum |E^T d_j|^2 = sum |d_j|^2 - sum (n . d_j)^2.
  // The normals enter as b_j = a_j - n (the covariance does not see the shift), so the sums stay
  // small where the surface is flat; the offsets are within the search radius. All in double, two
  // neighbours a step (SSE2 / NEON lanes): ~1e-16 absolute.
  using Lanes = Eigen::Array2d;
  using Load = Eigen::Map<const Lanes, Eigen::Aligned16>;
  detail::LaneMoments normal_sums;  // of b and of b b^T
  Lanes sd0 = Lanes::Zero(), sd1 = Lanes::Zero(), sd2 = Lanes::Zero();  // sum of d
  Lanes dd = Lanes::Zero(), dn2 = Lanes::Zero();                        // sum |d|^2, sum (n.d)^2
  const Lanes n0 = Lanes::Constant(nq(0)), n1 = Lanes::Constant(nq(1)), n2 = Lanes::Constant(nq(2));
  constexpr std::size_t kChunk = detail::kCurvatureChunk;
  alignas(16) double bx[kChunk + 2], by[kChunk + 2], bz[kChunk + 2];
  alignas(16) double dx[kChunk + 2], dy[kChunk + 2], dz[kChunk + 2];
  Index n = 0;
  for (std::size_t begin = 0; begin < nbrs.size(); begin += kChunk) {
    const std::size_t end = std::min(nbrs.size(), begin + kChunk);
    // Gather: every neighbour is written, and kept (m advances) only when its point and normal
    // are finite.
    std::size_t m = 0;
    for (std::size_t k = begin; k < end; ++k) {
      const Index j = nbrs[k].index;
      const auto nj = normals.col(j);
      const auto pj = points.col(j);
      bx[m] = double(nj(0)) - nq(0);
      by[m] = double(nj(1)) - nq(1);
      bz[m] = double(nj(2)) - nq(2);
      dx[m] = double(pj(0)) - q(0);
      dy[m] = double(pj(1)) - q(1);
      dz[m] = double(pj(2)) - q(2);
      m += std::isfinite(bx[m] + by[m] + bz[m] + dx[m] + dy[m] + dz[m]) ? 1 : 0;
    }
    n += static_cast<Index>(m);
    if (m % 2 != 0) {  // a zero neighbour adds nothing to any sum
      bx[m] = by[m] = bz[m] = dx[m] = dy[m] = dz[m] = 0.0;
      ++m;
    }
    normal_sums.add(bx, by, bz, m);
    for (std::size_t k = 0; k < m; k += 2) {
      const Lanes x = Load(dx + k), y = Load(dy + k), z = Load(dz + k);
      sd0 += x;
      sd1 += y;
      sd2 += z;
      dd += x * x + y * y + z * z;
      const Lanes dn = x * n0 + y * n1 + z * n2;
      dn2 += dn * dn;
    }
  }
  if (n < kMinCurvatureNeighbors) return PointStatus::too_few_neighbors;
  const double inv_n = 1.0 / static_cast<double>(n);
  const Eigen::Vector3d b_sum = normal_sums.sum();
  Eigen::Matrix3d cov_b = normal_sums.products();
  cov_b.noalias() -= (b_sum * inv_n) * b_sum.transpose();
  // The projected normals' covariance in the tangent basis: eigenvalues pc1 >= pc2 (the third,
  // along n, is zero) and the direction of pc1.
  const Eigen::Vector3d c1 = cov_b * e1, c2 = cov_b * e2;
  double hi, lo, x, y;
  detail::symmetric_eigen_2x2(e1.dot(c1), e1.dot(c2), e2.dot(c2), hi, lo, x, y);
  const double pc1 = std::max(0.0, hi) * inv_n;
  const double pc2 = std::max(0.0, lo) * inv_n;
  out.pc1 = static_cast<Scalar>(pc1);
  out.pc2 = static_cast<Scalar>(pc2);
  out.direction = (x * e1 + y * e2).template cast<Scalar>();
  // Mean per-axis variance of the tangent offsets (two tangent axes).
  const Eigen::Vector3d d_mean = Eigen::Vector3d(sd0.sum(), sd1.sum(), sd2.sum()) * inv_n;
  const double t1 = e1.dot(d_mean), t2 = e2.dot(d_mean);
  const double sigma2 = 0.5 * ((dd.sum() - dn2.sum()) * inv_n - (t1 * t1 + t2 * t2));
  if (!(sigma2 > 0.0)) return PointStatus::degenerate;
  out.k1 = static_cast<Scalar>(std::sqrt(pc1 / sigma2));
  out.k2 = static_cast<Scalar>(std::sqrt(pc2 / sigma2));
  return PointStatus::ok;
}

template <class Scalar, class Source>
BatchResult estimate_principal_curvatures(PointSpan<Scalar> points, PointSpan<Scalar> normals,
                                          const Source& source, PrincipalCurvatureOut<Scalar> out,
                                          const Execution& exec) {
  detail::check_scalar<Scalar>();
  static_assert(detail::is_neighbor_source<Source>::value,
                "neighbour source: Neighborhoods, KnnSearch, RadiusSearch or GridRadiusSearch");
  const Index n = static_cast<Index>(points.cols());
  SURFGRASP_ASSERT(out.pc1.size() == n && out.pc2.size() == n && out.direction.cols() == n &&
                   out.k1.size() == n && out.k2.size() == n &&
                   static_cast<Index>(out.point_status.size()) == n);
  const auto mark_invalid = [&] {
    const Scalar nan = constants::nan<Scalar>;
    out.pc1.setConstant(nan);
    out.pc2.setConstant(nan);
    out.direction.setConstant(nan);
    out.k1.setConstant(nan);
    out.k2.setConstant(nan);
    for (auto& st : out.point_status) st = PointStatus::invalid_point;
  };
  return detail::visit_points(source, n, normals.cols() == n, exec, mark_invalid,
                              [&](detail::NeighborCursor<Source>& cur) {
                                return [&, pc = PrincipalCurvature<Scalar>{}](Index i) mutable {
                                  const Vector3<Scalar> p = points.col(i);
                                  const Span<const Neighbor<Scalar>> nbrs =
                                      is_valid_point(p) ? cur.get(i, p) : Span<const Neighbor<Scalar>>();
                                  const PointStatus st = principal_curvature_at(
                                      p, Vector3<Scalar>(normals.col(i)), points, normals, nbrs, pc);
                                  out.pc1(i) = pc.pc1;
                                  out.pc2(i) = pc.pc2;
                                  out.direction.col(i) = pc.direction;
                                  out.k1(i) = pc.k1;
                                  out.k2(i) = pc.k2;
                                  out.point_status[static_cast<std::size_t>(i)] = st;
                                  return st;
                                };
                              });
}

template <class Scalar, class Source>
PrincipalCurvatures<Scalar> estimate_principal_curvatures(PointSpan<Scalar> points,
                                                          PointSpan<Scalar> normals,
                                                          const Source& source, const Execution& exec) {
  PrincipalCurvatures<Scalar> r;
  const Index n = static_cast<Index>(points.cols());
  const Scalar nan = constants::nan<Scalar>;
  r.pc1.setConstant(n, nan);
  r.pc2.setConstant(n, nan);
  r.direction.setConstant(3, n, nan);
  r.k1.setConstant(n, nan);
  r.k2.setConstant(n, nan);
  r.point_status.assign(static_cast<std::size_t>(n), PointStatus::invalid_point);
  const BatchResult b = estimate_principal_curvatures(
      points, normals, source,
      PrincipalCurvatureOut<Scalar>{r.pc1, r.pc2, make_mutable_point_span(r.direction), r.k1, r.k2,
                                    Span<PointStatus>(r.point_status)},
      exec);
  r.valid = b.valid;
  r.status = b.status;
  return r;
}

}  // namespace surfgrasp
