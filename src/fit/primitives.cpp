// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/fit/primitives.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include <Eigen/Dense>

#include "surfgrasp/fit/ransac.hpp"
#include "../simd/cylinder_kernels.hpp"
#include "fit_detail.hpp"
#include "levenberg_marquardt.hpp"

namespace surfgrasp {
namespace {
using fit_internal::covariance_from;
using fit_internal::levenberg_marquardt;
using fit_internal::Columns;

template <class Scalar>
const std::vector<Index>& finite_indices(PointSpan<Scalar> points, std::vector<Index>& idx,
                                         PointSpan<Scalar>* normals = nullptr) {
  idx.clear();
  for (Index i = 0; i < static_cast<Index>(points.cols()); ++i)
    if (is_valid_point(points.col(i)) && (!normals || is_finite_point(normals->col(i)))) idx.push_back(i);
  return idx;
}

bool valid_params(const RansacParams& p) {
  return p.threshold > 0.0 && std::isfinite(p.threshold) && p.confidence > 0.0 && p.confidence < 1.0 &&
         p.max_iterations > 0 && p.min_iterations >= 0 && p.refine_rounds >= 0 && p.score_subset >= 0;
}

bool valid_limits(const RadiusLimits& l) { return l.min > 0.0 && l.max >= l.min && std::isfinite(l.max); }

// --- plane -------------------------------------------------------------------------------------
template <class Scalar>
struct PlanePlugin {
  using Model = Plane;
  static constexpr int kSampleSize = 3;
  PointSpan<Scalar> pts;
  Eigen::Vector3d at(Index i) const { return pts.col(i).template cast<double>(); }
  bool hypothesis(const Index* s, Plane& m) const { return plane_through(at(s[0]), at(s[1]), at(s[2]), m); }
  double residual(const Plane& m, Index i) const { return std::abs(m.normal.dot(at(i)) + m.d); }
};

// --- sphere ------------------------------------------------------------------------------------
template <class Scalar>
struct SpherePlugin {
  using Model = Sphere;
  static constexpr int kSampleSize = 4;
  PointSpan<Scalar> pts;
  RadiusLimits limits;
  Eigen::Vector3d at(Index i) const { return pts.col(i).template cast<double>(); }
  bool hypothesis(const Index* s, Sphere& m) const {
    // |p_k - c|^2 = r^2 for the four points; subtracting the first gives A c = b.
    const Eigen::Vector3d p0 = at(s[0]);
    Eigen::Matrix3d A;
    Eigen::Vector3d b;
    for (int k = 1; k < 4; ++k) {
      const Eigen::Vector3d pk = at(s[k]);
      A.row(k - 1) = 2.0 * (pk - p0).transpose();
      b(k - 1) = pk.squaredNorm() - p0.squaredNorm();
    }
    // Coplanar samples have no circumsphere: compare the volume with the edge lengths.
    const double scale = std::max({A.row(0).norm(), A.row(1).norm(), A.row(2).norm()});
    if (!(std::abs(A.determinant()) > 1e-9 * scale * scale * scale)) return false;
    const Eigen::Vector3d c = A.partialPivLu().solve(b);
    const double r = (p0 - c).norm();
    if (!std::isfinite(r) || r < limits.min || r > limits.max) return false;
    m.center = c;
    m.radius = r;
    return true;
  }
  double residual(const Sphere& m, Index i) const { return std::abs((at(i) - m.center).norm() - m.radius); }
  // RANSAC's scoring subset in double, three contiguous columns (x y z).
  std::vector<double>* scored = nullptr;
  void prepare(Span<const Index> cand) const {
    const std::size_t n = cand.size();
    scored->resize(3 * n);
    double* col = scored->data();
    for (std::size_t k = 0; k < n; ++k)
      for (int c = 0; c < 3; ++c) col[std::size_t(c) * n + k] = double(pts(c, cand[k]));
  }
  double score(const Sphere& m, double t2, double bound, Index& inliers) const {
    return fit_detail::sphere_msac_score(m, scored->data(), scored->size() / 3, t2, bound, inliers);
  }
};

// --- cylinder ----------------------------------------------------------------------------------
// p's offset from the axis, orthogonal to it. The dot products and squared norms of the RANSAC
// residual are written out, added left to right, whatever Eigen's reductions do: the MSAC
// scorer's AVX lanes (msac_score_avx) repeat these operations exactly.
inline double dot3(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.x() * b.x() + a.y() * b.y() + a.z() * b.z(); }
inline Eigen::Vector3d radial_offset(const Cylinder& c, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = p - c.point;
  return q - dot3(q, c.axis) * c.axis;
}
inline double ransac_residual_inline(const Cylinder& c, const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                                     double cos_max) {
  const Eigen::Vector3d w = radial_offset(c, p);
  const double rho = std::sqrt(dot3(w, w));
  // The normal off the radial direction w / rho by more than acos(cos_max): |n.w| / rho < cos_max,
  // tested without the division (the same up to rounding).
  if (cos_max > -1.0 && rho > 0.0 && std::abs(dot3(n, w)) < cos_max * rho) return std::numeric_limits<double>::infinity();
  return std::abs(rho - c.radius);
}

template <class Scalar>
struct CylinderPlugin {
  using Model = Cylinder;
  static constexpr int kSampleSize = 2;
  PointSpan<Scalar> pts, nrm;
  RadiusLimits limits;
  double cos_max = -1.0;  // normal agreement (off when -1)
  const Eigen::Vector3d* fixed_axis = nullptr;  // the axis is given (a standing cylinder)
  Eigen::Vector3d at(Index i) const { return pts.col(i).template cast<double>(); }
  Eigen::Vector3d normal(Index i) const { return nrm.col(i).template cast<double>(); }
  bool hypothesis(const Index* s, Cylinder& m) const {
    const Eigen::Vector3d p1 = at(s[0]), p2 = at(s[1]);
    if (!((p2 - p1).squaredNorm() > 0.0)) return false;  // coincident points: one point says no radius
    Eigen::Vector3d n1 = normal(s[0]).normalized(), n2 = normal(s[1]).normalized();
    Eigen::Vector3d d;
    if (fixed_axis) {
      // The normals' parts orthogonal to the axis must be radial; nearly axial normals (a cap)
      // say nothing about the centre.
      d = *fixed_axis;
      n1 -= n1.dot(d) * d;
      n2 -= n2.dot(d) * d;
      if (!(n1.norm() > 0.3 && n2.norm() > 0.3)) return false;
      n1.normalize();
      n2.normalize();
      if (!(n1.cross(n2).norm() > 0.05)) return false;
    } else {
      d = n1.cross(n2);
      const double sin_a = d.norm();
      if (!(sin_a > 0.05)) return false;  // (anti)parallel normals: no axis direction
      d /= sin_a;
    }
    // In the plane orthogonal to d, the normal lines p_k + t n_k meet on the axis.
    const Eigen::Vector3d e1 = d.unitOrthogonal(), e2 = d.cross(e1);
    const Eigen::Vector2d a1(p1.dot(e1), p1.dot(e2)), a2(p2.dot(e1), p2.dot(e2));
    const Eigen::Vector2d u1(n1.dot(e1), n1.dot(e2)), u2(n2.dot(e1), n2.dot(e2));
    Eigen::Matrix2d M;
    M.col(0) = u1;
    M.col(1) = -u2;
    const double det = M.determinant();
    if (!(std::abs(det) > 1e-6)) return false;
    const Eigen::Vector2d t = M.inverse() * (a2 - a1);
    const Eigen::Vector2d c2 = a1 + t(0) * u1;
    const double r = 0.5 * ((a1 - c2).norm() + (a2 - c2).norm());
    if (!std::isfinite(r) || r < limits.min || r > limits.max) return false;
    m.point = c2(0) * e1 + c2(1) * e2 + p1.dot(d) * d;
    m.axis = d;
    m.radius = r;
    return true;
  }
  // RANSAC's scoring subset in double, six contiguous columns (x y z, then the normals').
  std::vector<double>* scored = nullptr;
  double residual(const Cylinder& m, Index i) const { return ransac_residual_inline(m, at(i), normal(i), cos_max); }
  void prepare(Span<const Index> cand) const {
    const std::size_t n = cand.size();
    scored->resize(6 * n);
    double* col = scored->data();
    for (std::size_t k = 0; k < n; ++k) {
      const Index i = cand[k];
      for (int c = 0; c < 3; ++c) {
        col[std::size_t(c) * n + k] = double(pts(c, i));
        col[std::size_t(3 + c) * n + k] = double(nrm(c, i));
      }
    }
  }
  double score(const Cylinder& m, double t2, double bound, Index& inliers) const {
    return fit_detail::cylinder_msac_score(m, scored->data(), scored->size() / 6, cos_max, t2, bound, inliers);
  }
};

// The distance to the axis minus the radius, and its derivatives (fit_detail::cylinder_residual;
// inlined into the LM loop).
inline double cylinder_residual_inline(const Cylinder& c, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                                       const Eigen::Vector3d& p, double* J) {
  const Eigen::Vector3d q = p - c.point;
  const double qd = q.dot(c.axis);
  const Eigen::Vector3d w = q - qd * c.axis;
  const double rho = w.norm();
  if (J) {
    const Eigen::Vector3d u = rho > 0.0 ? Eigen::Vector3d(w / rho) : Eigen::Vector3d::Zero();
    J[0] = -u.dot(e1);       // point + u e1
    J[1] = -u.dot(e2);       // point + v e2
    J[2] = -qd * u.dot(e1);  // axis + alpha e1: dw = -(q.e1) axis - (q.axis) e1
    J[3] = -qd * u.dot(e2);
    J[4] = -1.0;
  }
  return rho - c.radius;
}

// |p - c| - r and its derivatives (fit_detail::sphere_residual; inlined into the LM loop).
inline double sphere_residual_inline(const Sphere& s, const Eigen::Vector3d& p, double* J) {
  const Eigen::Vector3d q = p - s.center;
  const double len = q.norm();
  if (J) {
    const double inv = len > 0.0 ? 1.0 / len : 0.0;
    J[0] = -q.x() * inv;
    J[1] = -q.y() * inv;
    J[2] = -q.z() * inv;
    J[3] = -1.0;
  }
  return len - s.radius;
}

using fit_internal::kRoundCandidates;
using fit_internal::kRoundPoints;
using fit_internal::strided_subset;

template <class Plugin>
void select_inliers(const Plugin& pl, const typename Plugin::Model& m, const std::vector<Index>& cand, double t,
                    std::vector<Index>& out) {
  out.clear();
  for (const Index i : cand)
    if (pl.residual(m, i) < t) out.push_back(i);
}

// The sampling every fit starts with: MSAC over the candidates into fit.model, its hypotheses
// counted in fit.iterations, its status in fit.status. False when it found no model.
template <class Plugin, class Fit>
bool sample_model(const Plugin& pl, const std::vector<Index>& cand, const RansacParams& params, FitWorkspace& ws,
                  Fit& fit) {
  const MsacOutcome o = msac(pl, Span<const Index>(cand), params, fit.model, ws.strided);
  fit.iterations = o.iterations;
  fit.status = o.status;
  return o.status == Status::ok;
}

// The rounds every fit runs after the sampling: the model's inliers among `round_cand`, refitted
// on them (`refit()`, false to stop), until the inliers settle or after `rounds` refits; then the
// inliers among all candidates `cand` (round_cand may be a subset of them). Fewer than
// `min_inliers` stops the rounds; the return value says whether the final inliers have as many.
template <class Plugin, class Refit>
bool refine_in_rounds(const Plugin& pl, typename Plugin::Model& model, const std::vector<Index>& cand,
                      const std::vector<Index>& round_cand, double threshold, int rounds, std::size_t min_inliers,
                      Refit&& refit, std::vector<Index>& inliers) {
  select_inliers(pl, model, round_cand, threshold, inliers);
  for (int round = 0; round < rounds; ++round) {
    if (inliers.size() < min_inliers) break;
    const std::size_t before = inliers.size();
    if (!refit()) break;
    select_inliers(pl, model, round_cand, threshold, inliers);
    if (inliers.size() == before) break;  // settled
  }
  if (&round_cand != &cand) select_inliers(pl, model, cand, threshold, inliers);
  return inliers.size() >= min_inliers;
}

}  // namespace

namespace fit_detail {

// Ascending doubles by an LSD radix sort on their bits (positive: the sign bit set; negative: all
// bits flipped, so that the unsigned keys order as the values do), eight bits a pass, `buf` as the
// second array. The same sequence as std::sort for finite values other than a mix of -0 and +0
// (ordered -0 first here, in no set order by std::sort: equal values either way). Cheaper than the
// comparison sort for the thousands of values of a cylinder's inliers along its axis.
void sort_ascending(std::vector<double>& v, std::vector<std::uint64_t>& buf) {
  const std::size_t n = v.size();
  if (n < 256) {
    std::sort(v.begin(), v.end());
    return;
  }
  buf.resize(2 * n);
  std::uint64_t* a = buf.data();
  std::uint64_t* b = a + n;
  for (std::size_t k = 0; k < n; ++k) {
    std::uint64_t u;
    std::memcpy(&u, &v[k], sizeof u);
    a[k] = (u >> 63) ? ~u : (u | (std::uint64_t(1) << 63));
  }
  for (int shift = 0; shift < 64; shift += 8) {
    std::size_t count[257] = {};
    for (std::size_t k = 0; k < n; ++k) ++count[((a[k] >> shift) & 0xFF) + 1];
    if (count[((a[0] >> shift) & 0xFF) + 1] == n) continue;  // one digit everywhere: nothing moves
    for (int d = 0; d < 256; ++d) count[d + 1] += count[d];
    for (std::size_t k = 0; k < n; ++k) b[count[(a[k] >> shift) & 0xFF]++] = a[k];
    std::swap(a, b);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint64_t u = (a[k] >> 63) ? (a[k] & ~(std::uint64_t(1) << 63)) : ~a[k];
    std::memcpy(&v[k], &u, sizeof u);
  }
}


bool plane_from_sums(const PlaneSums& ps, Plane& m, Eigen::Vector3d& centroid, Eigen::Matrix3d& basis,
                     Eigen::Vector3d* scatter) {
  if (!(ps.n >= 3.0)) return false;
  const Eigen::Vector3d S(ps.s[0], ps.s[1], ps.s[2]);
  Eigen::Matrix3d SS;
  SS << ps.ss[0], ps.ss[1], ps.ss[2], ps.ss[1], ps.ss[3], ps.ss[4], ps.ss[2], ps.ss[4], ps.ss[5];
  centroid = ps.shift + S / ps.n;
  const Eigen::Matrix3d C = SS - S * S.transpose() / ps.n;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  if (es.info() != Eigen::Success || !(es.eigenvalues()(1) > 0.0)) return false;
  Eigen::Vector3d nrm = es.eigenvectors().col(0);
  if (nrm.dot(m.normal) < 0.0) nrm = -nrm;  // keep the hypothesis' orientation
  m.normal = nrm;
  m.d = -nrm.dot(centroid);
  basis = es.eigenvectors();
  if (scatter) *scatter = es.eigenvalues().cwiseMax(0.0);
  return true;
}

}  // namespace fit_detail

bool plane_through(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, Plane& m) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double len = n.norm();
  // Collinear (or coincident) samples span no plane: |n| = |ab| |ac| sin(angle at a).
  if (!(len > 0.0) || !(len * len > 1e-10 * (b - a).squaredNorm() * (c - a).squaredNorm())) return false;
  m.normal = n / len;
  m.d = -m.normal.dot(a);
  return true;
}


