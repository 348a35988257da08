// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

// A bounding-volume hierarchy over a mesh's triangles, for the simulator's ray caster (internal).
//
// Built top-down: a node's triangles are split at the median of their centroids along the
// longest axis of the centroids' bounds, down to leaves of at most kLeafSize triangles. Rays are
// traced in double precision, the near child first, with slab tests against the nodes' boxes and
// Moller-Trumbore against the triangles. Triangles are hit on their edges too (barycentric
// tolerance 1e-12), so that a ray between two triangles of a closed mesh does not leak through.

#include <vector>

#include <Eigen/Geometry>

#include "surfgrasp/sim/mesh.hpp"

namespace surfgrasp::sim::detail {

class Bvh {
 public:
  static constexpr int kLeafSize = 4;

  explicit Bvh(const TriangleMesh& mesh);

  /// Nearest hit with t > t_min: its t and triangle, or false.
  bool nearest(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double& t, int& triangle) const;
  /// Number of triangles hit with t > 0.
  Index count(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const;
  /// Nearest point of the surface to p: the squared distance.
  double nearest_squared_distance(const Eigen::Vector3d& p) const;

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int first = 0;  // leaf: first index in order_; inner: index of the left child
    int count = 0;  // leaf: number of triangles; inner: 0 (the right child is left + 1)
  };
  void build(const std::vector<Eigen::Vector3d>& centroids);
  bool hit_triangle(int tri, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double& t) const;

  const TriangleMesh& mesh_;
  std::vector<int> order_;  // triangle indices, leaves' ranges contiguous
  std::vector<Node> nodes_;
};

}  // namespace surfgrasp::sim::detail
