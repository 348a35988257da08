// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// Template bodies of features/rsd.hpp.

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "surfgrasp/core/impl/visit_points.hpp"

namespace surfgrasp {
namespace detail {

inline constexpr Index kMaxRsdSubdivisions = 64;

template <class Scalar>
bool valid_rsd_params(const RsdParams<Scalar>& p) {
  return p.radius > Scalar(0) && p.plane_radius > Scalar(0) && p.subdivisions >= 1 &&
         p.subdivisions <= kMaxRsdSubdivisions;
}

// Cauchy weight tuning constant (95 % efficiency under Gaussian residuals) and the number of
// reweighting passes after the plain least-squares start; three passes settle the weights on
// every surface in tests/features/test_rsd.cpp.
inline constexpr double kCauchyC = 2.385;
inline constexpr int kRsdIrlsPasses = 3;
// Mean absolute deviation to standard deviation, for Gaussian residuals: sqrt(pi / 2).
inline constexpr double kMadToSigma = 1.2533141373155003;
// A neighbour whose offset is almost along the normal carries no tangent direction; it is
// skipped when its tangential part is below this fraction of its distance.
inline constexpr double kMinTangentialFraction = 1e-6;

// The row of neighbour j, or false when it carries no information (no finite normal, or an
// offset along the normal).
template <class Scalar>
bool chord_row(const Eigen::Vector3d& q, const Eigen::Vector3d& nq, const Eigen::Vector3d& e1,
               const Eigen::Vector3d& e2, PointSpan<Scalar> points, PointSpan<Scalar> normals,
               Index j, ChordRow& row) {
  const auto pj = points.col(j);
  const auto nj = normals.col(j);
  if (!is_finite_point(pj) || !is_finite_point(nj)) return false;
  const Eigen::Vector3d delta = pj.template cast<double>() - q;
  const double d2 = delta.squaredNorm();
  const double u = delta.dot(e1);
  const double v = delta.dot(e2);
  const double s2 = u * u + v * v;
  if (!(s2 > kMinTangentialFraction * kMinTangentialFraction * d2) || !(d2 > 0.0)) return false;
  // The normal lines, not their orientation: fold alpha into [0, pi/2] as PCL does.
  const double c = std::min(1.0, std::abs(nq.dot(nj.template cast<double>())));
  row.y = 2.0 * (1.0 - c);
  const double scale = d2 / s2;
  row.x[0] = u * u * scale;
  row.x[1] = 2.0 * u * v * scale;
  row.x[2] = v * v * scale;
  return true;
}

inline double row_residual(const ChordRow& r, const Eigen::Vector3d& a) {
  return r.y - (r.x[0] * a(0) + r.x[1] * a(1) + r.x[2] * a(2));
}

}  // namespace detail

template <class Scalar>
PointStatus rsd_exact_at(const Vector3<Scalar>& q_in, const Vector3<Scalar>& nq_in,
                         PointSpan<Scalar> points, PointSpan<Scalar> normals,
                         Span<const Neighbor<Scalar>> nbrs, const RsdParams<Scalar>& params,
                         RsdWorkspace& ws, Scalar& r_min, Scalar& r_max) {
  r_min = r_max = constants::nan<Scalar>;
  if (!is_finite_point(q_in) || !is_finite_point(nq_in) || !(nq_in.squaredNorm() > Scalar(0)))
    return PointStatus::invalid_point;
  const Eigen::Vector3d q = q_in.template cast<double>();
  const Eigen::Vector3d nq = nq_in.template cast<double>().normalized();
  const Eigen::Vector3d e1 = nq.unitOrthogonal();
  const Eigen::Vector3d e2 = nq.cross(e1);

  // Rows once (the neighbour gather is the expensive part), then the reweighted solves.
  if (ws.rows.size() < nbrs.size()) ws.rows.resize(nbrs.size());
  std::size_t rows = 0;
  for (const auto& nb : nbrs)
    if (detail::chord_row(q, nq, e1, e2, points, normals, nb.index, ws.rows[rows])) ++rows;
  if (rows < 3) return PointStatus::too_few_neighbors;

  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  double scale = 0.0;  // robust residual scale of the previous pass (0: plain least squares)
  for (int pass = 0; pass <= detail::kRsdIrlsPasses; ++pass) {
    // Normal equations: 6 distinct entries of the symmetric 3x3 plus the right-hand side.
    double m00 = 0, m01 = 0, m02 = 0, m11 = 0, m12 = 0, m22 = 0, b0 = 0, b1 = 0, b2 = 0;
    const double inv_cs = scale > 0.0 ? 1.0 / (detail::kCauchyC * scale) : 0.0;
    for (std::size_t r = 0; r < rows; ++r) {
      const detail::ChordRow& row = ws.rows[r];
      double w = 1.0;
      if (inv_cs > 0.0) {
        const double e = detail::row_residual(row, a) * inv_cs;
        w = 1.0 / (1.0 + e * e);
      }
      const double wx0 = w * row.x[0], wx1 = w * row.x[1], wx2 = w * row.x[2];
      m00 += wx0 * row.x[0];
      m01 += wx0 * row.x[1];
      m02 += wx0 * row.x[2];
      m11 += wx1 * row.x[1];
      m12 += wx1 * row.x[2];
      m22 += wx2 * row.x[2];
      b0 += wx0 * row.y;
      b1 += wx1 * row.y;
      b2 += wx2 * row.y;
    }
    Eigen::Matrix3d ata;
    ata << m00, m01, m02, m01, m11, m12, m02, m12, m22;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(ata);
    const Eigen::Vector3d ev = es.eigenvalues();
    if (!(ev(2) > 0.0) || ev(0) <= Tolerance<double>::rank * ev(2)) return PointStatus::degenerate;
    a = es.eigenvectors() *
        ((es.eigenvectors().transpose() * Eigen::Vector3d(b0, b1, b2)).cwiseQuotient(ev));
    // Residual scale for the next pass: mean absolute residual -> sigma.
    double abs_sum = 0.0;
    for (std::size_t r = 0; r < rows; ++r) abs_sum += std::abs(detail::row_residual(ws.rows[r], a));
    scale = detail::kMadToSigma * abs_sum / static_cast<double>(rows);
    if (!(scale > 0.0)) break;  // exact fit: nothing to reweight
  }
  // A = [[a11, a12], [a12, a22]] = S^2: its eigenvalues are kappa^2.
  const double half_tr = 0.5 * (a(0) + a(2));
  const double disc = std::sqrt(0.25 * (a(0) - a(2)) * (a(0) - a(2)) + a(1) * a(1));
  const double k2_hi = std::max(0.0, half_tr + disc);
  const double k2_lo = std::max(0.0, half_tr - disc);
  const double cap = static_cast<double>(params.plane_radius);
  const auto radius_of = [cap](double k2) {
    return k2 * cap * cap > 1.0 ? 1.0 / std::sqrt(k2) : cap;
  };
  r_min = static_cast<Scalar>(radius_of(k2_hi));
  r_max = static_cast<Scalar>(radius_of(k2_lo));
  return PointStatus::ok;
}

template <class Scalar>
PointStatus rsd_pcl_at(PointSpan<Scalar> normals, Span<const Neighbor<Scalar>> nbrs,
                       const RsdParams<Scalar>& params, Scalar& r_min, Scalar& r_max) {
  r_min = r_max = constants::nan<Scalar>;
  if (nbrs.size() < 2) return PointStatus::too_few_neighbors;
  const auto n0 = normals.col(nbrs[0].index);
  if (!is_finite_point(n0)) return PointStatus::invalid_point;
  const Index nsub = params.subdivisions;
  const double max_dist = static_cast<double>(params.radius);
  // PCL takes acos of every neighbour's cosine; the folded angle acos(|c|) is monotonic in |c|,
  // so it is enough to keep, per bin, the cosines of the smallest and largest |c| and to turn
  // only those into angles, with PCL's own formula (clamp, acos, fold), at the end: the same
  // numbers for ~10 acos per point instead of one per neighbour.
  double lo_cos[detail::kMaxRsdSubdivisions];  // cosine whose folded angle is the bin's minimum
  double hi_cos[detail::kMaxRsdSubdivisions];  // ... maximum
  bool filled[detail::kMaxRsdSubdivisions];
  for (Index b = 0; b < nsub; ++b) filled[b] = false;
  for (std::size_t i = 1; i < nbrs.size(); ++i) {
    const auto nj = normals.col(nbrs[i].index);
    // PCL forms the dot product in the normals' type (float) and only then widens it.
    double cosine = static_cast<double>(nj(0) * n0(0) + nj(1) * n0(1) + nj(2) * n0(2));
    if (!std::isfinite(cosine)) continue;  // PCL's NaN angle updates nothing either
    cosine = std::clamp(cosine, -1.0, 1.0);
    const double dist = std::sqrt(static_cast<double>(nbrs[i].sq_dist));
    if (dist > max_dist) continue;
    const Index bin = std::min<Index>(nsub - 1, static_cast<Index>(std::floor(nsub * dist / max_dist)));
    if (!filled[bin]) {
      filled[bin] = true;
      lo_cos[bin] = hi_cos[bin] = cosine;
      continue;
    }
    // Larger |c| = smaller folded angle.
    if (std::abs(cosine) > std::abs(lo_cos[bin])) lo_cos[bin] = cosine;
    if (std::abs(cosine) < std::abs(hi_cos[bin])) hi_cos[bin] = cosine;
  }
  const double half_pi = constants::pi<double> / 2.0;
  const auto folded = [half_pi](double c) {
    const double angle = std::acos(c);
    return angle > half_pi ? constants::pi<double> - angle : angle;
  };
  double min_angle[detail::kMaxRsdSubdivisions];
  double max_angle[detail::kMaxRsdSubdivisions];
  // Bin 0 starts at angle 0 (PCL), so its minimum stays 0; the other bins start empty.
  min_angle[0] = 0.0;
  max_angle[0] = filled[0] ? std::max(0.0, folded(hi_cos[0])) : 0.0;
  for (Index b = 1; b < nsub; ++b) {
    min_angle[b] = filled[b] ? folded(lo_cos[b]) : std::numeric_limits<double>::max();
    max_angle[b] = filled[b] ? folded(hi_cos[b]) : std::numeric_limits<double>::lowest();
  }
  double amin_amin = 0.0, amin_d = 0.0, amax_amax = 0.0, amax_d = 0.0;
  for (Index b = 0; b < nsub; ++b) {
    if (!(max_angle[b] >= 0.0)) continue;  // empty bin
    const double f = (b + 0.5) * max_dist / nsub;
    amin_amin += min_angle[b] * min_angle[b];
    amin_d += min_angle[b] * f;
    amax_amax += max_angle[b] * max_angle[b];
    amax_d += max_angle[b] * f;
  }
  const double cap = static_cast<double>(params.plane_radius);
  float rmin = amin_amin == 0.0 ? static_cast<float>(cap) : static_cast<float>(std::min(amin_d / amin_amin, cap));
  float rmax = amax_amax == 0.0 ? static_cast<float>(cap) : static_cast<float>(std::min(amax_d / amax_amax, cap));
  rmin *= kPclRsdMinAngleFactor;
  rmax *= kPclRsdMaxAngleFactor;
  r_min = static_cast<Scalar>(std::min(rmin, rmax));
  r_max = static_cast<Scalar>(std::max(rmin, rmax));
  return PointStatus::ok;
}

template <class Scalar, class Source>
BatchResult estimate_rsd(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Source& source,
                         const RsdParams<Scalar>& params,
                         Eigen::Ref<VectorX<detail::nondeduced_t<Scalar>>> r_min,
                         Eigen::Ref<VectorX<detail::nondeduced_t<Scalar>>> r_max, Span<PointStatus> status,
                         const Execution& exec) {
  detail::check_scalar<Scalar>();
  static_assert(detail::is_neighbor_source<Source>::value,
                "neighbour source: Neighborhoods, KnnSearch, RadiusSearch or GridRadiusSearch");
  const Index n = static_cast<Index>(points.cols());
  SURFGRASP_ASSERT(r_min.size() == n && r_max.size() == n && static_cast<Index>(status.size()) == n);
  const auto mark_invalid = [&] {
    r_min.setConstant(constants::nan<Scalar>);
    r_max.setConstant(constants::nan<Scalar>);
    for (auto& st : status) st = PointStatus::invalid_point;
  };
  const bool args_ok = detail::valid_rsd_params(params) && normals.cols() == n;
  return detail::visit_points(source, n, args_ok, exec, mark_invalid, [&](detail::NeighborCursor<Source>& cur) {
    RsdWorkspace ws;
    if (params.method == RsdMethod::exact) ws.reserve(cur.max_count());
    return [&, ws = std::move(ws)](Index i) mutable {
      Scalar lo = constants::nan<Scalar>, hi = constants::nan<Scalar>;
      PointStatus st = PointStatus::invalid_point;
      const Vector3<Scalar> p = points.col(i);
      if (is_finite_point(p)) {
        const auto nbrs = cur.get(i, p);
        st = params.method == RsdMethod::pcl
                 ? rsd_pcl_at(normals, nbrs, params, lo, hi)
                 : rsd_exact_at(p, Vector3<Scalar>(normals.col(i)), points, normals, nbrs, params, ws, lo, hi);
      }
      r_min(i) = lo;
      r_max(i) = hi;
      status[static_cast<std::size_t>(i)] = st;
      return st;
    };
  });
}

template <class Scalar, class Source>
Rsd<Scalar> estimate_rsd(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Source& source,
                         const RsdParams<Scalar>& params) {
  Rsd<Scalar> out;
  const Index n = static_cast<Index>(points.cols());
  out.r_min = VectorX<Scalar>::Constant(n, constants::nan<Scalar>);
  out.r_max = VectorX<Scalar>::Constant(n, constants::nan<Scalar>);
  out.status.assign(static_cast<std::size_t>(n), PointStatus::invalid_point);
  const BatchResult r = estimate_rsd(points, normals, source, params,
                                     Eigen::Ref<VectorX<Scalar>>(out.r_min),
                                     Eigen::Ref<VectorX<Scalar>>(out.r_max),
                                     Span<PointStatus>(out.status));
  out.valid = r.valid;
  out.result = r.status;
  return out;
}

}  // namespace surfgrasp
