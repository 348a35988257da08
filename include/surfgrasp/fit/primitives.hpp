// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Primitive fitting (Jain & Argall, Sec. V): RANSAC with MSAC scoring over minimal samples,
/// then Levenberg-Marquardt refinement on geometric distances over the inliers, for planes,
/// spheres and cylinders. Every fit returns its parameters, inliers, RMS residual and the
/// covariance of its minimal parameters, or a status saying why there is none.
///
/// - plane: 3 points, refined by least squares (PCA of the inliers: the exact geometric optimum);
///   covariance of (tilt about e1, tilt about e2, offset along n) at the inlier centroid.
/// - sphere: 4 points (the circumsphere), LM on r_i = |p_i - c| - r; covariance of (cx, cy, cz, r).
/// - cylinder: 2 points with normals (axis = n1 x n2, centre where the normal lines meet), LM on
///   r_i = dist(p_i, axis) - r with the axis kept unit and the radius inside its limits (so never
///   negative); covariance of (shift along e1, shift along e2, tilt about e1, tilt about e2, r),
///   e1, e2 a basis orthogonal to the axis.
///
/// Residuals are distances, not squared distances, so the fits have no bias towards small
/// radii. Radius limits are enforced inside the refinement too (PCL's refinement ignores them).

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "surfgrasp/core/point_span.hpp"
#include "surfgrasp/core/primitive.hpp"