bool least_squares_plane(const PlaneSums& sums, Plane& m) {
  Eigen::Vector3d centroid;
  Eigen::Matrix3d basis;
  Plane out = m;
  if (!fit_detail::plane_from_sums(sums, out, centroid, basis)) return false;
  m = out;
  return true;
}

namespace fit_detail {

template <class Scalar>
bool least_squares_plane(PointSpan<Scalar> pts, const std::vector<Index>& in, Plane& m, Eigen::Vector3d& centroid,
                         Eigen::Matrix3d& basis, Eigen::Vector3d* sums) {
  if (in.size() < 3) return false;
  // One pass, relative to the first point (a point of the cloud: no cancellation).
  PlaneSums ps;
  ps.shift = pts.col(in.front()).template cast<double>();
  for (const Index i : in) ps.add(pts.col(i).template cast<double>());
  return plane_from_sums(ps, m, centroid, basis, sums);
}

template bool least_squares_plane<float>(PointSpan<float>, const std::vector<Index>&, Plane&, Eigen::Vector3d&,
                                         Eigen::Matrix3d&, Eigen::Vector3d*);
#if SURFGRASP_WITH_DOUBLE
template bool least_squares_plane<double>(PointSpan<double>, const std::vector<Index>&, Plane&, Eigen::Vector3d&,
                                          Eigen::Matrix3d&, Eigen::Vector3d*);
#endif

template <class Scalar>
bool algebraic_sphere(PointSpan<Scalar> pts, const std::vector<Index>& in, Sphere& s) {
  // |p|^2 = 2 c.p + k with k = r^2 - |c|^2: linear least squares in (c, k), the points centred
  // on their mean first (conditioning far from the origin).
  if (in.size() < 4) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Index i : in) mean += pts.col(i).template cast<double>();
  mean /= double(in.size());
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Vector4d b = Eigen::Vector4d::Zero();
  for (const Index i : in) {
    const Eigen::Vector3d q = pts.col(i).template cast<double>() - mean;
    const Eigen::Vector4d row(2.0 * q.x(), 2.0 * q.y(), 2.0 * q.z(), 1.0);
    A.noalias() += row * row.transpose();
    b.noalias() += row * q.squaredNorm();
  }
  const Eigen::LDLT<Eigen::Matrix4d> ldlt(A);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::Vector4d x = ldlt.solve(b);
  const double r2 = x(3) + x.head<3>().squaredNorm();
  if (!x.allFinite() || !(r2 > 0.0)) return false;
  s.center = mean + x.head<3>();
  s.radius = std::sqrt(r2);
  return true;
}

