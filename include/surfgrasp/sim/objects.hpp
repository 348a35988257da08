// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Household objects for the simulator, and single objects on a table seen by the simulated
/// Kinect v1: the classifier's training and test data (docs/sim.md).
///
/// An object family draws a shape of household size and proportions (cartons, cereal boxes,
/// cans, bottles, cups, balls, fruit...), resting on a table top at world z = 0 (world z up),
/// with a random yaw. A capture renders it from a camera at a given distance, elevation and
/// azimuth, looking at the object, and segments the object cluster the way a table-top pipeline
/// does: the points more than `min_height` above the table, Euclidean clusters, the largest.

#include <vector>

#include "surfgrasp/core/primitive.hpp"
#include "surfgrasp/sim/kinect.hpp"

namespace surfgrasp::sim {

/// One family of objects.
struct ObjectFamily {
  const char* name;
  PrimitiveClass cls;
  bool in_scenes;  ///< drawn by make_table_scene when no family is named
};

/// Every family, in a fixed order (a family's index is its id).
Span<const ObjectFamily> object_families();
/// Index of the family called `name`, or -1.
Index find_object_family(std::string_view name);

/// A random object of family `family` resting on the table (z = 0, world z up) near the origin.
/// @return false for an unknown family.
bool make_object(Index family, Rng& rng, Shape& out);

/// Where the camera is: `distance` from the object's centre (m), `elevation` above the table
/// plane and `azimuth` about the vertical (rad).
struct View {
  double distance = 1.25;
  double elevation = 0.7;
  double azimuth = 0.0;
};

struct CaptureParams {
  PinholeCamera camera{};
  KinectNoise noise{};
  double min_height = 0.01;         ///< points this far above the table are the object's (m): SupportPlaneParams's
  double cluster_tolerance = 0.015; ///< Euclidean clustering step (m)
  Index min_cluster = 50;           ///< smaller captures count as failed
};

/// One object seen once.
struct ObjectCapture {
  Index family = -1;
  PrimitiveClass cls = PrimitiveClass::box;
  Shape object{};
  View view{};
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();
  Eigen::Matrix3Xf cluster;  ///< the segmented object points, camera frame
  Index frame_points = 0;    ///< valid points in the rendered window around the object
};

/// Draw an object of `family` and capture it from `view`; `seed` fixes the object and the noise.
/// @return ok; invalid_argument for an unknown family; too_few_points when the segmented cluster
/// is smaller than params.min_cluster.
Status capture_object(Index family, const View& view, std::uint64_t seed, const CaptureParams& params,
                      ObjectCapture& out);

/// Capture any `object` resting on the table (a scanned mesh placed by rest_on_table, say) of
/// class `cls` from `view`, as capture_object does; `seed` fixes the noise. `out.family` is -1.
/// @return ok; too_few_points when the segmented cluster is smaller than params.min_cluster.
Status capture_shape(const Shape& object, PrimitiveClass cls, const View& view, std::uint64_t seed,
                     const CaptureParams& params, ObjectCapture& out);

/// The table the objects stand on: a 1.6 x 1.0 m slab whose top is z = 0.
Shape table_top();

}  // namespace surfgrasp::sim
