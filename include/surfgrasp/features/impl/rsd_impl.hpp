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
bool valid_rsd_params(const RsdParams& p) {
  return static_cast<Scalar>(p.radius) > Scalar(0) && static_cast<Scalar>(p.plane_radius) > Scalar(0) &&
         p.subdivisions >= 1 &&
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

// The four columns of a workspace's buffer.
struct RsdColumns {
  double *x0, *x1, *x2, *y;
};
inline RsdColumns rsd_columns(RsdWorkspace& ws) {
  double* base = ws.columns.data();
  const std::size_t stride = ws.columns.size() / 4;
  return {base, base + stride, base + 2 * stride, base + 3 * stride};
}

// The rows of the neighbours that carry information (a finite point and normal, and an offset
// not along the normal) into ws, padded with a zero row to an even count. Returns the count
// before padding.
template <class Scalar>
std::size_t chord_rows(const Eigen::Vector3d& q, const Eigen::Vector3d& nq, const Eigen::Vector3d& e1,
                       const Eigen::Vector3d& e2, PointSpan<Scalar> points, PointSpan<Scalar> normals,
                       Span<const Neighbor<Scalar>> nbrs, RsdWorkspace& ws) {
  const std::size_t cap = nbrs.size() + 1;  // + 1: the zero row
  if (ws.columns.size() < 4 * cap) ws.columns.resize(4 * cap);
  const RsdColumns col = rsd_columns(ws);
  double* x0 = col.x0;
  double* x1 = col.x1;
  double* x2 = col.x2;
  double* y = col.y;
  constexpr double kMinS2 = kMinTangentialFraction * kMinTangentialFraction;
  // Every neighbour's row is written; m advances past it only when it is kept.
  std::size_t m = 0;
  for (const auto& nb : nbrs) {
    const auto pj = points.col(nb.index);
    const auto nj = normals.col(nb.index);
    const double d0 = double(pj(0)) - q(0), d1 = double(pj(1)) - q(1), d2 = double(pj(2)) - q(2);
    const double a0 = nj(0), a1 = nj(1), a2 = nj(2);
    const double dist2 = d0 * d0 + d1 * d1 + d2 * d2;
    const double u = d0 * e1(0) + d1 * e1(1) + d2 * e1(2);
    const double v = d0 * e2(0) + d1 * e2(1) + d2 * e2(2);
    const double s2 = u * u + v * v;
    // The normal lines, not their orientation: fold alpha into [0, pi/2] as PCL does.
    const double c = std::min(1.0, std::abs(a0 * nq(0) + a1 * nq(1) + a2 * nq(2)));
    const double scale = dist2 / s2;
    x0[m] = u * u * scale;
    x1[m] = 2.0 * u * v * scale;
    x2[m] = v * v * scale;
    y[m] = 2.0 * (1.0 - c);
    const bool keep = std::isfinite(d0 + d1 + d2 + a0 + a1 + a2) && s2 > kMinS2 * dist2 && dist2 > 0.0;
    m += keep ? 1 : 0;
  }
  const std::size_t rows = m;
  if (m % 2 != 0) {  // a zero row adds nothing to any sum
    x0[m] = x1[m] = x2[m] = y[m] = 0.0;
  }
  return rows;
}

// Two rows a step (SSE2 / NEON lanes) over the columns of ws.
using RsdLanes = Eigen::Array2d;
using RsdLoad = Eigen::Map<const RsdLanes>;

// Sum of |residual| over the (padded) rows for the coefficients a.
inline double rsd_abs_residuals(const RsdColumns& ws, std::size_t padded, const Eigen::Vector3d& a) {
  const RsdLanes a0 = RsdLanes::Constant(a(0)), a1 = RsdLanes::Constant(a(1)), a2 = RsdLanes::Constant(a(2));
  RsdLanes sum = RsdLanes::Zero();
  for (std::size_t r = 0; r < padded; r += 2) {
    const RsdLanes e = RsdLoad(ws.y + r) -
                       (RsdLoad(ws.x0 + r) * a0 + RsdLoad(ws.x1 + r) * a1 +
                        RsdLoad(ws.x2 + r) * a2);
    sum += e.abs();
  }
  return sum.sum();
}

// The normal equations sum w x x^T (6 distinct entries) and sum w x y, with Cauchy weights
// w = 1 / (1 + (residual * inv_cs)^2) when inv_cs > 0, else w = 1.
template <bool kWeighted>
void rsd_normal_equations(const RsdColumns& ws, std::size_t padded, const Eigen::Vector3d& a, double inv_cs,
                          Eigen::Matrix3d& ata, Eigen::Vector3d& atb) {
  RsdLanes m00 = RsdLanes::Zero(), m01 = RsdLanes::Zero(), m02 = RsdLanes::Zero();
  RsdLanes m11 = RsdLanes::Zero(), m12 = RsdLanes::Zero(), m22 = RsdLanes::Zero();
  RsdLanes b0 = RsdLanes::Zero(), b1 = RsdLanes::Zero(), b2 = RsdLanes::Zero();
  const RsdLanes a0 = RsdLanes::Constant(a(0)), a1 = RsdLanes::Constant(a(1)), a2 = RsdLanes::Constant(a(2));
  const RsdLanes ics = RsdLanes::Constant(inv_cs);
  for (std::size_t r = 0; r < padded; r += 2) {
    const RsdLanes x0 = RsdLoad(ws.x0 + r), x1 = RsdLoad(ws.x1 + r);
    const RsdLanes x2 = RsdLoad(ws.x2 + r), y = RsdLoad(ws.y + r);
    RsdLanes wx0 = x0, wx1 = x1, wx2 = x2;
    if constexpr (kWeighted) {
      const RsdLanes e = (y - (x0 * a0 + x1 * a1 + x2 * a2)) * ics;
      const RsdLanes w = (e * e + 1.0).inverse();
      wx0 = w * x0;
      wx1 = w * x1;
      wx2 = w * x2;
    }
    m00 += wx0 * x0;
    m01 += wx0 * x1;
    m02 += wx0 * x2;
    m11 += wx1 * x1;
    m12 += wx1 * x2;
    m22 += wx2 * x2;
    b0 += wx0 * y;
    b1 += wx1 * y;
    b2 += wx2 * y;
  }
  ata << m00.sum(), m01.sum(), m02.sum(),  //
      m01.sum(), m11.sum(), m12.sum(),     //
      m02.sum(), m12.sum(), m22.sum();
  atb << b0.sum(), b1.sum(), b2.sum();
}

}  // namespace detail