template bool algebraic_sphere<float>(PointSpan<float>, const std::vector<Index>&, Sphere&);
#if SURFGRASP_WITH_DOUBLE
template bool algebraic_sphere<double>(PointSpan<double>, const std::vector<Index>&, Sphere&);
#endif

double sphere_residual(const Sphere& s, const Eigen::Vector3d& p, double* J) { return sphere_residual_inline(s, p, J); }

double cylinder_residual(const Cylinder& c, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                         const Eigen::Vector3d& p, double* J) {
  return cylinder_residual_inline(c, e1, e2, p, J);
}


double cylinder_ransac_residual(const Cylinder& c, const Eigen::Vector3d& p, const Eigen::Vector3d& n, double cos_max) {
  return ransac_residual_inline(c, p, n, cos_max);
}

double sphere_msac_score(const Sphere& s, const double* x, std::size_t n, double t2, double bound, Index& inliers) {
  double score = 0.0;
  Index in = 0;
  for (std::size_t k = 0; k < n && score < bound; ++k) {
    const double r = std::abs((Eigen::Vector3d(x[k], x[n + k], x[2 * n + k]) - s.center).norm() - s.radius);
    const double r2 = r * r;
    if (r2 < t2) {
      score += r2;
      ++in;
    } else {
      score += t2;
    }
  }
  inliers = in;
  return score;
}

