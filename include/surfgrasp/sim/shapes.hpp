// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Analytic surfaces for the simulator and the tests: a plane patch, a sphere, a capped
/// cylinder and a box, each with a rigid pose. They can be sampled uniformly by area (with
/// Gaussian noise along the normal) and intersected with rays (for the depth camera in
/// sim/kinect.hpp). All in double; cast the result to the scalar you test.

#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "surfgrasp/core/point_span.hpp"
#include "surfgrasp/sim/mesh.hpp"
#include "surfgrasp/sim/random.hpp"

namespace surfgrasp::sim {

/// Kind of surface: four analytic ones, three implicit ones (signed distance functions, ray-cast
/// by sphere tracing) for household objects that are not perfect primitives, and triangle meshes
/// (real scanned objects, ray-cast through a bounding-volume hierarchy).
enum class ShapeType : std::uint8_t { plane, sphere, cylinder, box, rounded_box, ellipsoid, revolved, mesh };

/// How a surface returns the IR projector's light: what the sensor's dark and specular dropouts
/// (sim/kinect.hpp) look at. The defaults are a matte, light surface (card, wood, plastic), which
/// neither dropout touches within the table-top range.
struct SurfaceMaterial {
  double ir_albedo = 0.7;  ///< diffuse reflectance at 830 nm, 0 (black velvet) to 1 (white paper)
  double specular = 0.0;   ///< fraction reflected as a mirror would: 0 matte, 1 polished metal
};

/// An analytic surface in its own frame, placed in the world by `T_world_shape`.
/// - plane: the rectangle |x| <= size.x/2, |y| <= size.y/2 of z = 0, normal +z
/// - sphere: radius size.x about the origin
/// - cylinder: radius size.x, axis z, |z| <= size.y/2; with caps when `capped`
/// - box: the box |x| <= size.x/2, |y| <= size.y/2, |z| <= size.z/2
/// - rounded_box: that box with its edges and corners rounded by `rounding` (m)
/// - ellipsoid: semi-axes size.x, size.y, size.z along x, y, z
/// - revolved: the solid swept by the closed polygon `profile` of (rho, z) points (rho >= 0,
///   the distance from the z axis) turning about z: cans, bottles, cups, open mugs. Edges on the
///   axis (rho = 0 at both ends) close the polygon and are not surface.
/// - mesh: the triangles of `surface` (sim/mesh.hpp), in their own frame
struct Shape {
  ShapeType type = ShapeType::sphere;
  Eigen::Vector3d size = Eigen::Vector3d(0.05, 0.0, 0.0);  ///< see above (m)
  Eigen::Isometry3d T_world_shape = Eigen::Isometry3d::Identity();
  bool capped = true;  ///< cylinder only: include the two end discs
  double rounding = 0.0;                   ///< rounded_box only (m)
  std::vector<Eigen::Vector2d> profile{};  ///< revolved only: (rho, z) polygon (m)
  std::shared_ptr<const MeshSurface> surface{};  ///< mesh only: shared, immutable
  SurfaceMaterial material{};

  static Shape plane(double sx, double sy, const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  static Shape sphere(double r, const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  static Shape cylinder(double r, double h, bool capped = true,
                        const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  static Shape box(double sx, double sy, double sz,
                   const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());

  static Shape rounded_box(double sx, double sy, double sz, double rounding,
                           const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  static Shape ellipsoid(double a, double b, double c,
                         const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  static Shape revolved(std::vector<Eigen::Vector2d> profile,
                        const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  /// A mesh; without a surface (nullptr) it is never hit, has no area and samples NaN.
  static Shape mesh(std::shared_ptr<const MeshSurface> surface,
                    const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());

  /// True for the implicit shapes (rounded_box, ellipsoid, revolved).
  bool implicit() const {
    return type == ShapeType::rounded_box || type == ShapeType::ellipsoid || type == ShapeType::revolved;
  }
  /// Total area of the sampled surface (m^2); NaN for the implicit shapes.
  double area() const;
  /// Radius of a ball about the shape's origin that contains it (m).
  double bounding_radius() const;
};

/// Points sampled on a surface with their true normals (outward), 3xN each.
struct SurfaceSample {
  Eigen::Matrix3Xd points;
  Eigen::Matrix3Xd normals;
};

/// Signed distance from a world point to the surface of `shape`, negative inside; for the
/// ellipsoid a lower bound on |distance| with the right sign (enough for sphere tracing).
/// Planes and open meshes have no inside: their distance is unsigned.
double signed_distance(const Shape& shape, const Eigen::Vector3d& p_world);

/// A closed (rho, z) polygon with every corner off the axis replaced by a circular arc of
/// radius `radius` (clipped to half the shorter adjacent edge) made of `segments` segments:
/// rounded rims and bottoms for revolved shapes.
std::vector<Eigen::Vector2d> round_profile(const std::vector<Eigen::Vector2d>& profile, double radius,
                                           int segments = 4);

/// `count` points uniform by area on `shape`, each moved by N(0, noise_sigma) along its normal.
/// Implicit shapes are sampled by projecting uniform points of their bounding cube onto the
/// surface: on the surface, but not uniform by area. Meshes are uniform by area, with the
/// triangles' normals.
SurfaceSample sample_surface(const Shape& shape, Index count, double noise_sigma, Rng& rng);

/// First intersection of the ray origin + t dir (t > t_min) with `shape`, in world coordinates.
/// @param[out] t ray parameter of the hit
/// @param[out] normal outward unit normal at the hit
/// @return true on a hit
bool intersect(const Shape& shape, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
               double t_min, double& t, Eigen::Vector3d& normal);

}  // namespace surfgrasp::sim