template <class Scalar>
PointStatus rsd_exact_at(const Vector3<Scalar>& q_in, const Vector3<Scalar>& nq_in,
                         PointSpan<Scalar> points, PointSpan<Scalar> normals,
                         Span<const Neighbor<Scalar>> nbrs, const RsdParams& params,
                         RsdWorkspace& ws, Scalar& r_min, Scalar& r_max) {
  r_min = r_max = constants::nan<Scalar>;
  if (!is_valid_point(q_in) || !is_finite_point(nq_in) || !(nq_in.squaredNorm() > Scalar(0)))
    return PointStatus::invalid_point;
  const Eigen::Vector3d q = q_in.template cast<double>();
  const Eigen::Vector3d nq = nq_in.template cast<double>().normalized();
  const Eigen::Vector3d e1 = nq.unitOrthogonal();
  const Eigen::Vector3d e2 = nq.cross(e1);

  // Rows once (the neighbour gather is the expensive part), then the reweighted solves.
  const std::size_t rows = detail::chord_rows(q, nq, e1, e2, points, normals, nbrs, ws);
  if (rows < 3) return PointStatus::too_few_neighbors;
  const std::size_t padded = rows + rows % 2;
  const detail::RsdColumns col = detail::rsd_columns(ws);

  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  double scale = 0.0;  // robust residual scale of the previous pass (0: plain least squares)
  for (int pass = 0; pass <= detail::kRsdIrlsPasses; ++pass) {
    Eigen::Matrix3d ata;
    Eigen::Vector3d atb;
    if (scale > 0.0)
      detail::rsd_normal_equations<true>(col, padded, a, 1.0 / (detail::kCauchyC * scale), ata, atb);
    else
      detail::rsd_normal_equations<false>(col, padded, a, 0.0, ata, atb);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(ata);
    const Eigen::Vector3d ev = es.eigenvalues();
    if (!(ev(2) > 0.0) || ev(0) <= Tolerance<double>::rank * ev(2)) return PointStatus::degenerate;
    a = es.eigenvectors() * ((es.eigenvectors().transpose() * atb).cwiseQuotient(ev));
    // Residual scale for the next pass: mean absolute residual -> sigma.
    scale = detail::kMadToSigma * detail::rsd_abs_residuals(col, padded, a) / static_cast<double>(rows);
    if (!(scale > 0.0)) break;  // exact fit: nothing to reweight
  }
  // A = [[a11, a12], [a12, a22]] = S^2: its eigenvalues are kappa^2.
  const double half_tr = 0.5 * (a(0) + a(2));
  const double disc = std::sqrt(0.25 * (a(0) - a(2)) * (a(0) - a(2)) + a(1) * a(1));
  const double k2_hi = std::max(0.0, half_tr + disc);
  const double k2_lo = std::max(0.0, half_tr - disc);
  const double cap = static_cast<double>(static_cast<Scalar>(params.plane_radius));
  const auto radius_of = [cap](double k2) {
    return k2 * cap * cap > 1.0 ? 1.0 / std::sqrt(k2) : cap;
  };
  r_min = static_cast<Scalar>(radius_of(k2_hi));
  r_max = static_cast<Scalar>(radius_of(k2_lo));
  return PointStatus::ok;
}