double cylinder_msac_score(const Cylinder& c, const double* x, std::size_t n, double cos_max, double t2, double bound,
                           Index& inliers) {
  // A point whose squared distance from the axis is outside (radius -/+ t)^2 by 1e-9 of it (far
  // beyond the rounding of the exact residual) is an outlier there too: it adds t2 without the
  // square root and the normals' division.
  const double t = std::sqrt(t2);
  const double hi2 = (c.radius + t) * (c.radius + t) * (1.0 + 1e-9);
  const double lo2 = c.radius > t ? (c.radius - t) * (c.radius - t) * (1.0 - 1e-9) : -1.0;
  Index in = 0;
  const auto term = [&](std::size_t k) {  // min(r^2, t2) of point k, counting the inliers
    const Eigen::Vector3d p(x[k], x[n + k], x[2 * n + k]);
    const Eigen::Vector3d w = radial_offset(c, p);
    const double s = dot3(w, w);
    double r2 = t2;
    if (s <= hi2 && s >= lo2) {
      const double r = ransac_residual_inline(c, p, Eigen::Vector3d(x[3 * n + k], x[4 * n + k], x[5 * n + k]), cos_max);
      r2 = r * r;
    }
    if (r2 < t2) {
      ++in;
      return r2;
    }
    return t2;
  };
  double sum = 0.0;
  for (std::size_t k = 0; k < n && sum < bound; ++k) sum += term(k);
  inliers = in;
  return sum;
}

// --- the cylinder LM's normal equations --------------------------------------------------------
// One point's row added to the sums as the LM's row loop adds it (levenberg_marquardt with
// AllColumns, or Columns<0b10011> along a fixed axis).
inline void add_cylinder_row(const Cylinder& c, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                             const Eigen::Vector3d& p, bool fixed_axis, Eigen::Matrix<double, 5, 5>& JtJ,
                             Eigen::Matrix<double, 5, 1>& Jtr, double& ss) {
  double J[5];
  const double r = cylinder_residual_inline(c, e1, e2, p, J);
  for (int b = 0; b < 5; ++b) {
    if (fixed_axis && (b == 2 || b == 3)) continue;
    for (int a = 0; a <= b; ++a)
      if (!fixed_axis || (a != 2 && a != 3)) JtJ(a, b) += J[a] * J[b];
    Jtr(b) += J[b] * r;
  }
  ss += r * r;
}

