// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Euclidean clustering with PCL's semantics (EuclideanClusterExtraction): fixed-radius region
/// growing over the kd-tree; two points are in one cluster when a chain of points joins them
/// with every step shorter than the tolerance. Clusters outside [min_size, max_size] are
/// dropped; the rest are returned largest first (ties: smallest first index first), each with
/// its indices ascending.
///
/// grid_clusters() does the same on an organized cloud with the image grid for neighbours: two
/// points are linked when they are at most `window` pixels apart (in x and in y) and closer than
/// the tolerance, and a cluster is a connected component of these links (union-find). It differs
/// from the kd-tree's clusters only where two surfaces are closer than the tolerance in space but
/// more than `window` pixels apart in the image, that is, behind a hole of the depth image wider
/// than the window; docs/scene.md compares the two.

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

/// Cluster the finite points of an organized cloud (`width` x `height`, row-major) that are listed
/// in `subset` (all finite points when `subset` is empty), with the image grid for neighbours.
/// @param window neighbours are searched this many pixels away in x and y (>= 1)
/// @return invalid_argument when width * height != points.cols(), window < 1 or the parameters are
/// out of range; empty_input when no point qualifies
template <class Scalar>
Clusters grid_clusters(PointSpan<Scalar> points, Index width, Index height, Span<const Index> subset,
                       const ClusterParams<Scalar>& params, int window = 2) {
  detail::check_scalar<Scalar>();
  Clusters out;
  const Index n = static_cast<Index>(points.cols());
  if (!(params.tolerance > Scalar(0)) || params.min_size < 0 || params.max_size < params.min_size || window < 1 ||
      width <= 0 || height <= 0 || width * height != n) {
    out.status = Status::invalid_argument;
    return out;
  }
  // parent[i] = -1: not clustered; otherwise the union-find forest over the pixels.
  std::vector<Index> parent(static_cast<std::size_t>(n), -1);
  Index eligible = 0;
  const auto take = [&](Index i) {
    if (i < 0 || i >= n || parent[static_cast<std::size_t>(i)] >= 0 || !is_finite_point(points.col(i))) return;
    parent[static_cast<std::size_t>(i)] = i;
    ++eligible;
  };
  if (subset.empty())
    for (Index i = 0; i < n; ++i) take(i);
  else
    for (const Index i : subset) take(i);
  if (eligible == 0) {
    out.status = Status::empty_input;
    return out;
  }
  const auto find = [&parent](Index i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      const Index up = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
      parent[static_cast<std::size_t>(i)] = up;  // path halving
      i = up;
    }
    return i;
  };
  const Scalar t2 = params.tolerance * params.tolerance;
  for (Index y = 0; y < height; ++y) {
    for (Index x = 0; x < width; ++x) {
      const Index i = y * width + x;
      if (parent[static_cast<std::size_t>(i)] < 0) continue;
      const auto p = points.col(i);
      // The forward half of the window: every pair is visited once.
      for (Index dy = 0; dy <= window && y + dy < height; ++dy) {
        for (Index dx = dy == 0 ? 1 : -window; dx <= window; ++dx) {
          const Index xx = x + dx;
          if (xx < 0 || xx >= width) continue;
          const Index j = (y + dy) * width + xx;
          if (parent[static_cast<std::size_t>(j)] < 0) continue;
          if ((points.col(j) - p).squaredNorm() >= t2) continue;
          const Index a = find(i), b = find(j);
          if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
        }
      }
    }
  }
  // Gather the components; a root is its component's smallest index, so ascending roots come in
  // the order of their first points.
  std::vector<Index> slot(static_cast<std::size_t>(n), -1);
  std::vector<Cluster> all;
  for (Index i = 0; i < n; ++i) {
    if (parent[static_cast<std::size_t>(i)] < 0) continue;
    const Index r = find(i);
    Index& s = slot[static_cast<std::size_t>(r)];
    if (s < 0) {
      s = static_cast<Index>(all.size());
      all.emplace_back();
    }
    all[static_cast<std::size_t>(s)].indices.push_back(i);
  }
  for (auto& c : all) {
    const auto size = static_cast<Index>(c.indices.size());
    if (size >= params.min_size && size <= params.max_size) out.clusters.push_back(std::move(c));
  }
  std::stable_sort(out.clusters.begin(), out.clusters.end(), [](const Cluster& a, const Cluster& b) {
    return a.indices.size() > b.indices.size();
  });
  return out;
}

}  // namespace surfgrasp
