// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// Template bodies of features/principal_curvature.hpp.

#include <Eigen/Eigenvalues>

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
  Eigen::Vector3d p_sum = Eigen::Vector3d::Zero(), t_sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d pp = Eigen::Matrix3d::Zero();
  double tt = 0.0;
  Index n = 0;
  for (const auto& nb : nbrs) {
    const auto nj_s = normals.col(nb.index);
    const auto pj_s = points.col(nb.index);
    if (!is_finite_point(nj_s) || !is_finite_point(pj_s)) continue;
    const Eigen::Vector3d nj = nj_s.template cast<double>();
    const Eigen::Vector3d p = nj - nq.dot(nj) * nq;
    const Eigen::Vector3d d = pj_s.template cast<double>() - q;
    const Eigen::Vector3d t = d - nq.dot(d) * nq;
    p_sum += p;
    pp.template selfadjointView<Eigen::Lower>().rankUpdate(p);
    t_sum += t;
    tt += t.squaredNorm();
    ++n;
  }
  if (n < kMinCurvatureNeighbors) return PointStatus::too_few_neighbors;
  const double inv_n = 1.0 / static_cast<double>(n);
  Eigen::Matrix3d cov = pp.template selfadjointView<Eigen::Lower>();
  cov.noalias() -= (p_sum * inv_n) * p_sum.transpose();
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
                                          const Source& source, PrincipalCurvatureOut<Scalar> out) {
  detail::check_scalar<Scalar>();
  static_assert(detail::is_neighbor_source<Source>::value,
                "neighbour source: Neighborhoods, KnnSearch or RadiusSearch");
  const Index n = static_cast<Index>(points.cols());
  SURFGRASP_ASSERT(out.pc1.size() == n && out.pc2.size() == n && out.direction.cols() == n &&
                   out.k1.size() == n && out.k2.size() == n &&
                   static_cast<Index>(out.status.size()) == n);
  BatchResult res;
  detail::NeighborCursor<Source> cursor(source);
  if (!cursor.valid_for(n) || normals.cols() != n) {
    res.status = Status::invalid_argument;
    return res;
  }
  PrincipalCurvature<Scalar> pc;
  const Index visits = cursor.order_size(n);
  if (visits < n) {  // the cursor skips non-finite points: mark everything first
    const Scalar nan = constants::nan<Scalar>;
    out.pc1.setConstant(nan);
    out.pc2.setConstant(nan);
    out.direction.setConstant(nan);
    out.k1.setConstant(nan);
    out.k2.setConstant(nan);
    for (auto& st : out.status) st = PointStatus::invalid_point;
  }
  for (Index k = 0; k < visits; ++k) {
    const Index i = cursor.order_at(k);
    const Vector3<Scalar> p = points.col(i);
    const Span<const Neighbor<Scalar>> nbrs =
        is_finite_point(p) ? cursor.get(i, p) : Span<const Neighbor<Scalar>>();
    const PointStatus st =
        principal_curvature_at(p, Vector3<Scalar>(normals.col(i)), points, normals, nbrs, pc);
    out.pc1(i) = pc.pc1;
    out.pc2(i) = pc.pc2;
    out.direction.col(i) = pc.direction;
    out.k1(i) = pc.k1;
    out.k2(i) = pc.k2;
    out.status[static_cast<std::size_t>(i)] = st;
    res.valid += st == PointStatus::ok ? 1 : 0;
  }
  return res;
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