double cylinder_normal_equations(const Cylinder& c, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                                 const double* x, std::size_t n, bool fixed_axis, Eigen::Matrix<double, 5, 5>& JtJ,
                                 Eigen::Matrix<double, 5, 1>& Jtr) {
  JtJ.setZero();
  Jtr.setZero();
  double ss = 0.0;
  // The first rows through the wide kernel where the CPU has one (src/simd/), the rest here.
  const double cyl[7] = {c.point.x(), c.point.y(), c.point.z(), c.axis.x(), c.axis.y(), c.axis.z(), c.radius};
  const double a[3] = {e1.x(), e1.y(), e1.z()}, b[3] = {e2.x(), e2.y(), e2.z()};
  simd::CylinderRowSums sums;
  std::size_t k = simd::cylinder_rows(cyl, a, b, x, n, fixed_axis, sums);
  if (k > 0) {
    for (int j = 0; j < 5; ++j) {
      for (int i = 0; i <= j; ++i) JtJ(i, j) = sums.JtJ[i][j];
      Jtr(j) = sums.Jtr[j];
    }
    ss = sums.ss;
    if (fixed_axis) {  // as the row loop, which never adds to them
      JtJ.row(2).setZero();
      JtJ.row(3).setZero();
      JtJ.col(2).setZero();
      JtJ.col(3).setZero();
      Jtr(2) = Jtr(3) = 0.0;
    }
  }
  for (; k < n; ++k) add_cylinder_row(c, e1, e2, Eigen::Vector3d(x[k], x[n + k], x[2 * n + k]), fixed_axis, JtJ, Jtr, ss);
  JtJ.triangularView<Eigen::StrictlyLower>() = JtJ.transpose();
  return ss;
}

}  // namespace fit_detail

template <class Scalar>
void fit_plane(PointSpan<Scalar> points, const RansacParams& params, FitWorkspace& ws, PlaneFit& out) {
  reset(out);
  if (!valid_params(params)) {
    out.status = Status::invalid_argument;
    return;
  }
  const std::vector<Index>& cand = finite_indices(points, ws.candidates);
  PlanePlugin<Scalar> pl{points};
  if (!sample_model(pl, cand, params, ws, out)) return;
  Eigen::Vector3d centroid;
  Eigen::Matrix3d basis;
  // The rounds on an evenly strided subset of score_subset points when there are more than twice
  // as many (a plane has 3 parameters: a thousand points pin them), then one more on every point.
  const std::vector<Index>* rounds_on =
      params.score_subset > 0 && cand.size() > 2 * static_cast<std::size_t>(params.score_subset)
          ? &strided_subset(cand, static_cast<std::size_t>(params.score_subset), ws.subset)
          : &cand;
  const auto refit = [&] { return fit_detail::least_squares_plane(points, out.inliers, out.model, centroid, basis); };
  const bool enough = refine_in_rounds(pl, out.model, cand, *rounds_on, params.threshold, params.refine_rounds, 3,
                                       refit, out.inliers);
  Eigen::Vector3d sums;
  if (!enough || !fit_detail::least_squares_plane(points, out.inliers, out.model, centroid, basis, &sums)) {
    out.status = Status::degenerate;
    return;
  }
  // Residual r_i = n . p_i + d; perturbing n by tilts a e1 + b e2 about the centroid and d by c:
  // dr/da = (p_i - centroid) . e1, dr/db = (p_i - centroid) . e2, dr/dc = 1. In the eigenbasis
  // of the scatter about the centroid, J^T J = diag(lambda_1, lambda_2, n) and the sum of
  // squared residuals is lambda_0: no further pass over the points.
  Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
  JtJ(0, 0) = sums(1);
  JtJ(1, 1) = sums(2);
  JtJ(2, 2) = double(out.inliers.size());
  const double ss = sums(0);
  out.rms = std::sqrt(ss / double(out.inliers.size()));
  out.covariance = covariance_from<3>(JtJ, ss, out.inliers.size());
}

template <class Scalar>
PlaneFit fit_plane(PointSpan<Scalar> points, const RansacParams& params) {
  FitWorkspace ws;
  PlaneFit out;
  fit_plane(points, params, ws, out);
  return out;
}

template <class Scalar>
void fit_sphere(PointSpan<Scalar> points, const RansacParams& params, const RadiusLimits& limits, FitWorkspace& ws,
                SphereFit& out) {
  reset(out);
  if (!valid_params(params) || !valid_limits(limits)) {
    out.status = Status::invalid_argument;
    return;
  }
  const std::vector<Index>& cand = finite_indices(points, ws.candidates);
  SpherePlugin<Scalar> pl{points, limits, &ws.scored};
  if (!sample_model(pl, cand, params, ws, out)) return;
  const auto f = [&points](const Sphere& s, Index i, double* J) {
    return sphere_residual_inline(s, points.col(i).template cast<double>(), J);
  };
  const auto apply = [&limits](Sphere& s, const Eigen::Matrix<double, 4, 1>& step) {
    s.center += step.head<3>();
    s.radius = std::clamp(s.radius + step(3), limits.min, limits.max);
  };
  Eigen::Matrix4d JtJ;
  double ss = 0.0;
  // The rounds run on an evenly strided subset of at most kRoundPoints candidates and refit
  // algebraically (one pass, no iterations; its slight bias on partial views only moves which
  // points count as inliers); then the inliers among all candidates, and the geometric LM on
  // every one of them.
  const std::vector<Index>& round_cand = strided_subset(cand, kRoundPoints, ws.subset);
  const auto refit = [&] {
    Sphere algebraic = out.model;
    if (!fit_detail::algebraic_sphere(points, out.inliers, algebraic) || algebraic.radius < limits.min ||
        algebraic.radius > limits.max)
      return false;
    out.model = algebraic;
    return true;
  };
  if (!refine_in_rounds(pl, out.model, cand, round_cand, params.threshold, params.refine_rounds + 1, 4, refit,
                        out.inliers)) {
    out.status = Status::degenerate;
    return;
  }
  // As the cylinder's: a radius at a limit stays there while the step pushes it past.
  const auto hold = [&limits](const Sphere& sp, int k, double s) {
    return k == 3 && ((sp.radius >= limits.max && s > 0.0) || (sp.radius <= limits.min && s < 0.0));
  };
  ss = levenberg_marquardt<4>(out.model, out.inliers, f, apply, JtJ, hold);
  out.rms = std::sqrt(ss / double(out.inliers.size()));
  out.covariance = covariance_from<4>(JtJ, ss, out.inliers.size());
}

