// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// Template bodies of features/normals.hpp.

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "surfgrasp/core/impl/smallest_eigen.hpp"
#include "surfgrasp/core/impl/visit_points.hpp"
#include "surfgrasp/features/impl/lane_moments.hpp"

namespace surfgrasp {
namespace detail {

// Neighbours are gathered this many at a time into double arrays on the stack.
inline constexpr std::size_t kNormalChunk = 128;

// 1/N covariance of the finite neighbours, in double, in one pass over the offsets from the
// first finite neighbour (or from `at` when there is none), two neighbours a step (LaneMoments).
// The offsets are within the neighbourhood's extent, so the sums lose ~1e-16 of its square
// wherever the cloud is (one-pass sums of the raw coordinates would lose everything a few metres
// from the origin). Returns the number of finite neighbours used.
template <class Scalar>
Index neighborhood_covariance(PointSpan<Scalar> points, Span<const Neighbor<Scalar>> nbrs,
                              const Vector3<Scalar>& at, Eigen::Matrix3d& cov) {
  Eigen::Vector3d o = at.template cast<double>();
  for (const auto& nb : nbrs) {
    const auto p = points.col(nb.index);
    if (is_valid_point(p)) {
      o = p.template cast<double>();
      break;
    }
  }
  LaneMoments sums;  // of d and of d d^T
  alignas(16) double dx[kNormalChunk + 2], dy[kNormalChunk + 2], dz[kNormalChunk + 2];
  Index n = 0;
  for (std::size_t begin = 0; begin < nbrs.size(); begin += kNormalChunk) {
    const std::size_t end = std::min(nbrs.size(), begin + kNormalChunk);
    std::size_t m = 0;  // every neighbour is written, kept only when finite
    for (std::size_t k = begin; k < end; ++k) {
      const auto p = points.col(nbrs[k].index);
      dx[m] = double(p(0)) - o(0);
      dy[m] = double(p(1)) - o(1);
      dz[m] = double(p(2)) - o(2);
      m += std::isfinite(dx[m] + dy[m] + dz[m]) ? 1 : 0;
    }
    n += static_cast<Index>(m);
    if (m % 2 != 0) {  // a zero offset adds nothing
      dx[m] = dy[m] = dz[m] = 0.0;
      ++m;
    }
    sums.add(dx, dy, dz, m);
  }
  cov.setZero();
  if (n == 0) return 0;
  const double inv_n = 1.0 / static_cast<double>(n);
  const Eigen::Vector3d mean = sums.sum() * inv_n;
  cov = sums.products() * inv_n;
  cov.noalias() -= mean * mean.transpose();
  return n;
}

// Relative size below which the middle eigenvalue means "no unique plane" (collinear or
// coincident neighbours). The closed-form 3x3 solver resolves a double root at zero only to
// ~sqrt(machine epsilon) ~ 1.5e-8 of the largest eigenvalue, so exactly collinear input reads
// as up to ~1e-8; 1e-7 flags it with margin while any neighbourhood wider than 3e-4 of its
// length still gets a normal.
inline constexpr double kCollinearRatio = 1e-7;

}  // namespace detail

namespace detail {

// The normal of a neighbourhood of n finite points with 1/N covariance `cov`, as the eigensolver
// gives it (not yet turned towards the viewpoint), and its curvature.
inline PointStatus covariance_normal(Index n, const Eigen::Matrix3d& cov, Eigen::Vector3d& normal, double& curvature) {
  if (n < kMinNormalNeighbors) return PointStatus::too_few_neighbors;
  // A surface's covariance: its smallest eigenpair without trigonometry (core/impl/smallest_eigen.hpp;
  // the same normal as Eigen's closed form to ~1e-12 rad where lambda_1 - lambda_0 is over 1e-2 of
  // the trace, ~1e-10 rad at its 1e-3 limit). Close or vanishing eigenvalues take the closed form.
  SmallestEigen fast;
  if (smallest_eigen_psd(cov, fast)) {
    // (Cannot fire: the fast path's gap makes lambda_1 > 1e-3 lambda_2. A guard all the same.)
    if (!(fast.lambda(1) > kCollinearRatio * fast.lambda(2))) return PointStatus::degenerate;
    normal = fast.vector;
    curvature = std::max(fast.lambda(0), 0.0) / (cov(0, 0) + cov(1, 1) + cov(2, 2));
    return PointStatus::ok;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  const double sum = ev.sum();
  if (!(sum > 0.0) || ev(1) <= kCollinearRatio * ev(2)) return PointStatus::degenerate;
  normal = es.eigenvectors().col(0).normalized();
  curvature = std::max(ev(0), 0.0) / sum;
  return PointStatus::ok;
}

// A point's normal and curvature from covariance_normal's: the normal turned towards the viewpoint
// from the point.
template <class Scalar>
void orient_normal(Eigen::Vector3d nrm, double curv, const Vector3<Scalar>& at, const NormalParams& params,
                   Vector3<Scalar>& normal, Scalar& curvature) {
  const Eigen::Vector3d to_view = (params.viewpoint.template cast<Scalar>() - at).template cast<double>();
  if (to_view.dot(nrm) < 0.0) nrm = -nrm;
  normal = nrm.cast<Scalar>();
  curvature = static_cast<Scalar>(curv);
}

// The normal and curvature of a neighbourhood of n finite points with 1/N covariance `cov`.
template <class Scalar>
PointStatus normal_from_covariance(Index n, const Eigen::Matrix3d& cov, const Vector3<Scalar>& at,
                                   const NormalParams& params, Vector3<Scalar>& normal, Scalar& curvature) {
  Eigen::Vector3d nrm;
  double curv;
  const PointStatus st = covariance_normal(n, cov, nrm, curv);
  if (st == PointStatus::ok) orient_normal(nrm, curv, at, params, normal, curvature);
  return st;
}

// One point's normal from a driver's cursor: the cursor's list, through normal_at().
template <class Source, class Scalar>
PointStatus normal_from(NeighborCursor<Source>& cur, PointSpan<Scalar> points, Index i, const Vector3<Scalar>& at,
                        const NormalParams& params, Vector3<Scalar>& normal, Scalar& curvature) {
  return normal_at(points, cur.get(i, at), at, params, normal, curvature);
}

// Over the image grid no list is needed: the window's runs of cells within the radius give the
// moments about the cluster's mean from per-row prefix sums, and cov = ss/N - m m^T. The
// neighbourhood is the one RadiusSearch finds; only the form of the sums differs (~1e-12
// relative, docs/features.md). A neighbourhood over the cap takes the list's way (its `cap`
// nearest), as RadiusSearch does. With a stride, the neighbourhood is the point's anchor's
// (GridRadiusSearch::stride), the orientation the point's own.
template <class Scalar>
PointStatus normal_from(NeighborCursor<GridRadiusSearch<Scalar>>& cur, PointSpan<Scalar> points, Index i,
                        const Vector3<Scalar>& at, const NormalParams& params, Vector3<Scalar>& normal,
                        Scalar& curvature) {
  normal.setConstant(constants::nan<Scalar>);
  curvature = constants::nan<Scalar>;
  if (!is_valid_point(at)) return PointStatus::invalid_point;
  const GridRadiusSearch<Scalar>& src = cur.source();
  Index a;
  GridAnchor* anchor = cur.anchor(points, i, a);
  GridMoments own;
  if (anchor == nullptr) src.grid.moments(at, src.radius, own);
  const GridMoments& m = anchor ? anchor->moments : own;
  if (m.n > src.cap) return normal_at(points, cur.get(a, points.col(a)), at, params, normal, curvature);
  if (m.n < kMinNormalNeighbors) return PointStatus::too_few_neighbors;
  if (anchor == nullptr) return normal_from_covariance(m.n, m.covariance(), at, params, normal, curvature);
  // The anchor's eigenvector once for all the points it serves; each turns it to the viewpoint.
  if (!anchor->solved) {
    anchor->status = covariance_normal(m.n, m.covariance(), anchor->normal, anchor->curvature);
    anchor->solved = true;
  }
  if (anchor->status == PointStatus::ok) orient_normal(anchor->normal, anchor->curvature, at, params, normal, curvature);
  return anchor->status;
}

}  // namespace detail

template <class Scalar>
PointStatus normal_at(PointSpan<Scalar> points, Span<const Neighbor<Scalar>> nbrs,
                      const Vector3<Scalar>& at, const NormalParams& params,
                      Vector3<Scalar>& normal, Scalar& curvature) {
  normal.setConstant(constants::nan<Scalar>);
  curvature = constants::nan<Scalar>;
  if (!is_valid_point(at)) return PointStatus::invalid_point;
  Eigen::Matrix3d cov;
  const Index n = detail::neighborhood_covariance(points, nbrs, at, cov);
  return detail::normal_from_covariance(n, cov, at, params, normal, curvature);
}

template <class Scalar, class Source>
BatchResult estimate_normals(PointSpan<Scalar> points, const Source& source,
                             const NormalParams& params, MutablePointSpan<Scalar> normals,
                             Eigen::Ref<VectorX<detail::nondeduced_t<Scalar>>> curvature, Span<PointStatus> status,
                             const Execution& exec) {
  detail::check_scalar<Scalar>();
  static_assert(detail::is_neighbor_source<Source>::value,
                "neighbour source: Neighborhoods, KnnSearch, RadiusSearch or GridRadiusSearch");
  const Index n = static_cast<Index>(points.cols());
  SURFGRASP_ASSERT(normals.cols() == n && curvature.size() == n &&
                   static_cast<Index>(status.size()) == n);
  const auto mark_invalid = [&] {
    normals.setConstant(constants::nan<Scalar>);
    curvature.setConstant(constants::nan<Scalar>);
    for (auto& st : status) st = PointStatus::invalid_point;
  };
  return detail::visit_points(source, n, true, exec, mark_invalid, [&](detail::NeighborCursor<Source>& cur) {
    return [&](Index i) {
      const Vector3<Scalar> p = points.col(i);
      Vector3<Scalar> nrm;
      Scalar c;
      const PointStatus st = is_valid_point(p)
                                 ? detail::normal_from(cur, points, i, p, params, nrm, c)
                                 : normal_at(points, Span<const Neighbor<Scalar>>(), p, params, nrm, c);
      status[static_cast<std::size_t>(i)] = st;
      normals.col(i) = nrm;
      curvature(i) = c;
      return st;
    };
  });
}

template <class Scalar, class Source>
Normals<Scalar> estimate_normals(PointSpan<Scalar> points, const Source& source,
                                 const NormalParams& params, const Execution& exec) {
  Normals<Scalar> out;
  const Index n = static_cast<Index>(points.cols());
  out.normals.setConstant(3, n, constants::nan<Scalar>);
  out.curvature.setConstant(n, constants::nan<Scalar>);
  out.point_status.assign(static_cast<std::size_t>(n), PointStatus::invalid_point);
  const BatchResult r = estimate_normals(points, source, params, make_mutable_point_span(out.normals),
                                         Eigen::Ref<VectorX<Scalar>>(out.curvature),
                                         Span<PointStatus>(out.point_status), exec);
  out.valid = r.valid;
  out.status = r.status;
  return out;
}

}  // namespace surfgrasp
