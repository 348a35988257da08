// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// A simulated Kinect v1 depth camera: pinhole ray casting of analytic shapes, axial noise
/// after Nguyen, Izadi & Lovell (2012) and disparity quantisation. The output is an organized
/// cloud in the camera frame (x right, y down, z forward), NaN where nothing is seen.
///
/// Noise model (REFERENCE.md): sigma_z(z, theta) = 0.0012 + 0.0019 (z - 0.4)^2
///   + (0.0001 / sqrt(z)) theta^2 / (pi/2 - theta)^2, theta the incidence angle, then depth is
/// turned into disparity f b / z, rounded to 1/8 pixel and turned back (about 3 mm steps at 1 m).
/// Not modelled yet: lateral edge noise and the projector's shadows.

#include <vector>

#include "surfgrasp/sim/shapes.hpp"

namespace surfgrasp::sim {

/// Pinhole intrinsics; defaults are a common Kinect v1 calibration (REFERENCE.md).
struct PinholeCamera {
  Index width = 640;
  Index height = 480;
  double fx = 525.0, fy = 525.0;  ///< focal lengths (px)
  double cx = 319.5, cy = 239.5;  ///< principal point (px)
};

/// Depth-noise settings of the simulated sensor.
struct KinectNoise {
  bool axial = true;                ///< Gaussian axial noise sigma_z(z, theta)
  bool quantize = true;             ///< disparity quantisation
  double baseline = 0.075;          ///< IR projector to camera (m)
  double disparity_step = 0.125;    ///< disparity resolution (px)
  double min_depth = 0.5;           ///< nearer returns are dropped (m)
  double max_depth = 4.0;           ///< farther returns are dropped (m)
  /// Incidence angles above this return nothing (rad): the sensor sees no grazing surfaces.
  double max_incidence = 1.45;
};

/// Axial noise standard deviation (m) at depth z (m) and incidence angle theta (rad).
double kinect_axial_sigma(double z, double theta);

/// One rendered frame.
struct DepthFrame {
  Index width = 0, height = 0;
  Eigen::Matrix3Xd points;       ///< width*height points, row-major, camera frame, NaN = no return
  std::vector<Index> shape_id;   ///< index into the shape list per pixel, -1 = no return
};

/// Ray-cast `shapes` from a camera at pose `T_world_camera` and apply `noise` with `seed`.
DepthFrame render_depth(const std::vector<Shape>& shapes, const PinholeCamera& camera,
                        const Eigen::Isometry3d& T_world_camera, const KinectNoise& noise,
                        std::uint64_t seed);

/// Pose of a camera at `eye` looking at `target` with image "up" as close to `up` as possible
/// (camera frame: x right, y down, z forward).
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                          const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace surfgrasp::sim