template <class Scalar>
SphereFit fit_sphere(PointSpan<Scalar> points, const RansacParams& params, const RadiusLimits& limits) {
  FitWorkspace ws;
  SphereFit out;
  fit_sphere(points, params, limits, ws, out);
  return out;
}

namespace {
// What a cylinder fit is told beyond its points: nothing (free); the axis (hypotheses sampled
// along it); the axis and a start line (refined from there, nothing sampled); or a support (a
// free fit, straightened when it comes out standing).
struct CylinderMode {
  enum class Kind { free, along_axis, from_line, on_support };
  Kind kind = Kind::free;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // along_axis, from_line: the axis; on_support: the support's up
  Cylinder start{};                                 // from_line
  double max_tilt = 0.0;                            // on_support: tilts below this stand
  bool stands = false;                              // on_support, out: the fit came out standing
  bool fixed_axis() const { return kind == Kind::along_axis || kind == Kind::from_line; }
};

bool unit(const Eigen::Vector3d& v) { return v.allFinite() && std::abs(v.norm() - 1.0) < 1e-6; }

template <class Scalar>
bool valid_cylinder_request(PointSpan<Scalar> points, PointSpan<Scalar> normals, const RansacParams& params,
                            const RadiusLimits& limits, double max_normal_angle, const CylinderMode& mode) {
  if (!valid_params(params) || !valid_limits(limits) || normals.cols() != points.cols() ||
      !(max_normal_angle >= 0.0 && max_normal_angle < 1.5708))
    return false;
  switch (mode.kind) {
    case CylinderMode::Kind::free: return true;
    case CylinderMode::Kind::along_axis: return unit(mode.axis);
    case CylinderMode::Kind::from_line:
      return unit(mode.axis) && mode.start.point.allFinite() && std::isfinite(mode.start.radius);
    case CylinderMode::Kind::on_support: return unit(mode.axis) && mode.max_tilt >= 0.0;
  }
  return false;
}

// Levenberg-Marquardt on the cylinder's residuals. The step tilts the axis along a basis e1, e2
// orthogonal to the axis of the model it starts from, so the linearisation is always the local
// one: the Jacobian of a model takes that model's basis (kept for the last axis seen: an LM pass
// evaluates one model), and a step from a model moves along the same basis. A radius at a limit
// stays there while the step pushes it past: a flat patch of clutter takes the widest cylinder
// allowed, and its axis then settles in a few steps. Along a fixed axis the tilt is left out.
template <class Scalar>
struct CylinderRefiner {
  PointSpan<Scalar> points;
  RadiusLimits limits;
  bool fixed_axis = false;
  FitWorkspace& ws;
  Eigen::Vector3d e1{}, e2{}, basis_of = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Matrix<double, 5, 5> JtJ{};  // of the last model refined, in its axis's basis

  void basis(const Eigen::Vector3d& axis) {
    if (axis.x() == basis_of.x() && axis.y() == basis_of.y() && axis.z() == basis_of.z()) return;
    basis_of = axis;
    e1 = axis.unitOrthogonal();
    e2 = axis.cross(e1);
  }

  // Refine `model` on the points `on`; the sum of squared residuals. The points are copied out
  // contiguously in double, and the normal equations summed four points at a time
  // (fit_detail::cylinder_normal_equations).
  double refine(Cylinder& model, const std::vector<Index>& on) {
    const std::size_t m = on.size();
    ws.refined.resize(3 * m);
    double* col = ws.refined.data();
    for (std::size_t k = 0; k < m; ++k)
      for (int d = 0; d < 3; ++d) col[std::size_t(d) * m + k] = double(points(d, on[k]));
    const auto equations = [this, col, m](const Cylinder& c, Eigen::Matrix<double, 5, 5>& A, Eigen::Matrix<double, 5, 1>& g) {
      basis(c.axis);
      return fit_detail::cylinder_normal_equations(c, e1, e2, col, m, fixed_axis, A, g);
    };
    const auto apply = [this](Cylinder& c, const Eigen::Matrix<double, 5, 1>& s) {
      basis(c.axis);
      c.point += s(0) * e1 + s(1) * e2;
      if (!fixed_axis) c.axis = (c.axis + s(2) * e1 + s(3) * e2).normalized();
      c.radius = std::clamp(c.radius + s(4), limits.min, limits.max);
    };
    const auto hold = [this](const Cylinder& c, int k, double s) {
      return k == 4 && ((c.radius >= limits.max && s > 0.0) || (c.radius <= limits.min && s < 0.0));
    };
    return fit_internal::levenberg_marquardt_with<5>(model, equations, apply, JtJ, hold);
  }
};

// The middle and the length of the inliers' longest gap-free run along the axis (a gap: more than
// 2 cm, or 20 times the median spacing, without an inlier), trimmed: the finite cylinder the
// fitted surface covers.
template <class Scalar>
void inlier_extent(PointSpan<Scalar> points, FitWorkspace& ws, CylinderFit& out) {
  std::vector<double>& along = ws.along;
  along.resize(out.inliers.size());
  for (std::size_t k = 0; k < out.inliers.size(); ++k)
    along[k] = (points.col(out.inliers[k]).template cast<double>() - out.model.point).dot(out.model.axis);
  fit_detail::sort_ascending(along, ws.sort_keys);
  std::vector<double>& gaps = ws.gaps;
  gaps.resize(along.size() - 1);
  for (std::size_t k = 1; k < along.size(); ++k) gaps[k - 1] = along[k] - along[k - 1];
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
  const double max_gap = std::max(0.02, 20.0 * gaps[gaps.size() / 2]);
  std::size_t best_begin = 0, best_end = 0, begin = 0;
  for (std::size_t k = 1; k <= along.size(); ++k) {
    if (k == along.size() || along[k] - along[k - 1] > max_gap) {
      if (k - begin > best_end - best_begin) {
        best_begin = begin;
        best_end = k;
      }
      begin = k;
    }
  }
  // Stray points of the infinite surface (clutter within the threshold of it) can continue the
  // run past the ends a few at a time: the ends are the run's 0.5 % and 99.5 % points.
  const std::size_t trim = (best_end - best_begin) / 200;
  const double lo = along[best_begin + trim], hi = along[best_end - 1 - trim];
  out.model.center = out.model.point + 0.5 * (lo + hi) * out.model.axis;
  out.model.point = out.model.center;
  out.model.height = hi - lo;
}

template <class Scalar>
void fit_cylinder_impl(PointSpan<Scalar> points, PointSpan<Scalar> normals, const RansacParams& params,
                       const RadiusLimits& limits, double max_normal_angle, CylinderMode& mode, FitWorkspace& ws,
                       CylinderFit& out);

// A free fit on a support that came out standing (unpolished): the standing fit from the line
// along the support's normal through the axis's point at the inliers' middle replaces it, or,
// when that fails (too few inliers about that line), the free fit after all, whole.
template <class Scalar>
void straighten_on_support(PointSpan<Scalar> points, PointSpan<Scalar> normals, const RansacParams& params,
                           const RadiusLimits& limits, double max_normal_angle, CylinderMode& mode, FitWorkspace& ws,
                           CylinderFit& out) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Index i : out.inliers) mean += points.col(i).template cast<double>();
  mean /= double(out.inliers.size());
  CylinderMode line;
  line.kind = CylinderMode::Kind::from_line;
  line.axis = mode.axis;
  line.start = out.model;
  line.start.point += (mean - line.start.point).dot(line.start.axis) * line.start.axis;
  const int drawn = out.iterations;  // the free fit's hypotheses: the standing fit draws none
  fit_cylinder_impl(points, normals, params, limits, max_normal_angle, line, ws, out);
  mode.stands = out.status == Status::ok;
  if (mode.stands) {
    out.iterations = drawn;
    return;
  }
  CylinderMode free;
  fit_cylinder_impl(points, normals, params, limits, max_normal_angle, free, ws, out);
}

