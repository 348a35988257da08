// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Analytic surfaces for the simulator and the tests: a plane patch, a sphere, a capped
/// cylinder and a box, each with a rigid pose. They can be sampled uniformly by area (with
/// Gaussian noise along the normal) and intersected with rays (for the depth camera in
/// sim/kinect.hpp). All in double; cast the result to the scalar you test.

#include <vector>

#include <Eigen/Geometry>

#include "surfgrasp/core/point_span.hpp"
#include "surfgrasp/sim/random.hpp"

namespace surfgrasp::sim {

/// Kind of analytic surface.
enum class ShapeType : std::uint8_t { plane, sphere, cylinder, box };

/// An analytic surface in its own frame, placed in the world by `T_world_shape`.
/// - plane: the rectangle |x| <= size.x/2, |y| <= size.y/2 of z = 0, normal +z
/// - sphere: radius size.x about the origin
/// - cylinder: radius size.x, axis z, |z| <= size.y/2; with caps when `capped`
/// - box: the box |x| <= size.x/2, |y| <= size.y/2, |z| <= size.z/2
struct Shape {
  ShapeType type = ShapeType::sphere;
  Eigen::Vector3d size = Eigen::Vector3d(0.05, 0.0, 0.0);  ///< see above (m)
  Eigen::Isometry3d T_world_shape = Eigen::Isometry3d::Identity();
  bool capped = true;  ///< cylinder only: include the two end discs

  static Shape plane(double sx, double sy, const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  static Shape sphere(double r, const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  static Shape cylinder(double r, double h, bool capped = true,
                        const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  static Shape box(double sx, double sy, double sz,
                   const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());

  /// Total area of the sampled surface (m^2).
  double area() const;
};

/// Points sampled on a surface with their true normals (outward), 3xN each.
struct SurfaceSample {
  Eigen::Matrix3Xd points;
  Eigen::Matrix3Xd normals;
};

/// `count` points uniform by area on `shape`, each moved by N(0, noise_sigma) along its normal.
SurfaceSample sample_surface(const Shape& shape, Index count, double noise_sigma, Rng& rng);

/// First intersection of the ray origin + t dir (t > t_min) with `shape`, in world coordinates.
/// @param[out] t ray parameter of the hit
/// @param[out] normal outward unit normal at the hit
/// @return true on a hit
bool intersect(const Shape& shape, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
               double t_min, double& t, Eigen::Vector3d& normal);

}  // namespace surfgrasp::sim
