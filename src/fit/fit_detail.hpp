// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// The fits' building blocks: residuals and their Jacobians, the MSAC scorers, the LM's normal
// equations, the box fit's robust extremes and dense cells, the radix sort. Internal to fit/ (not
// installed; the arrows check keeps other modules off fit_detail::), and shared with the tests'
// finite-difference and specification checks.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "surfgrasp/fit/box.hpp"
#include "surfgrasp/fit/primitives.hpp"

namespace surfgrasp::fit_detail {

// Of the primitive fits (primitives.cpp).
/// The least-squares plane of the summed points, as least_squares_plane, with its centroid, its
/// eigenvector basis (column 0 the normal) and the scatter's eigenvalues.
bool plane_from_sums(const PlaneSums& sums, Plane& m, Eigen::Vector3d& centroid, Eigen::Matrix3d& basis,
                     Eigen::Vector3d* scatter = nullptr);
/// The least-squares plane of points[indices] (PCA in double), keeping the side of `m.normal`;
/// also its centroid and eigenvector basis (column 0 the normal) and, in `sums`, the sums of
/// squared distances from the centroid along the basis (the scatter's eigenvalues, ascending).
/// One pass over the points. False for fewer than 3 points or a collinear set.
template <class Scalar>
bool least_squares_plane(PointSpan<Scalar> points, const std::vector<Index>& indices, Plane& m,
                         Eigen::Vector3d& centroid, Eigen::Matrix3d& basis, Eigen::Vector3d* sums = nullptr);
/// |p - c| - r and d/d(cx, cy, cz, r).
double sphere_residual(const Sphere& s, const Eigen::Vector3d& p, double* jacobian);
/// The algebraic (Kasa) sphere of points[indices]: least squares of |p|^2 = 2 c.p + r^2 - |c|^2,
/// one pass, centred on the mean; false for fewer than 4 points or a singular system.
template <class Scalar>
bool algebraic_sphere(PointSpan<Scalar> points, const std::vector<Index>& indices, Sphere& out);
/// dist(p, axis) - r and d/d(u, v, alpha, beta, r) for the perturbation point + u e1 + v e2,
/// axis + alpha e1 + beta e2 (to first order), radius + dr.
double cylinder_residual(const Cylinder& c, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                         const Eigen::Vector3d& p, double* jacobian);
/// RANSAC's distance of p to the cylinder's surface, +inf when cos_max > -1 and its normal n is
/// further than acos(cos_max) from the radial direction.
double cylinder_ransac_residual(const Cylinder& c, const Eigen::Vector3d& p, const Eigen::Vector3d& n, double cos_max);
/// MSAC's score of a cylinder over n points stored as six contiguous columns of `cols` (x, y, z,
/// then the normals' x, y, z): the sum of min(r^2, t2) for r = cylinder_ransac_residual, and the
/// count of r^2 < t2, added point after point in order. It stops once the sum reaches `bound` (the
/// value returned is then at least `bound`, the count unspecified). Points far outside the
/// threshold's shell skip the exact residual (their term is t2 either way).
double cylinder_msac_score(const Cylinder& c, const double* cols, std::size_t n, double cos_max, double t2,
                           double bound, Index& inliers);
/// MSAC's score of a sphere over n points stored as three contiguous columns of `cols` (x, y, z):
/// the sum of min(r^2, t2), r = |(p - c).norm() - radius|, added point after point in order (as
/// RANSAC's generic loop adds them), and the count of r^2 < t2; it stops once the sum reaches
/// `bound` (the value returned is then at least `bound`, the count unspecified).
double sphere_msac_score(const Sphere& s, const double* cols, std::size_t n, double t2, double bound,
                         Index& inliers);
/// The cylinder LM's normal equations over n points stored as three contiguous columns of `cols`
/// (x, y, z), with r and J of cylinder_residual in the basis e1, e2: J^T J and J^T r, each entry
/// of the upper triangle summed point after point in order (as the LM's row loop sums them),
/// mirrored; with `fixed_axis` the tilt's rows and columns (2, 3) are zeros, left out of the sums.
/// Returns the sum of r^2. Where the CPU has AVX, the first rows through a kernel (src/simd/) that
/// adds the same terms in the same order.
double cylinder_normal_equations(const Cylinder& c, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2,
                                 const double* cols, std::size_t n, bool fixed_axis,
                                 Eigen::Matrix<double, 5, 5>& JtJ, Eigen::Matrix<double, 5, 1>& Jtr);
/// Sort finite doubles ascending (an LSD radix sort on their bits, `buf` its scratch): the
/// sequence std::sort gives, except that -0 comes before +0 (equal values, in no set order there).
void sort_ascending(std::vector<double>& v, std::vector<std::uint64_t>& buf);

// Of the box fit (box.cpp).
/// The residual of the fit's LM for a point at (u, v) in the plane (about the footprint origin, in
/// the plane's fixed basis) and height z: the signed distance to the nearest of the five faces of
/// the box params = (yaw, s1, s2, s3, s4, h), and its gradient in those. `face` gets the index of
/// that face (0..3 the sides +x, -x, +y, -y of the yawed frame, 4 the top).
double box_residual(const double* params, double u, double v, double z, double* jacobian, int* face);
/// The same residual with the cosine and sine of the yaw given, and its gradient as the LM takes
/// it, sparse: the yaw's entry in `yaw_derivative` (the face's own entry is -1, the others 0).
double box_residual_row(const double* params, double cos_yaw, double sin_yaw, double u, double v, double z,
                        double& yaw_derivative, int& face);
/// The robust extreme of the footprint and height (step 2): of `v` sorted, at its upper or lower
/// end, the inner of (a) the last value with `support` more within `gap` of it (the middle value
/// when none has) and (b) the `trim` quantile (rank round(q (n - 1)), q = 1 - trim or trim).
/// Sorts only the end it reads when that suffices; reorders v. NaN for an empty v.
double robust_extreme(std::vector<double>& v, bool upper, std::size_t support, double gap, double trim);
/// Step 2's dense cells: ws.dense[k] marks the points (ws.u, ws.v, ws.z) whose `cell`-sized cube
/// holds at least a quarter of the 75th percentile of the occupied cubes' counts, and at least 2;
/// ws.cell_count[k] is the count of point k's cube. Counted on a dense grid over the occupied
/// cubes' box when it is small, else (or with `sorted_keys`) by sorting the cubes' keys: the same
/// marks and counts.
void dense_points(BoxWorkspace& ws, double cell, bool sorted_keys = false);

}  // namespace surfgrasp::fit_detail
