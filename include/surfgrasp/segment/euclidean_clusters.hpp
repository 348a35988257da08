// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Euclidean clustering with PCL's semantics (EuclideanClusterExtraction): fixed-radius region
/// growing over the kd-tree; two points are in one cluster when a chain of points joins them
/// with every step shorter than the tolerance. Clusters outside [min_size, max_size] are
/// dropped; the rest are returned largest first (ties: smallest first index first), each with
/// its indices ascending.

#include <algorithm>
#include <vector>

#include "surfgrasp/core/kdtree.hpp"

namespace surfgrasp {

/// Parameters of euclidean_clusters().
template <class Scalar>
struct ClusterParams {
  Scalar tolerance = Scalar(0.02);  ///< maximum step between neighbours of one cluster (m), > 0
  Index min_size = 1;               ///< smallest cluster kept (points)
  Index max_size = std::numeric_limits<Index>::max();  ///< largest cluster kept (points)
};

/// One cluster: indices into the clustered PointSpan, ascending.
struct Cluster {
  std::vector<Index> indices;
};

/// Result of euclidean_clusters().
struct Clusters {
  Status status = Status::ok;     ///< ok, empty_input, invalid_argument
  std::vector<Cluster> clusters;  ///< largest first
};

/// Cluster the finite points of `points` with the tree built over the same span.
/// @note Non-finite points belong to no cluster. Allocates the result and one queue.
template <class Scalar>
Clusters euclidean_clusters(PointSpan<Scalar> points, const KdTree<Scalar>& tree,
                            const ClusterParams<Scalar>& params);

namespace detail {
template <class Scalar>
Clusters euclidean_clusters_impl(PointSpan<Scalar> points, const KdTree<Scalar>& tree,
                                 const ClusterParams<Scalar>& params) {
  Clusters out;
  if (!(params.tolerance > Scalar(0)) || params.min_size < 0 || params.max_size < params.min_size) {
    out.status = Status::invalid_argument;
    return out;
  }
  const Index n = static_cast<Index>(points.cols());
  if (tree.source_size() != n) {
    out.status = Status::invalid_argument;
    return out;
  }
  if (tree.size() == 0) {
    out.status = Status::empty_input;
    return out;
  }
  std::vector<std::uint8_t> seen(static_cast<std::size_t>(n), 0);
  std::vector<Index> queue;
  std::vector<Neighbor<Scalar>> nbrs;
  for (Index seed = 0; seed < n; ++seed) {
    if (seen[static_cast<std::size_t>(seed)] || !is_finite_point(points.col(seed))) continue;
    queue.clear();
    queue.push_back(seed);
    seen[static_cast<std::size_t>(seed)] = 1;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      tree.radius_unbounded(Vector3<Scalar>(points.col(queue[head])), params.tolerance, nbrs);
      for (const auto& nb : nbrs) {
        auto& s = seen[static_cast<std::size_t>(nb.index)];
        if (s) continue;
        s = 1;
        queue.push_back(nb.index);
      }
    }
    const Index size = static_cast<Index>(queue.size());
    if (size < params.min_size || size > params.max_size) continue;
    Cluster c;
    c.indices = queue;
    std::sort(c.indices.begin(), c.indices.end());
    out.clusters.push_back(std::move(c));
  }
  std::stable_sort(out.clusters.begin(), out.clusters.end(), [](const Cluster& a, const Cluster& b) {
    return a.indices.size() > b.indices.size();
  });
  return out;
}
}  // namespace detail

template <class Scalar>
Clusters euclidean_clusters(PointSpan<Scalar> points, const KdTree<Scalar>& tree,
                            const ClusterParams<Scalar>& params) {
  detail::check_scalar<Scalar>();
  return detail::euclidean_clusters_impl(points, tree, params);
}

}  // namespace surfgrasp
