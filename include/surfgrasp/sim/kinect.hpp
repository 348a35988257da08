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
///
/// The artefacts of real frames (REFERENCE.md, "Sensor facts"), each switched on by its own flag
/// (all off by default, so that the simulated data sets stay what they are) and each drawing from
/// a random stream of its own, so that switching one on changes nothing the others draw:
/// - projector shadows: a pixel whose surface point the IR projector (projector_x along the
///   camera's x) cannot see has no depth, so objects cast a band on what is behind them, on the
///   side away from the projector, about f b (1/z_front - 1/z_back) pixels wide;
/// - grazing dropouts: beyond dropout_start from the normal a return is lost with a probability
///   rising linearly to 1 at dropout_end (70-75 deg on a real Kinect v1);
/// - flying pixels: a pixel on the near side of a depth jump (a 4-neighbour edge_jump deeper, or
///   with no return) mixes foreground and background with probability flying_fraction: its depth
///   becomes z_near + a (z_far - z_near), a uniform in (0, 1), along its own ray;
/// - lateral edge noise: a pixel within one pixel of a depth jump takes the depth the sensor
///   measured a Gaussian lateral_sigma_px (0.8-3 px on a Kinect v1) away, rounded to a pixel, so
///   silhouettes are ragged;
/// - dark dropouts: the speckle's return signal s = albedo (1 - specular) cos(theta) (z_ref / z)^2
///   of the shape's SurfaceMaterial falls with depth and incidence; below signal_start a return
///   is lost with a probability rising linearly to 1 at signal_end;
/// - specular dropouts: where a shiny surface's normal is within specular_lobe of the half-way
///   vector between the directions to the camera and to the projector, the mirrored pattern
///   saturates the camera and the return is lost with probability `specular`.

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

  bool projector_shadows = false;
  double projector_x = 0.075;  ///< the IR projector's offset along the camera's x (m)
  bool grazing_dropout = false;
  double dropout_start = 1.134;  ///< rad (65 deg): no dropout below
  double dropout_end = 1.309;    ///< rad (75 deg): every return lost above
  bool flying_pixels = false;
  double edge_jump = 0.02;        ///< a depth jump this large (m) between 4-neighbours is an edge
  double flying_fraction = 0.5;   ///< of the near-side edge pixels
  bool lateral_edge_noise = false;
  double lateral_sigma_px = 1.0;  ///< px
  bool dark_dropout = false;
  double signal_reference_depth = 2.0;  ///< z_ref (m): a white surface facing the sensor there has s = 1
  double signal_start = 0.15;           ///< no dark dropout above this signal
  double signal_end = 0.05;             ///< every return lost below it
  bool specular_dropout = false;
  double specular_lobe = 0.1;  ///< rad (5.7 deg): half-width of the saturated highlight

  /// Every artefact on, with the defaults above.
  static KinectNoise with_artefacts() {
    KinectNoise n;
    n.projector_shadows = n.grazing_dropout = n.flying_pixels = n.lateral_edge_noise = true;
    n.dark_dropout = n.specular_dropout = true;
    return n;
  }
};

/// Axial noise standard deviation (m) at depth z (m) and incidence angle theta (rad).
double kinect_axial_sigma(double z, double theta);

/// The probability that a return from `material` at depth z (m) and incidence theta (rad) is lost
/// to a weak signal (the dark dropout above), whether or not `noise.dark_dropout` is on.
double kinect_dark_loss(const SurfaceMaterial& material, double z, double theta, const KinectNoise& noise);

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