template <class Scalar>
PointStatus rsd_pcl_at(PointSpan<Scalar> normals, Span<const Neighbor<Scalar>> nbrs,
                       const RsdParams& params, Scalar& r_min, Scalar& r_max) {
  r_min = r_max = constants::nan<Scalar>;
  if (nbrs.size() < 2) return PointStatus::too_few_neighbors;
  const auto n0 = normals.col(nbrs[0].index);
  if (!is_finite_point(n0)) return PointStatus::invalid_point;
  const Index nsub = params.subdivisions;
  const double max_dist = static_cast<double>(static_cast<Scalar>(params.radius));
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
  const double cap = static_cast<double>(static_cast<Scalar>(params.plane_radius));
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
                         const RsdParams& params,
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
  const bool args_ok = detail::valid_rsd_params<Scalar>(params) && normals.cols() == n;
  return detail::visit_points(source, n, args_ok, exec, mark_invalid, [&](detail::NeighborCursor<Source>& cur) {
    RsdWorkspace ws;
    if (params.method == RsdMethod::exact) ws.reserve(cur.max_count());
    return [&, ws = std::move(ws)](Index i) mutable {
      Scalar lo = constants::nan<Scalar>, hi = constants::nan<Scalar>;
      PointStatus st = PointStatus::invalid_point;
      const Vector3<Scalar> p = points.col(i);
      if (is_valid_point(p)) {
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
                         const RsdParams& params, const Execution& exec) {
  Rsd<Scalar> out;
  const Index n = static_cast<Index>(points.cols());
  out.r_min = VectorX<Scalar>::Constant(n, constants::nan<Scalar>);
  out.r_max = VectorX<Scalar>::Constant(n, constants::nan<Scalar>);
  out.point_status.assign(static_cast<std::size_t>(n), PointStatus::invalid_point);
  const BatchResult r = estimate_rsd(points, normals, source, params,
                                     Eigen::Ref<VectorX<Scalar>>(out.r_min),
                                     Eigen::Ref<VectorX<Scalar>>(out.r_max),
                                     Span<PointStatus>(out.point_status), exec);
  out.valid = r.valid;
  out.status = r.status;
  return out;
}

}  // namespace surfgrasp
