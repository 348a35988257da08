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
#include <utility>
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

/// Scratch memory of the clusterings. Pass the same one (and the same Clusters) frame after
/// frame: clustering then allocates nothing once both have grown to the largest frame. The k-th
/// largest cluster is always written into out.clusters[k], so each list meets clusters of about
/// its size; those a frame does not use wait in `spare`, keeping their capacity.
template <class Scalar>
struct ClusterWorkspace {
  std::vector<Index> parent, slot, members;
  std::vector<Index> queue;  ///< the kd-tree clustering's growing cluster
  std::vector<Index> roots;  ///< the grid clustering's kept components, largest first
  std::vector<std::pair<Index, Index>> ranges;  ///< (offset into members, size) per kept cluster
  std::vector<std::uint8_t> seen;
  std::vector<Neighbor<Scalar>> neighbors;
  std::vector<Cluster> spare;
};

/// Cluster the finite points of `points` with the tree built over the same span.
/// @note Non-finite points belong to no cluster.
template <class Scalar>
Clusters euclidean_clusters(PointSpan<Scalar> points, const KdTree<Scalar>& tree,
                            const ClusterParams<Scalar>& params);
/// The same into `out`, with the scratch in `ws`.
template <class Scalar>
void euclidean_clusters(PointSpan<Scalar> points, const KdTree<Scalar>& tree, const ClusterParams<Scalar>& params,
                        ClusterWorkspace<Scalar>& ws, Clusters& out);

namespace detail {
// out.clusters resized to n (see resize_recycling), every one empty.
inline void resize_clusters(std::vector<Cluster>& v, std::size_t n, std::vector<Cluster>& spare) {
  resize_recycling(v, n, spare);
  for (Cluster& c : v) c.indices.clear();
}

template <class Scalar>
void euclidean_clusters_impl(PointSpan<Scalar> points, const KdTree<Scalar>& tree, const ClusterParams<Scalar>& params,
                             ClusterWorkspace<Scalar>& ws, Clusters& out) {
  out.status = Status::ok;
  const auto fail = [&](Status s) {
    resize_clusters(out.clusters, 0, ws.spare);
    out.status = s;
  };
  if (!(params.tolerance > Scalar(0)) || params.min_size < 0 || params.max_size < params.min_size)
    return fail(Status::invalid_argument);
  const Index n = static_cast<Index>(points.cols());
  if (tree.source_size() != n) return fail(Status::invalid_argument);
  if (tree.size() == 0) return fail(Status::empty_input);
  // The kept clusters' indices go to ws.members one after the other (ws.ranges says where), then
  // into out.clusters largest first.
  ws.members.clear();
  ws.ranges.clear();
  std::vector<std::uint8_t>& seen = ws.seen;
  seen.assign(static_cast<std::size_t>(n), 0);
  std::vector<Index>& queue = ws.queue;
  for (Index seed = 0; seed < n; ++seed) {
    if (seen[static_cast<std::size_t>(seed)] || !is_finite_point(points.col(seed))) continue;
    queue.clear();
    queue.push_back(seed);
    seen[static_cast<std::size_t>(seed)] = 1;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      tree.radius_unbounded(Vector3<Scalar>(points.col(queue[head])), params.tolerance, ws.neighbors);
      for (const auto& nb : ws.neighbors) {
        auto& s = seen[static_cast<std::size_t>(nb.index)];
        if (s) continue;
        s = 1;
        queue.push_back(nb.index);
      }
    }
    const Index size = static_cast<Index>(queue.size());
    if (size < params.min_size || size > params.max_size) continue;
    ws.ranges.emplace_back(static_cast<Index>(ws.members.size()), size);
    ws.members.insert(ws.members.end(), queue.begin(), queue.end());
  }
  // Largest first; of equal sizes, the earlier seed (the smaller first index) first.
  std::sort(ws.ranges.begin(), ws.ranges.end(), [](const std::pair<Index, Index>& a, const std::pair<Index, Index>& b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  });
  resize_clusters(out.clusters, ws.ranges.size(), ws.spare);
  for (std::size_t k = 0; k < ws.ranges.size(); ++k) {
    const auto first = ws.members.begin() + ws.ranges[k].first;
    std::vector<Index>& c = out.clusters[k].indices;
    c.assign(first, first + ws.ranges[k].second);
    std::sort(c.begin(), c.end());
  }
}
}  // namespace detail

