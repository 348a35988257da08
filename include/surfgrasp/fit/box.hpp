// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Oriented box standing on a support plane, fitted to a single partial view (docs/fitting.md).
///
/// A box on a table has one face on the table, so it is a footprint rectangle in the plane plus a
/// height. The fit works in the plane's frame (u, v in the plane, z the height above it):
///
/// 1. yaw: from the side-face normals (their horizontal directions, angle taken modulo 90 deg, a
///    circular mean of 4 * angle); without normals, the minimum-area rectangle of the points'
///    projected convex hull;
/// 2. footprint: the extremes of the projected points along the two yawed axes (the top face,
///    when seen, reaches every edge; the side faces lie on them), and the height: the top. Stray
///    points are left out three times: only points in well-filled 1 cm cells count, an extreme
///    must have `edge_support` more points within `edge_gap` of it, and `trim` of the points
///    beyond it;
/// 3. Levenberg-Marquardt on the distance of each inlier to the nearest of the five faces that are
///    not on the table, r = max(x - s1, -s2 - x, y - s3, -s4 - y, z - h), over
///    (yaw, s1, s2, s3, s4, h). A side face seen by fewer than `min_face_points` points (the far
///    sides of a single view) keeps its footprint position: nothing in the data could move it.
///
/// The bottom is the support plane, not the lowest observed point, so a box whose foot is hidden or
/// cut by the segmentation's height band still gets its true height.

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "surfgrasp/fit/primitives.hpp"

namespace surfgrasp {

struct BoxFitParams {
  double threshold = 0.01;          ///< inlier distance to the box's surface (m)
  double edge_gap = 0.002;          ///< footprint and height: an extreme needs edge_support points within this (m)
  int edge_support = 4;
  double trim = 0.0015;             ///< ... and at least this fraction of the points beyond it
  double side_normal_max = 0.5;     ///< a point whose |normal . up| is below this is on a side face
  Index min_face_points = 30;       ///< a side face with fewer inliers (on it) keeps its footprint position
  int refine_rounds = 3;            ///< LM, re-select inliers, LM again ...
};

/// Faces of a fitted box, as bits of BoxFit::faces_seen.
enum BoxFace : std::uint8_t {
  box_face_pos_x = 1,  ///< +axis 0
  box_face_neg_x = 2,  ///< -axis 0
  box_face_pos_y = 4,  ///< +axis 1
  box_face_neg_y = 8,  ///< -axis 1
  box_face_top = 16,
};

/// The covariance is that of (yaw about axis 2, the positions of the +x, -x, +y, -y faces along
/// their axes, the height), in the reported axes; the rows and columns of a face that was not seen
/// (not in faces_seen) are NaN: its position is the footprint's, not a measurement.
struct BoxFit : FitResult<Box, 6> {
  std::uint8_t faces_seen = 0;  ///< BoxFace bits of the faces the LM measured
};

/// Fit a box standing on `support` (normal pointing up, towards the box) to `points`.
/// @param normals unit normals, one per point, or an empty span (0 columns): then the yaw comes
/// from the hull, and faces are counted by distance alone
/// @return status ok; too_few_points (fewer than 10 finite points); degenerate (no extent);
/// invalid_argument (parameters, or a normals span of the wrong size)
template <class Scalar>
BoxFit fit_box(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Plane& support,
               const BoxFitParams& params = {});

/// Scratch memory of the box fit (see FitWorkspace): reused call after call, the fit allocates
/// nothing once it has grown to the largest cluster. Its contents are of no use to the caller.
struct BoxWorkspace {
  std::vector<Index> finite, inliers, kept, subset;       ///< positions among the finite points
  std::vector<double> u, v, z, nu, nv, x, y, xd, yd, zd;  ///< the points in the plane's frame
  std::vector<std::uint8_t> side, dense;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> cell_keys;
  std::vector<std::uint32_t> cell_count, counts, cell_index, cell_grid;
  std::array<std::vector<double>, 4> along, up;  ///< per side face
  std::vector<Eigen::Vector2d> hull_points, hull;
  std::vector<std::pair<double, double>> rects;
  std::vector<double> starts, heights;
  FitWorkspace face;   ///< the support-less overload's face plane
  PlaneFit face_fit;
};

/// The same fit into `out`, with the scratch in `ws`.
template <class Scalar>
void fit_box(PointSpan<Scalar> points, PointSpan<Scalar> normals, const Plane& support, const BoxFitParams& params,
             BoxWorkspace& ws, BoxFit& out);

/// Fit a box without a known support: the support is taken parallel to the cluster's largest face
/// (a RANSAC plane, normal turned towards `viewpoint`) through the cluster's far side (its
/// lowest point along that normal). Right for a box seen from the side of one of its faces.
template <class Scalar>
BoxFit fit_box(PointSpan<Scalar> points, PointSpan<Scalar> normals,
               const Eigen::Vector3d& viewpoint = Eigen::Vector3d::Zero(), const BoxFitParams& params = {},
               std::uint64_t seed = 1);


}  // namespace surfgrasp
