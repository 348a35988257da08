// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Depth images to organized point clouds, and depth-to-colour registration: the pure part of a
/// capture adapter (docs/capture.md). Part of the core library: no OpenNI, no allocation.
///
/// Pixel (u, v) (column, row; the centre of the top-left pixel is (0, 0)) with depth z > 0 becomes
/// the point x = (u - cx) z / fx, y = (v - cy) z / fy, z in the camera frame: z forward along the
/// optical axis, x right, y down in the image (the frame of the simulator and of PCL's OpenNI
/// grabber). Point (u, v) is column u + v * width of the output, so the cloud is organized like
/// the image. A depth of 0 (the sensor's "no return"), a non-finite one, or one outside
/// [min_depth, max_depth] gives a NaN point.

#include <cmath>
#include <cstdint>

#include <Eigen/Geometry>

#include "surfgrasp/core/point_span.hpp"
#include "surfgrasp/core/types.hpp"

namespace surfgrasp {

/// Pinhole intrinsics of a depth (or colour) camera, in pixels.
struct CameraIntrinsics {
  Index width = 640;
  Index height = 480;
  double fx = 525.0, fy = 525.0;  ///< focal lengths (px)
  double cx = 319.5, cy = 239.5;  ///< principal point (px)

  /// The Kinect v1 depth camera at 640x480 (REFERENCE.md's common calibration); at other
  /// resolutions (OpenNI's 320x240 modes) the same lens, scaled.
  static CameraIntrinsics kinect_v1(Index width = 640, Index height = 480) {
    CameraIntrinsics k;
    const double s = double(width) / 640.0;
    k.width = width;
    k.height = height;
    k.fx = k.fy = 525.0 * s;
    k.cx = 319.5 * s + 0.5 * (s - 1.0);  // the same optical axis through the scaled pixel grid
    k.cy = 239.5 * s + 0.5 * (s - 1.0);
    return k;
  }
  /// From a horizontal and a vertical field of view (rad), as OpenNI reports them; the principal
  /// point at the image centre.
  static CameraIntrinsics from_field_of_view(Index width, Index height, double hfov, double vfov);

  /// Positive sizes and finite, positive focal lengths.
  bool valid() const noexcept {
    return width > 0 && height > 0 && fx > 0.0 && fy > 0.0 && fx < 1e9 && fy < 1e9 && std::isfinite(cx) &&
           std::isfinite(cy);
  }
};

/// Which depths count (m).
struct DepthRange {
  double min_depth = 0.0;   ///< nearer depths give NaN (0: keep every positive depth)
  double max_depth = 1e9;   ///< farther depths give NaN
};

/// Convert a depth image of `intrinsics.width * intrinsics.height` pixels, row-major, in sensor
/// units (uint16, `metres_per_unit` metres each: 0.001 for OpenNI's millimetre mode, 0.0001 for its
/// 100 um mode) to points.
/// @param[out] points one column per pixel, caller-owned (width * height columns)
/// @return the number of finite points; -1 (nothing written) when the sizes disagree, the
/// intrinsics are invalid or metres_per_unit is not positive.
template <class Scalar>
Index depth_to_points(Span<const std::uint16_t> depth, const CameraIntrinsics& intrinsics, double metres_per_unit,
                      MutablePointSpan<Scalar> points, const DepthRange& range = {});

/// The same for a float depth image in metres (NaN or 0: no return).
template <class Scalar>
Index depth_to_points(Span<const float> depth_m, const CameraIntrinsics& intrinsics, MutablePointSpan<Scalar> points,
                      const DepthRange& range = {});

/// Depth-to-colour registration: for each point (depth camera frame), the colour pixel that sees
/// it, as u + v * color.width, or -1 (NaN point, behind the colour camera, outside its image, or
/// hidden: another point nearer the colour camera lands on the same colour pixel; the nearer one
/// keeps it). `T_color_depth` takes depth-frame points to the colour camera's frame.
/// @param[out] color_index one per point, caller-owned
/// @param[out] zbuffer color.width * color.height floats of scratch, caller-owned (no allocation)
/// @return the number of points given a colour pixel; -1 when sizes disagree or the intrinsics
/// are invalid.
template <class Scalar>
Index register_depth_to_color(PointSpan<Scalar> points, const Eigen::Isometry3d& T_color_depth,
                              const CameraIntrinsics& color, Span<Index> color_index, Span<float> zbuffer);

}  // namespace surfgrasp