template <class Scalar>
void fit_cylinder_impl(PointSpan<Scalar> points, PointSpan<Scalar> normals, const RansacParams& params,
                       const RadiusLimits& limits, double max_normal_angle, CylinderMode& mode, FitWorkspace& ws,
                       CylinderFit& out) {
  reset(out);
  if (!valid_cylinder_request(points, normals, params, limits, max_normal_angle, mode)) {
    out.status = Status::invalid_argument;
    return;
  }
  const std::vector<Index>& cand = finite_indices(points, ws.candidates, &normals);
  const Eigen::Vector3d* fixed_axis = mode.fixed_axis() ? &mode.axis : nullptr;
  CylinderPlugin<Scalar> pl{points,    normals, limits, max_normal_angle > 0.0 ? std::cos(max_normal_angle) : -1.0,
                            fixed_axis, &ws.scored};
  if (mode.kind == CylinderMode::Kind::from_line) {  // the line through the start's point along the axis
    out.model.point = mode.start.point;
    out.model.axis = mode.axis;
    out.model.radius = std::clamp(mode.start.radius, limits.min, limits.max);
  } else if (!sample_model(pl, cand, params, ws, out)) {
    return;
  }
  CylinderRefiner<Scalar> lm{points, limits, fixed_axis != nullptr, ws};
  double ss = 0.0;
  // The rounds select among an evenly strided subset of at most kRoundCandidates candidates and
  // refit on at most kRoundPoints of those inliers; then come the inliers among all candidates, and
  // the polish on every one of them.
  const std::vector<Index>& round_cand = strided_subset(cand, kRoundCandidates, ws.round_candidates);
  const auto refit = [&] {
    ss = lm.refine(out.model, strided_subset(out.inliers, kRoundPoints, ws.subset));
    return true;
  };
  if (!refine_in_rounds(pl, out.model, cand, round_cand, params.threshold, params.refine_rounds + 1, 5, refit,
                        out.inliers)) {
    out.status = Status::degenerate;
    return;
  }
  if (mode.kind == CylinderMode::Kind::on_support &&
      std::acos(std::min(1.0, std::abs(out.model.axis.dot(mode.axis)))) < mode.max_tilt) {
    straighten_on_support(points, normals, params, limits, max_normal_angle, mode, ws, out);
    return;
  }
  // The polish on every inlier starts where the rounds settled. Its J^T J is that of the final
  // model, in the final axis's basis (the covariance's tilt rows).
  ss = lm.refine(out.model, out.inliers);
  inlier_extent(points, ws, out);
  out.rms = std::sqrt(ss / double(out.inliers.size()));
  out.covariance = covariance_from<5>(lm.JtJ, ss, out.inliers.size());
}

// The public forms' modes.
CylinderMode free_cylinder() { return CylinderMode{}; }
CylinderMode along_axis(const Eigen::Vector3d& axis) {
  CylinderMode m;
  m.kind = CylinderMode::Kind::along_axis;
  m.axis = axis;
  return m;
}
CylinderMode from_line(const Eigen::Vector3d& axis, const Cylinder& start) {
  CylinderMode m;
  m.kind = CylinderMode::Kind::from_line;
  m.axis = axis;
  m.start = start;
  return m;
}
}  // namespace

