// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// Template bodies of features/principal_curvature.hpp.

#include <array>

#include <Eigen/Eigenvalues>

#include "surfgrasp/core/impl/visit_points.hpp"

namespace surfgrasp {

template <class Scalar>
PointStatus principal_curvature_at(const Vector3<Scalar>& q_in, const Vector3<Scalar>& nq_in,
                                   PointSpan<Scalar> points, PointSpan<Scalar> normals,
                                   Span<const Neighbor<Scalar>> nbrs,
                                   PrincipalCurvature<Scalar>& out) {
  const Scalar nan = constants::nan<Scalar>;
  out.pc1 = out.pc2 = out.k1 = out.k2 = nan;
  out.direction.setConstant(nan);
  if (!is_finite_point(q_in) || !is_finite_point(nq_in)) return PointStatus::invalid_point;
  const Eigen::Vector3d nq = nq_in.template cast<double>();
  const Eigen::Vector3d q = q_in.template cast<double>();

  // One pass in double. The projected normals p_j = n_j - (n_q . n_j) n_q have norm <= 1 and the
  // tangent offsets t_j are relative to the query (|t_j| <= the search radius), so the sums of
  // squares lose at most ~1e-16 absolute: no need for a second, centred pass.
  double ps0 = 0, ps1 = 0, ps2 = 0;                            // sum of p
  double p00 = 0, p01 = 0, p02 = 0, p11 = 0, p12 = 0, p22 = 0;  // sum of p p^T (upper)
  double ts0 = 0, ts1 = 0, ts2 = 0, tt = 0;                    // sum of t, sum of |t|^2
  const double n0 = nq(0), n1 = nq(1), n2 = nq(2);
  Index n = 0;
  for (const auto& nb : nbrs) {
    const auto nj = normals.col(nb.index);
    const auto pj = points.col(nb.index);
    if (!is_finite_point(nj) || !is_finite_point(pj)) continue;
    const double a0 = nj(0), a1 = nj(1), a2 = nj(2);
    const double an = a0 * n0 + a1 * n1 + a2 * n2;
    const double x = a0 - an * n0, y = a1 - an * n1, z = a2 - an * n2;
    ps0 += x;
    ps1 += y;
    ps2 += z;
    p00 += x * x;
    p01 += x * y;
    p02 += x * z;
    p11 += y * y;
    p12 += y * z;
    p22 += z * z;
    const double d0 = double(pj(0)) - q(0), d1 = double(pj(1)) - q(1), d2 = double(pj(2)) - q(2);
    const double dn = d0 * n0 + d1 * n1 + d2 * n2;
    const double u = d0 - dn * n0, v = d1 - dn * n1, w = d2 - dn * n2;
    ts0 += u;
    ts1 += v;
    ts2 += w;
    tt += u * u + v * v + w * w;
    ++n;
  }
  if (n < kMinCurvatureNeighbors) return PointStatus::too_few_neighbors;
  const double inv_n = 1.0 / static_cast<double>(n);
  Eigen::Matrix3d cov;
  cov << p00 - ps0 * ps0 * inv_n, p01 - ps0 * ps1 * inv_n, p02 - ps0 * ps2 * inv_n,  //
      0.0, p11 - ps1 * ps1 * inv_n, p12 - ps1 * ps2 * inv_n,                          //
      0.0, 0.0, p22 - ps2 * ps2 * inv_n;
  cov(1, 0) = cov(0, 1);
  cov(2, 0) = cov(0, 2);
  cov(2, 1) = cov(1, 2);
  const Eigen::Vector3d t_sum(ts0, ts1, ts2);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  const double pc1 = std::max(0.0, es.eigenvalues()(2)) * inv_n;
  const double pc2 = std::max(0.0, es.eigenvalues()(1)) * inv_n;
  out.pc1 = static_cast<Scalar>(pc1);
  out.pc2 = static_cast<Scalar>(pc2);
  out.direction = es.eigenvectors().col(2).normalized().template cast<Scalar>();
  // Mean per-axis variance of the tangent offsets (two tangent axes).
  const double sigma2 = 0.5 * (tt * inv_n - (t_sum * inv_n).squaredNorm());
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
                   static_cast<Index>(out.status.size()) == n);
  const auto mark_invalid = [&] {
    const Scalar nan = constants::nan<Scalar>;
    out.pc1.setConstant(nan);
    out.pc2.setConstant(nan);
    out.direction.setConstant(nan);
    out.k1.setConstant(nan);
    out.k2.setConstant(nan);
    for (auto& st : out.status) st = PointStatus::invalid_point;
  };
  return detail::visit_points(source, n, normals.cols() == n, exec, mark_invalid,
                              [&](detail::NeighborCursor<Source>& cur) {
                                return [&, pc = PrincipalCurvature<Scalar>{}](Index i) mutable {
                                  const Vector3<Scalar> p = points.col(i);
                                  const Span<const Neighbor<Scalar>> nbrs =
                                      is_finite_point(p) ? cur.get(i, p) : Span<const Neighbor<Scalar>>();
                                  const PointStatus st = principal_curvature_at(
                                      p, Vector3<Scalar>(normals.col(i)), points, normals, nbrs, pc);
                                  out.pc1(i) = pc.pc1;
                                  out.pc2(i) = pc.pc2;
                                  out.direction.col(i) = pc.direction;
                                  out.k1(i) = pc.k1;
                                  out.k2(i) = pc.k2;
                                  out.status[static_cast<std::size_t>(i)] = st;
                                  return st;
                                };
                              });
}

template <class Scalar, class Source>
PrincipalCurvatures<Scalar> estimate_principal_curvatures(PointSpan<Scalar> points,
                                                          PointSpan<Scalar> normals,
                                                          const Source& source) {
  PrincipalCurvatures<Scalar> r;
  const Index n = static_cast<Index>(points.cols());
  const Scalar nan = constants::nan<Scalar>;
  r.pc1.setConstant(n, nan);
  r.pc2.setConstant(n, nan);
  r.direction.setConstant(3, n, nan);
  r.k1.setConstant(n, nan);
  r.k2.setConstant(n, nan);
  r.status.assign(static_cast<std::size_t>(n), PointStatus::invalid_point);
  const BatchResult b = estimate_principal_curvatures(
      points, normals, source,
      PrincipalCurvatureOut<Scalar>{r.pc1, r.pc2, make_mutable_point_span(r.direction), r.k1, r.k2,
                                    Span<PointStatus>(r.status)});
  r.valid = b.valid;
  r.result = b.status;
  return r;
}

}  // namespace surfgrasp