namespace surfgrasp {

/// RANSAC settings shared by every model.
struct RansacParams {
  double threshold = 0.01;        ///< inlier distance (m)
  double confidence = 0.99;       ///< stop once a better model is this unlikely (MSAC early stop)
  int max_iterations = 2000;      ///< hard cap on hypotheses
  int min_iterations = 50;        ///< drawn even when the early stop says fewer suffice
  std::uint64_t seed = 1;         ///< every random choice comes from it
  int refine_rounds = 3;          ///< refine, re-select inliers, refine again ... (stops early once the inliers settle)
  Index score_subset = 1000;      ///< hypotheses are scored on at most this many points (0: all)
};

/// Parameters of a radius-bounded model (m); the refinement keeps the radius inside.
struct RadiusLimits {
  double min = 1e-4;
  double max = 1e3;
};

template <class Model, int Dof>
struct FitResult {
  Status status = Status::ok;  ///< ok; too_few_points; degenerate (no valid sample found); invalid_argument
  Model model{};
  std::vector<Index> inliers;  ///< indices into the input span
  double rms = 0.0;            ///< RMS geometric residual of the inliers (m)
  int iterations = 0;          ///< RANSAC hypotheses drawn
  Eigen::Matrix<double, Dof, Dof> covariance = Eigen::Matrix<double, Dof, Dof>::Zero();
};

using PlaneFit = FitResult<Plane, 3>;
using SphereFit = FitResult<Sphere, 4>;
using CylinderFit = FitResult<Cylinder, 5>;

/// Scratch memory of the fits. Pass the same one (and the same result) call after call, as a
/// frame loop does: a fit then allocates nothing once these and the result's `inliers` have grown
/// to the largest input seen. The contents between calls are of no use to the caller.
struct FitWorkspace {
  std::vector<Index> candidates;  ///< the finite points
  std::vector<Index> strided;     ///< RANSAC's scoring subset
  std::vector<Index> subset;      ///< the refinement rounds' subset
  std::vector<Index> round_candidates;  ///< the candidates a cylinder's rounds select among
  std::vector<double> along, gaps;  ///< a cylinder's inliers along its axis
  std::vector<std::uint64_t> sort_keys;  ///< the sort of `along`
  std::vector<double> scored;       ///< RANSAC's scoring subset, copied out contiguously (a cylinder's)
  std::vector<double> refined;      ///< the points an LM pass fits, copied out contiguously (a cylinder's)
};

/// Start a result over for a new fit, keeping the capacity of its inlier list.
template <class Model, int Dof>
void reset(FitResult<Model, Dof>& r) noexcept {
  r.status = Status::ok;
  r.model = Model{};
  r.inliers.clear();
  r.rms = 0.0;
  r.iterations = 0;
  r.covariance.setZero();
}

template <class Scalar>
PlaneFit fit_plane(PointSpan<Scalar> points, const RansacParams& params = {});
/// The same fit into `out`, with the scratch in `ws` (see FitWorkspace); likewise for every fit.
template <class Scalar>
void fit_plane(PointSpan<Scalar> points, const RansacParams& params, FitWorkspace& ws, PlaneFit& out);

template <class Scalar>
SphereFit fit_sphere(PointSpan<Scalar> points, const RansacParams& params = {}, const RadiusLimits& limits = {});
template <class Scalar>
void fit_sphere(PointSpan<Scalar> points, const RansacParams& params, const RadiusLimits& limits, FitWorkspace& ws,
                SphereFit& out);

/// @param normals one unit normal per point (NaN allowed: such points are not sampled)
/// @param max_normal_angle when > 0 (default 0.5 rad), an inlier's normal must also be within this angle (rad) of
/// the radial direction: points of the caps or of other surfaces are left out
template <class Scalar>
CylinderFit fit_cylinder(PointSpan<Scalar> points, PointSpan<Scalar> normals, const RansacParams& params = {},
                         const RadiusLimits& limits = {}, double max_normal_angle = 0.5);
template <class Scalar>
void fit_cylinder(PointSpan<Scalar> points, PointSpan<Scalar> normals, const RansacParams& params,
                  const RadiusLimits& limits, double max_normal_angle, FitWorkspace& ws, CylinderFit& out);

/// A cylinder whose axis direction is known (unit `axis`: a standing object's is the support's
/// normal): the same sampling and refinement with the tilt held, so only the axis position and the
/// radius are fitted. The covariance's tilt rows and columns are 0 (fixed, not measured).
template <class Scalar>
CylinderFit fit_cylinder_with_axis(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Eigen::Vector3d& axis,
                                   const RansacParams& params = {}, const RadiusLimits& limits = {},
                                   double max_normal_angle = 0.5);
template <class Scalar>
void fit_cylinder_with_axis(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Eigen::Vector3d& axis,
                            const RansacParams& params, const RadiusLimits& limits, double max_normal_angle,
                            FitWorkspace& ws, CylinderFit& out);
/// The same from a start instead of the sampling: the rounds begin with the inliers of the cylinder
/// of `start`'s radius about the line through start.point along `axis` (a free fit that came out
/// standing, say: it has found the object; the support's normal only straightens it). Status as
/// above; degenerate also when that start has fewer than 5 inliers. `iterations` is 0.
template <class Scalar>
void fit_cylinder_with_axis(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Eigen::Vector3d& axis,
                            const Cylinder& start, const RansacParams& params, const RadiusLimits& limits,
                            double max_normal_angle, FitWorkspace& ws, CylinderFit& out);

/// A cylinder on a support whose unit normal is `up`: the free fit's sampling and rounds; when they
/// leave its axis within `max_tilt` (rad) of `up`, a standing object, the fit_cylinder_with_axis
/// along `up` started from there (the free fit is then not polished: it would be dropped), and
/// `stands` is true; otherwise the free fit, polished, and `stands` is false (also when the
/// standing fit failed: the free fit is then run again, whole). Status as fit_cylinder's;
/// `iterations` counts the free fit's hypotheses either way.
template <class Scalar>
void fit_cylinder_on_support(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Eigen::Vector3d& up,
                             double max_tilt, const RansacParams& params, const RadiusLimits& limits,
                             double max_normal_angle, FitWorkspace& ws, CylinderFit& out, bool& stands);

/// A cylinder standing on `support` (normal up, towards the object): its finite extent, from the
/// plane to the object's top, replaces the one measured on the side's inliers (see Cylinder). The
/// bottom is the plane, since the lowest centimetre is cut with the table and the foot is often
/// hidden; the top is the 99.8th percentile of the points' heights along the axis above its foot
/// on the plane (a bottle's neck included: a gripper has to clear it; a few stray points do not
/// count), at least 1 mm. `heights` is scratch. The scene and fit_primitive apply it to every
/// standing cylinder.
/// @return ok; empty_input (no finite point); degenerate (the axis is within 1e-6 of parallel to
/// the plane: it does not stand). `cylinder` is unchanged unless ok.
template <class Scalar>
Status stand_on_support(PointSpan<Scalar> points, const Plane& support, std::vector<double>& heights,
                        Cylinder& cylinder);

// Building blocks of the plane fits, shared with the support plane (segment/). The other fits'
// blocks (residuals, scorers, the radix sort) are internal: src/fit/fit_detail.hpp.

/// The plane through three points; false when they are (nearly) collinear.
bool plane_through(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, Plane& out);
/// Running sums for a least-squares plane: the count, and the points' sum and outer products
/// relative to a fixed `shift` (a point near them, so that the differences carry no
/// cancellation).
struct PlaneSums {
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  double n = 0.0;
  double s[3] = {0.0, 0.0, 0.0};                 ///< sum of q = p - shift
  double ss[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};  ///< sum of q q^T: xx, xy, xz, yy, yz, zz
  /// Add q = p - shift.
  void add_shifted(const Eigen::Vector3d& q) {
    const double x = q.x(), y = q.y(), z = q.z();
    n += 1.0;
    s[0] += x, s[1] += y, s[2] += z;
    ss[0] += x * x, ss[1] += x * y, ss[2] += x * z, ss[3] += y * y, ss[4] += y * z, ss[5] += z * z;
  }
  void add(const Eigen::Vector3d& p) { add_shifted(p - shift); }
};
/// The least-squares plane of the summed points (PCA in double), keeping the side of `m.normal`
/// (the support plane's refinement, and the plane fit's). False, `m` unchanged, for fewer than 3
/// points or a collinear set.
bool least_squares_plane(const PlaneSums& sums, Plane& m);

}  // namespace surfgrasp