template <class Scalar>
void euclidean_clusters(PointSpan<Scalar> points, const KdTree<Scalar>& tree, const ClusterParams<Scalar>& params,
                        ClusterWorkspace<Scalar>& ws, Clusters& out) {
  detail::check_scalar<Scalar>();
  detail::euclidean_clusters_impl(points, tree, params, ws, out);
}

template <class Scalar>
Clusters euclidean_clusters(PointSpan<Scalar> points, const KdTree<Scalar>& tree,
                            const ClusterParams<Scalar>& params) {
  ClusterWorkspace<Scalar> ws;
  Clusters out;
  euclidean_clusters(points, tree, params, ws, out);
  return out;
}

/// Cluster the finite points of an organized cloud (`width` x `height`, row-major) that are listed
/// in `subset` (all finite points when `subset` is empty), with the image grid for neighbours,
/// into `out`, with the scratch in `ws`.
/// @param window neighbours are searched this many pixels away in x and y (>= 1)
/// @return (in out.status) invalid_argument when width * height != points.cols(), window < 1 or the
/// parameters are out of range; empty_input when no point qualifies
template <class Scalar>
void grid_clusters(PointSpan<Scalar> points, Index width, Index height, Span<const Index> subset,
                   const ClusterParams<Scalar>& params, int window, ClusterWorkspace<Scalar>& ws, Clusters& out) {
  detail::check_scalar<Scalar>();
  out.status = Status::ok;
  const auto fail = [&](Status s) {
    detail::resize_clusters(out.clusters, 0, ws.spare);
    out.status = s;
  };
  const Index n = static_cast<Index>(points.cols());
  if (!(params.tolerance > Scalar(0)) || params.min_size < 0 || params.max_size < params.min_size || window < 1 ||
      width <= 0 || height <= 0 || width * height != n)
    return fail(Status::invalid_argument);
  // parent[i] = -1: not clustered; otherwise the union-find forest over the pixels.
  std::vector<Index>& parent = ws.parent;
  parent.assign(static_cast<std::size_t>(n), -1);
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
  if (eligible == 0) return fail(Status::empty_input);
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
  // The components' sizes at their roots (a root is its component's smallest index); the kept
  // roots ordered largest first, of equal sizes the smaller root first; each root's place in that
  // order (-1: out of the size range); then the indices into their clusters, ascending.
  std::vector<Index>& slot = ws.slot;
  slot.assign(static_cast<std::size_t>(n), 0);
  for (Index i = 0; i < n; ++i)
    if (parent[static_cast<std::size_t>(i)] >= 0) ++slot[static_cast<std::size_t>(find(i))];
  std::vector<Index>& roots = ws.roots;
  roots.clear();
  for (Index r = 0; r < n; ++r) {
    if (parent[static_cast<std::size_t>(r)] != r) continue;
    const Index size = slot[static_cast<std::size_t>(r)];
    if (size >= params.min_size && size <= params.max_size) roots.push_back(r);
  }
  std::sort(roots.begin(), roots.end(), [&slot](Index a, Index b) {
    const Index sa = slot[static_cast<std::size_t>(a)], sb = slot[static_cast<std::size_t>(b)];
    return sa != sb ? sa > sb : a < b;
  });
  detail::resize_clusters(out.clusters, roots.size(), ws.spare);
  for (std::size_t k = 0; k < roots.size(); ++k)
    out.clusters[k].indices.reserve(static_cast<std::size_t>(slot[static_cast<std::size_t>(roots[k])]));
  for (Index r = 0; r < n; ++r)
    if (parent[static_cast<std::size_t>(r)] == r) slot[static_cast<std::size_t>(r)] = -1;
  for (std::size_t k = 0; k < roots.size(); ++k) slot[static_cast<std::size_t>(roots[k])] = static_cast<Index>(k);
  for (Index i = 0; i < n; ++i) {
    if (parent[static_cast<std::size_t>(i)] < 0) continue;
    const Index s = slot[static_cast<std::size_t>(find(i))];
    if (s >= 0) out.clusters[static_cast<std::size_t>(s)].indices.push_back(i);
  }
}

template <class Scalar>
Clusters grid_clusters(PointSpan<Scalar> points, Index width, Index height, Span<const Index> subset,
                       const ClusterParams<Scalar>& params, int window = 2) {
  ClusterWorkspace<Scalar> ws;
  Clusters out;
  grid_clusters(points, width, height, subset, params, window, ws, out);
  return out;
}

}  // namespace surfgrasp
