// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// An object's footprint on its support plane: the convex hull of its points projected onto the
/// plane, the circle that fits the hull, how round the hull is, and how high the object rises.
///
/// It is the evidence the side of a flat object cannot give: a disc or a tuna can seen from above
/// shows its top, whose outline is its cross-section, and a side band too short for a cylinder fit.
/// - circle: the least-squares (Kasa) circle of the hull's vertices, each weighted by half the
///   length of its two edges (the outline by length, not by vertex count);
/// - circularity: 4 pi area / perimeter^2 of the hull: 1 for a disc, pi/4 = 0.785 for a square,
///   0.70 for a 2:1 rectangle;
/// - rms: of the vertices' distances to the circle, by the same weights;
/// - top: the median height above the plane of the points within 1.2 cm below the 99.8 %
///   quantile of the heights: the top face's height where it faces up (most of a flat object's
///   points are on it), robust to stray points and unbiased by the noise.

#include <vector>

#include <Eigen/Core>

#include "surfgrasp/core/point_span.hpp"
#include "surfgrasp/fit/primitives.hpp"

namespace surfgrasp {

struct Footprint {
  Status status = Status::degenerate;            ///< ok, empty_input, or degenerate (under 3 hull vertices)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< the circle's centre, on the plane (m)
  double radius = 0.0;                           ///< (m)
  double circularity = 0.0;
  double rms = 0.0;                              ///< (m)
  double area = 0.0;                             ///< of the hull (m^2)
  double top = 0.0;                              ///< height above the plane (m)
};

/// Memory of footprint(): kept between calls, so that a frame after the first allocates nothing.
struct FootprintWorkspace {
  std::vector<Eigen::Vector2d> projected, hull;
  std::vector<double> heights;
};

/// The footprint of the finite `points` on `support` (unit normal, n . p + d = 0).
template <class Scalar>
void footprint(PointSpan<Scalar> points, const Plane& support, FootprintWorkspace& ws, Footprint& out);

}  // namespace surfgrasp
