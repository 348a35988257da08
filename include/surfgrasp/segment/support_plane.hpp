// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// The supporting plane of a table-top frame and the points standing on it.
///
/// Planes are extracted one after the other (RANSAC on a subset, least squares on every inlier,
/// inliers removed, next), keeping only those whose normal is within `max_tilt` of the `up`
/// hint. Of these, the support is the highest one (along up) that has at least
/// `min_relative_size` times the inliers of the largest: a table above a larger floor wins, a box
/// top does not. Its inliers are then cut to their largest connected patch (on a grid of
/// `extent_cell` in the plane), so that other surfaces crossing the plane (a wall, a shelf) do not
/// stretch it. The points on it are those between min_height and max_height above it and over its
/// extent (inside the convex hull of that patch, projected on the plane).

#include <cstdint>
#include <utility>
#include <vector>

#include "surfgrasp/fit/primitives.hpp"

namespace surfgrasp {

struct SupportPlaneParams {
  /// Rough "up" in the cloud's frame. The default is a sensor pitched 35 deg down at a table
  /// (x right, y down, z forward); give the true one (from the camera pose) when known.
  Eigen::Vector3d up = Eigen::Vector3d(0.0, -0.819152, -0.573576);
  double max_tilt = 0.45;           ///< rad between a support's normal and `up` (walls stay out)
  double extent_cell = 0.02;        ///< the support is the largest 8-connected patch of inliers on this grid (m)
  RansacParams ransac{};            ///< threshold 1 cm by default
  int max_planes = 4;               ///< planes extracted before choosing
  Index min_inliers = 500;          ///< smaller planes are not considered
  double min_relative_size = 0.2;   ///< of the largest horizontal plane's inliers
  Index ransac_subset = 30000;      ///< hypotheses are scored on at most this many points
  double min_height = 0.01;         ///< object points: at least this far above the plane (m)
  double max_height = 0.5;          ///< ... and at most this far
};

struct SupportPlane {
  Status status = Status::ok;  ///< ok; too_few_points; degenerate (no horizontal plane); invalid_argument
  Plane plane{};               ///< normal towards `up`
  std::vector<Index> inliers;  ///< points on the plane (indices into the input)
  std::vector<Index> above;    ///< points standing on it: the objects
  double rms = 0.0;            ///< of the inliers (m)
  int planes_found = 0;        ///< horizontal planes considered
};

template <class Scalar>
SupportPlane find_support_plane(PointSpan<Scalar> points, const SupportPlaneParams& params = {});

/// Scratch memory of find_support_plane (see FitWorkspace): reused frame after frame, the search
/// allocates nothing once it has grown to the largest frame. Its contents are of no use to the
/// caller.
struct SupportPlaneWorkspace {
  std::vector<Index> remaining, subset, rest, strided, patch;
  std::vector<Plane> planes;                      ///< the horizontal planes found
  std::vector<std::vector<Index>> plane_inliers;  ///< ... their inliers (as many lists as planes were ever found)
  std::vector<double> plane_rms;
  std::vector<std::uint64_t> keys, cells;
  std::vector<std::int32_t> component, of_inlier, row_of;
  std::vector<std::ptrdiff_t> stack;
  std::vector<Index> count;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> rows;
  std::vector<Eigen::Vector2d> flat, hull;
  std::vector<double> uv;  ///< the inliers' in-plane coordinates, two per point
  std::vector<double> edge_x, edge_y, edge_dx, edge_dy;  ///< the hull's edges, for the points above it
  std::vector<double> slab_lo, slab_hi;                  ///< the hull's slabs, for the same
  std::vector<double> local;  ///< the scoring subset, relative to a point on the plane: x, y, z planes
};

/// `out` as a default-constructed SupportPlane, keeping its lists' capacity.
inline void reset(SupportPlane& out) noexcept {
  out.status = Status::ok;
  out.plane = Plane{};
  out.inliers.clear();
  out.above.clear();
  out.rms = 0.0;
  out.planes_found = 0;
}

/// The same search into `out` (its lists keep their capacity), with the scratch in `ws`.
template <class Scalar>
void find_support_plane(PointSpan<Scalar> points, const SupportPlaneParams& params, SupportPlaneWorkspace& ws,
                        SupportPlane& out);

}  // namespace surfgrasp