template <class Scalar>
void fit_cylinder(PointSpan<Scalar> points, PointSpan<Scalar> normals, const RansacParams& params,
                  const RadiusLimits& limits, double max_normal_angle, FitWorkspace& ws, CylinderFit& out) {
  CylinderMode mode = free_cylinder();
  fit_cylinder_impl(points, normals, params, limits, max_normal_angle, mode, ws, out);
}

template <class Scalar>
CylinderFit fit_cylinder(PointSpan<Scalar> points, PointSpan<Scalar> normals, const RansacParams& params,
                         const RadiusLimits& limits, double max_normal_angle) {
  FitWorkspace ws;
  CylinderFit out;
  fit_cylinder(points, normals, params, limits, max_normal_angle, ws, out);
  return out;
}

template <class Scalar>
void fit_cylinder_with_axis(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Eigen::Vector3d& axis,
                            const RansacParams& params, const RadiusLimits& limits, double max_normal_angle,
                            FitWorkspace& ws, CylinderFit& out) {
  CylinderMode mode = along_axis(axis);
  fit_cylinder_impl(points, normals, params, limits, max_normal_angle, mode, ws, out);
}

template <class Scalar>
void fit_cylinder_with_axis(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Eigen::Vector3d& axis,
                            const Cylinder& start, const RansacParams& params, const RadiusLimits& limits,
                            double max_normal_angle, FitWorkspace& ws, CylinderFit& out) {
  CylinderMode mode = from_line(axis, start);
  fit_cylinder_impl(points, normals, params, limits, max_normal_angle, mode, ws, out);
}

template <class Scalar>
void fit_cylinder_on_support(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Eigen::Vector3d& up,
                             double max_tilt, const RansacParams& params, const RadiusLimits& limits,
                             double max_normal_angle, FitWorkspace& ws, CylinderFit& out, bool& stands) {
  CylinderMode mode;
  mode.kind = CylinderMode::Kind::on_support;
  mode.axis = up;
  mode.max_tilt = max_tilt;
  fit_cylinder_impl(points, normals, params, limits, max_normal_angle, mode, ws, out);
  stands = mode.stands;
}

template <class Scalar>
CylinderFit fit_cylinder_with_axis(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Eigen::Vector3d& axis,
                                   const RansacParams& params, const RadiusLimits& limits, double max_normal_angle) {
  FitWorkspace ws;
  CylinderFit out;
  fit_cylinder_with_axis(points, normals, axis, params, limits, max_normal_angle, ws, out);
  return out;
}

template <class Scalar>
Status stand_on_support(PointSpan<Scalar> points, const Plane& support, std::vector<double>& heights,
                        Cylinder& cy) {
  const Eigen::Vector3d& n = support.normal;
  const double along = n.dot(cy.axis);
  if (!(std::abs(along) > 1e-6)) return Status::degenerate;
  const Eigen::Vector3d foot = cy.point - ((n.dot(cy.point) + support.d) / along) * cy.axis;
  heights.clear();
  for (Index i = 0; i < points.cols(); ++i)
    if (is_valid_point(points.col(i))) heights.push_back((points.col(i).template cast<double>() - foot).dot(cy.axis));
  if (heights.empty()) return Status::empty_input;
  const auto k = static_cast<std::size_t>(0.998 * double(heights.size() - 1));
  std::nth_element(heights.begin(), heights.begin() + static_cast<std::ptrdiff_t>(k), heights.end());
  cy.height = std::max(heights[k], 1e-3);
  cy.center = foot + 0.5 * cy.height * cy.axis;
  cy.point = cy.center;
  return Status::ok;
}

#define SURFGRASP_INSTANTIATE_FIT(S)                                                                  \
  template PlaneFit fit_plane<S>(PointSpan<S>, const RansacParams&);                                \
  template SphereFit fit_sphere<S>(PointSpan<S>, const RansacParams&, const RadiusLimits&);         \
  template CylinderFit fit_cylinder<S>(PointSpan<S>, PointSpan<S>, const RansacParams&, const RadiusLimits&, double); \
  template CylinderFit fit_cylinder_with_axis<S>(PointSpan<S>, PointSpan<S>, const Eigen::Vector3d&,              \
                                                 const RansacParams&, const RadiusLimits&, double);               \
  template void fit_plane<S>(PointSpan<S>, const RansacParams&, FitWorkspace&, PlaneFit&);                     \
  template void fit_sphere<S>(PointSpan<S>, const RansacParams&, const RadiusLimits&, FitWorkspace&, SphereFit&); \
  template void fit_cylinder<S>(PointSpan<S>, PointSpan<S>, const RansacParams&, const RadiusLimits&, double,   \
                                FitWorkspace&, CylinderFit&);                                                  \
  template void fit_cylinder_with_axis<S>(PointSpan<S>, PointSpan<S>, const Eigen::Vector3d&, const RansacParams&, \
                                          const RadiusLimits&, double, FitWorkspace&, CylinderFit&);          \
  template void fit_cylinder_with_axis<S>(PointSpan<S>, PointSpan<S>, const Eigen::Vector3d&, const Cylinder&,    \
                                          const RansacParams&, const RadiusLimits&, double, FitWorkspace&,    \
                                          CylinderFit&);                                                      \
  template void fit_cylinder_on_support<S>(PointSpan<S>, PointSpan<S>, const Eigen::Vector3d&, double,             \
                                           const RansacParams&, const RadiusLimits&, double, FitWorkspace&,   \
                                           CylinderFit&, bool&);                                          \
  template Status stand_on_support<S>(PointSpan<S>, const Plane&, std::vector<double>&, Cylinder&);
SURFGRASP_INSTANTIATE_FIT(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_INSTANTIATE_FIT(double)
#endif
#undef SURFGRASP_INSTANTIATE_FIT

}  // namespace surfgrasp
