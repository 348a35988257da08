// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Triangle meshes for the simulator: real scanned objects (Wavefront OBJ files such as the
/// Google Scanned Objects in ../shared/meshes/gso) rendered by the simulated Kinect like the
/// analytic shapes.
///
/// - `TriangleMesh` is the plain value: vertices and 0-based triangles.
/// - `read_obj` / `parse_obj` read the `v` and `f` lines of an OBJ file; a malformed file is
///   rejected whole, with the file, the line and the reason.
/// - `MeshSurface` is a mesh made ready to ray cast (a bounding-volume hierarchy) and to sample
///   uniformly by area. It is immutable and shared by every `Shape` that places it in a scene.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "surfgrasp/core/random.hpp"
#include "surfgrasp/core/types.hpp"
#include "surfgrasp/io/cloud.hpp"

namespace surfgrasp::sim {

/// Vertices (metres) and triangles (0-based vertex indices, counter-clockwise seen from
/// outside on an outward-oriented mesh).
struct TriangleMesh {
  Eigen::Matrix3Xd vertices;
  std::vector<Eigen::Vector3i> triangles;
};

/// How the triangles share their edges.
struct MeshTopology {
  Index edges = 0;             ///< distinct undirected edges
  Index boundary_edges = 0;    ///< edges of one triangle only (holes, open rims)
  Index non_manifold_edges = 0;///< edges of three or more triangles
  /// Watertight: every edge is shared by exactly two triangles.
  bool closed() const { return edges > 0 && boundary_edges == 0 && non_manifold_edges == 0; }
};

/// The edge sharing of `mesh`.
MeshTopology mesh_topology(const TriangleMesh& mesh);
/// Total triangle area (m^2).
double mesh_area(const TriangleMesh& mesh);
/// Signed volume (m^3): positive for a closed, outward-oriented mesh; meaningless when open.
double mesh_volume(const TriangleMesh& mesh);

/// An icosahedron subdivided `levels` times (20 * 4^levels triangles), its vertices on the sphere
/// of `radius` about the origin: closed and outward-oriented.
TriangleMesh make_icosphere(double radius, int levels);

/// The most vertices or triangles an OBJ file may hold (2^24 each): far above any scanned object.
inline constexpr Index kMaxMeshElements = Index(1) << 24;

/// Parse an OBJ file's text. `v x y z [w]` lines give vertices and `f a b c ...` lines faces
/// (1-based or negative, relative indices; `a/t/n` forms keep the vertex index; a polygon of
/// more than three corners is cut into a fan of triangles). Comments, blank lines and the other
/// statements (vt, vn, o, g, s, usemtl, mtllib, l, p) are skipped.
/// Rejected whole, with `name`, the line number and the reason: a vertex that is not three
/// finite numbers, a face of fewer than three corners, an index of no vertex, a triangle that
/// uses one vertex twice, no triangle at all, more than kMaxMeshElements vertices or triangles.
/// @param out receives the mesh; untouched on failure
io::IoResult parse_obj(const char* text, std::size_t size, const std::string& name, TriangleMesh& out);

/// Read and parse an OBJ file; messages start with `path`.
io::IoResult read_obj(const std::string& path, TriangleMesh& out);

namespace detail {
class Bvh;
}  // namespace detail

/// A mesh ready to be ray cast and sampled: a bounding-volume hierarchy over its triangles and
/// a table of cumulative triangle areas. Build it once and share it (it is immutable).
class MeshSurface {
 public:
  /// Build the surface of `mesh`; nullptr when it has no triangle of positive area or an index
  /// out of range (a mesh from parse_obj always has valid indices).
  static std::shared_ptr<const MeshSurface> build(TriangleMesh mesh);
  ~MeshSurface();
  MeshSurface(const MeshSurface&) = delete;
  MeshSurface& operator=(const MeshSurface&) = delete;

  const TriangleMesh& mesh() const { return mesh_; }
  const MeshTopology& topology() const { return topology_; }
  double area() const { return area_; }
  /// Axis-aligned bounds of the vertices, in the mesh's frame.
  const Eigen::AlignedBox3d& bounds() const { return bounds_; }
  /// Distance from the mesh frame's origin to its farthest vertex.
  double bounding_radius() const { return radius_; }

  /// First hit of origin + t dir (t > t_min), mesh frame; `normal` is the triangle's unit normal
  /// by its winding (outward on an oriented mesh; the back of an open mesh is hit too).
  bool intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min, double& t,
                 Eigen::Vector3d& normal) const;
  /// Number of triangles that the ray origin + t dir (t > 0) crosses.
  Index crossings(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir) const;
  /// Distance to the nearest point of the surface, negative inside when the mesh is closed
  /// (inside: an odd number of crossings along a ray); unsigned when it is open.
  double signed_distance(const Eigen::Vector3d& p) const;
  /// A point uniform by area and its triangle's normal (three draws of `rng`).
  void sample(Rng& rng, Eigen::Vector3d& p, Eigen::Vector3d& n) const;

 private:
  MeshSurface();
  TriangleMesh mesh_;
  MeshTopology topology_{};
  double area_ = 0.0;
  double radius_ = 0.0;
  Eigen::AlignedBox3d bounds_;
  std::vector<double> cumulative_area_;
  std::unique_ptr<detail::Bvh> bvh_;
};

/// How an object rests on the table.
enum class RestPose : std::uint8_t {
  upright,  ///< the scan's own pose (z up): bottles stand, boxes lie on their largest face as scanned
  lying,    ///< turned 90 degrees about its longer horizontal axis or the other one (a coin toss)
  tilted,   ///< leaning 10-25 degrees about a random horizontal axis
};

/// "upright", "lying", "tilted".
const char* to_string(RestPose pose);

/// The pose of a mesh resting on the table top z = 0 in `pose`, with a random yaw, its bounds'
/// centre over `xy`: rotated, then lowered until its lowest vertex touches z = 0.
Eigen::Isometry3d rest_on_table(const MeshSurface& surface, RestPose pose, const Eigen::Vector2d& xy, Rng& rng);

}  // namespace surfgrasp::sim
