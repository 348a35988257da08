// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Euclidean clustering with PCL's semantics (EuclideanClusterExtraction, its fixed-radius region
/// growing): two points are in one cluster when a chain of points joins them with every step
/// shorter than the tolerance (found on a grid of cells, see euclidean_clusters()). Clusters
/// outside [min_size, max_size] are dropped; the rest are returned largest first (ties: smallest
/// first index first), each with its indices ascending.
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

#include "surfgrasp/core/neighbor_index.hpp"

namespace surfgrasp {

/// Parameters of euclidean_clusters().
struct ClusterParams {
  double tolerance = 0.02;  ///< maximum step between neighbours of one cluster (m), > 0; used in the cloud's Scalar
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
  detail::CellIndex<Scalar> grid;  ///< the kd-tree clustering's cells (see euclidean_clusters)
  std::vector<Scalar> grid_xyz;    ///< the finite points in the cells' order
  std::vector<Index> grid_index;   ///< and their indices
  std::vector<Index> size;         ///< points per component root
  std::vector<Index> pixels;       ///< the grid clustering's points, ascending
};

/// Cluster the finite points of `points` with the tree built over the same span.
///
/// The clusters are the connected components of "closer than the tolerance" (d^2 < t^2 in
/// Scalar, as the tree's radius search decides), whatever the tree's backend. They are found on
/// a grid of cubic cells of edge 0.999 t / sqrt(3) (in `ws`): the points of one cell are all
/// within t of each other, so each cell starts as one set, and two sets join when a pair of
/// their points across neighbouring cells is closer than t (union-find). When that grid cannot be
/// made (a cloud too wide for its row table at that edge), the clusters are grown breadth first
/// with the tree's radius search instead, with the same result.
/// @note Non-finite points belong to no cluster.
template <class Scalar>
Clusters euclidean_clusters(PointSpan<Scalar> points, const NeighborIndex<Scalar>& tree,
                            const ClusterParams& params);
/// The same into `out`, with the scratch in `ws`.
template <class Scalar>
void euclidean_clusters(PointSpan<Scalar> points, const NeighborIndex<Scalar>& tree, const ClusterParams& params,
                        ClusterWorkspace<Scalar>& ws, Clusters& out);

namespace detail {
// out.clusters resized to n (see resize_recycling), every one empty.
inline void resize_clusters(std::vector<Cluster>& v, std::size_t n, std::vector<Cluster>& spare) {
  resize_recycling(v, n, spare);
  for (Cluster& c : v) c.indices.clear();
}

// Path-halving find over ws.parent.
inline Index cluster_root(std::vector<Index>& parent, Index i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    const Index up = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    parent[static_cast<std::size_t>(i)] = up;
    i = up;
  }
  return i;
}

// Whether cells of edge e hold only points closer than t to each other (diagonal <= 0.9995 t).
template <class Scalar>
bool cluster_cells_narrow(Scalar e, Scalar t) {
  return std::sqrt(3.0) * static_cast<double>(e) <= 0.9995 * static_cast<double>(t);
}

// The grid's components (see euclidean_clusters): ws.slot[i] = the root of point i's component
// (a position in the grid's order), or -1 for a non-finite point; ws.size[root] = its points.
// Returns false, and decides nothing, when the cells cannot be made narrow enough.
template <class Scalar>
bool grid_components(PointSpan<Scalar> points, Scalar tolerance, ClusterWorkspace<Scalar>& ws) {
  const Index n = static_cast<Index>(points.cols());
  ws.grid_xyz.clear();
  ws.grid_index.clear();
  for (Index i = 0; i < n; ++i) {
    const auto p = points.col(i);
    if (!is_valid_point(p)) continue;
    ws.grid_xyz.insert(ws.grid_xyz.end(), {p(0), p(1), p(2)});
    ws.grid_index.push_back(i);
  }
  // A cell's diagonal is edge sqrt(3) = 0.999 t: 0.2 % below t in d^2, far more than rounding.
  const double t = static_cast<double>(tolerance);
  const auto edge = static_cast<Scalar>(0.999 * t / std::sqrt(3.0));
  if (!(edge > Scalar(0)) || !ws.grid.build(ws.grid_xyz, ws.grid_index, edge)) return false;
  // The row table widened the cells, or some points lie beyond the grid's faces (in face cells that
  // reach to infinity): a cell is then not sure to be one component.
  if (!cluster_cells_narrow(ws.grid.cell_edge(), tolerance) || ws.grid.open()) return false;
  const auto m = static_cast<Index>(ws.grid_index.size());
  std::vector<Index>& parent = ws.parent;
  parent.resize(static_cast<std::size_t>(m));
  ws.grid.for_each_cell([&](const std::uint32_t*, std::uint32_t begin, std::uint32_t end) {
    for (std::uint32_t s = begin; s < end; ++s) parent[s] = begin;
  });
  const Scalar t2 = tolerance * tolerance;
  const Scalar* xyz = ws.grid_xyz.data();
  const auto close = [&](std::uint32_t a, std::uint32_t b) {
    const Scalar dx = xyz[3 * std::size_t(a)] - xyz[3 * std::size_t(b)];
    const Scalar dy = xyz[3 * std::size_t(a) + 1] - xyz[3 * std::size_t(b) + 1];
    const Scalar dz = xyz[3 * std::size_t(a) + 2] - xyz[3 * std::size_t(b) + 2];
    return dx * dx + dy * dy + dz * dz < t2;
  };
  ws.grid.for_each_cell([&](const std::uint32_t* c, std::uint32_t a0, std::uint32_t a1) {
    ws.grid.block(c, t, [&](std::uint32_t b0, std::uint32_t b1) {
      for (std::uint32_t q = b0; q < b1; ++q) {
        if (q >= a0 && q < a1) continue;
        const Index ra = cluster_root(parent, a0);
        const Index rq = cluster_root(parent, q);
        if (ra == rq) continue;
        for (std::uint32_t p = a0; p < a1; ++p)
          if (close(p, q)) {
            parent[static_cast<std::size_t>(std::max(ra, rq))] = std::min(ra, rq);
            break;
          }
      }
    });
  });
  ws.size.assign(static_cast<std::size_t>(m), 0);
  ws.slot.assign(static_cast<std::size_t>(n), -1);
  for (Index s = 0; s < m; ++s) {
    const Index r = cluster_root(parent, s);
    ++ws.size[static_cast<std::size_t>(r)];
    ws.slot[static_cast<std::size_t>(ws.grid_index[static_cast<std::size_t>(s)])] = r;
  }
  return true;
}

// The kept components of grid_components() into ws.ranges / ws.members, each cluster's indices
// ascending, in the order of their smallest index (the breadth-first seeds' order).
template <class Scalar>
void gather_components(Index n, const ClusterParams& params, ClusterWorkspace<Scalar>& ws) {
  // ws.parent is reused: per root, its cluster's range (-1: not seen yet, -2: dropped).
  std::vector<Index>& at = ws.parent;
  std::fill(at.begin(), at.end(), Index(-1));
  Index total = 0;
  for (Index i = 0; i < n; ++i) {
    const Index r = ws.slot[static_cast<std::size_t>(i)];
    if (r < 0 || at[static_cast<std::size_t>(r)] != -1) continue;
    const Index size = ws.size[static_cast<std::size_t>(r)];
    if (size < params.min_size || size > params.max_size) {
      at[static_cast<std::size_t>(r)] = -2;
      continue;
    }
    at[static_cast<std::size_t>(r)] = static_cast<Index>(ws.ranges.size());
    ws.ranges.emplace_back(total, size);
    total += size;
  }
  ws.members.resize(static_cast<std::size_t>(total));
  // ws.size is reused: per range, the next free place.
  for (std::size_t k = 0; k < ws.ranges.size(); ++k) ws.size[k] = ws.ranges[k].first;
  for (Index i = 0; i < n; ++i) {
    const Index r = ws.slot[static_cast<std::size_t>(i)];
    if (r < 0) continue;
    const Index k = at[static_cast<std::size_t>(r)];
    if (k >= 0) ws.members[static_cast<std::size_t>(ws.size[static_cast<std::size_t>(k)]++)] = i;
  }
}

// Breadth-first growth with the tree's radius search (PCL's way), into ws.ranges / ws.members.
template <class Scalar>
void grow_clusters(PointSpan<Scalar> points, const NeighborIndex<Scalar>& tree, const ClusterParams& params,
                   ClusterWorkspace<Scalar>& ws) {
  const Index n = static_cast<Index>(points.cols());
  std::vector<std::uint8_t>& seen = ws.seen;
  seen.assign(static_cast<std::size_t>(n), 0);
  std::vector<Index>& queue = ws.queue;
  for (Index seed = 0; seed < n; ++seed) {
    if (seen[static_cast<std::size_t>(seed)] || !is_valid_point(points.col(seed))) continue;
    queue.clear();
    queue.push_back(seed);
    seen[static_cast<std::size_t>(seed)] = 1;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      tree.radius_unbounded(Vector3<Scalar>(points.col(queue[head])), static_cast<Scalar>(params.tolerance), ws.neighbors);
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
}

template <class Scalar>
void euclidean_clusters_impl(PointSpan<Scalar> points, const NeighborIndex<Scalar>& tree, const ClusterParams& params,
                             ClusterWorkspace<Scalar>& ws, Clusters& out) {
  out.status = Status::ok;
  const auto fail = [&](Status s) {
    resize_clusters(out.clusters, 0, ws.spare);
    out.status = s;
  };
  const Scalar tolerance = static_cast<Scalar>(params.tolerance);  // in the cloud's precision
  if (!(tolerance > Scalar(0)) || params.min_size < 0 || params.max_size < params.min_size)
    return fail(Status::invalid_argument);
  const Index n = static_cast<Index>(points.cols());
  if (tree.source_size() != n) return fail(Status::invalid_argument);
  if (tree.size() == 0) return fail(Status::empty_input);
  // The kept clusters' indices go to ws.members one after the other (ws.ranges says where), then
  // into out.clusters largest first.
  ws.members.clear();
  ws.ranges.clear();
  const bool on_grid = grid_components(points, tolerance, ws);
  if (on_grid)
    gather_components(n, params, ws);
  else
    grow_clusters(points, tree, params, ws);
  // Largest first; of equal sizes, the earlier seed (the smaller first index) first.
  std::sort(ws.ranges.begin(), ws.ranges.end(), [](const std::pair<Index, Index>& a, const std::pair<Index, Index>& b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  });
  resize_clusters(out.clusters, ws.ranges.size(), ws.spare);
  for (std::size_t k = 0; k < ws.ranges.size(); ++k) {
    const auto first = ws.members.begin() + ws.ranges[k].first;
    std::vector<Index>& c = out.clusters[k].indices;
    c.assign(first, first + ws.ranges[k].second);
    if (!on_grid) std::sort(c.begin(), c.end());  // the grid's are gathered in index order
  }
}

}  // namespace detail

template <class Scalar>
void euclidean_clusters(PointSpan<Scalar> points, const NeighborIndex<Scalar>& tree, const ClusterParams& params,
                        ClusterWorkspace<Scalar>& ws, Clusters& out) {
  detail::check_scalar<Scalar>();
  detail::euclidean_clusters_impl(points, tree, params, ws, out);
}

template <class Scalar>
Clusters euclidean_clusters(PointSpan<Scalar> points, const NeighborIndex<Scalar>& tree,
                            const ClusterParams& params) {
  ClusterWorkspace<Scalar> ws;
  Clusters out;
  euclidean_clusters(points, tree, params, ws, out);
  return out;
}

namespace detail {

// grid_clusters' first step: the finite points of `subset` (all of them when it is empty) as
// their own roots in ws.parent (-1 elsewhere), listed in raster order in ws.pixels. The passes
// after it visit those, not every pixel of the frame (an object subset is a few percent of it).
template <class Scalar>
void take_pixels(PointSpan<Scalar> points, Span<const Index> subset, ClusterWorkspace<Scalar>& ws) {
  const Index n = static_cast<Index>(points.cols());
  std::vector<Index>& parent = ws.parent;
  parent.assign(static_cast<std::size_t>(n), -1);
  std::vector<Index>& pixels = ws.pixels;
  pixels.clear();
  const auto take = [&](Index i) {
    if (i < 0 || i >= n || parent[static_cast<std::size_t>(i)] >= 0 || !is_valid_point(points.col(i))) return;
    parent[static_cast<std::size_t>(i)] = i;
    pixels.push_back(i);
  };
  if (subset.empty())
    for (Index i = 0; i < n; ++i) take(i);
  else
    for (const Index i : subset) take(i);
  if (!std::is_sorted(pixels.begin(), pixels.end())) std::sort(pixels.begin(), pixels.end());
}

// The second: the union-find forest over the taken pixels, each joined with the taken pixels of
// the forward half of its window closer than sqrt(t2). Every pair is visited once. i's root is
// found first and follows the unions it takes part in (the new root is the smaller; no other union
// moves it). A neighbour whose parent is that root is in i's component already: its find would
// return the root and change nothing, so it is skipped. The components, and their roots (each
// one's smallest index), do not depend on the order of the unions.
template <class Scalar>
void link_pixels(PointSpan<Scalar> points, Index width, Index height, int window, Scalar t2,
                 ClusterWorkspace<Scalar>& ws) {
  std::vector<Index>& parent = ws.parent;
  const auto find = [&parent](Index i) { return cluster_root(parent, i); };
  Index y = 0;
  for (const Index i : ws.pixels) {
    while (i >= (y + 1) * width) ++y;  // ascending: the row follows along
    const Index x = i - y * width;
    const auto p = points.col(i);
    Index a = find(i);
    const auto link = [&](Index j) {
      const Index pj = parent[static_cast<std::size_t>(j)];
      if (pj < 0 || pj == a) return;  // not taken, or joined already
      if ((points.col(j) - p).squaredNorm() >= t2) return;
      const Index b = find(j);
      if (a == b) return;
      parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
      a = std::min(a, b);
    };
    if (x >= window && x + window < width && y + window < height) {  // the whole window in the frame
      for (Index dx = 1; dx <= window; ++dx) link(i + dx);
      for (Index dy = 1; dy <= window; ++dy)
        for (Index dx = -window; dx <= window; ++dx) link(i + dy * width + dx);
    } else {
      for (Index dy = 0; dy <= window && y + dy < height; ++dy) {
        for (Index dx = dy == 0 ? 1 : -window; dx <= window; ++dx) {
          const Index xx = x + dx;
          if (xx < 0 || xx >= width) continue;
          link((y + dy) * width + xx);
        }
      }
    }
  }
}

// The last: the components' sizes at their roots (a root is its component's smallest index); the
// kept roots ordered largest first, of equal sizes the smaller root first; each root's place in
// that order (-1: out of the size range); then the indices into their clusters, ascending.
// (ws.slot is read only at the points taken, which are written first: the rest of it may hold
// an earlier frame's values.)
template <class Scalar>
void gather_roots(Index n, const ClusterParams& params, ClusterWorkspace<Scalar>& ws, Clusters& out) {
  const std::vector<Index>& parent = ws.parent;
  const std::vector<Index>& pixels = ws.pixels;
  const auto find = [&ws](Index i) { return cluster_root(ws.parent, i); };
  std::vector<Index>& slot = ws.slot;
  slot.resize(static_cast<std::size_t>(n));
  for (const Index i : pixels) slot[static_cast<std::size_t>(i)] = 0;
  for (const Index i : pixels) ++slot[static_cast<std::size_t>(find(i))];
  std::vector<Index>& roots = ws.roots;
  roots.clear();
  for (const Index r : pixels) {
    if (parent[static_cast<std::size_t>(r)] != r) continue;
    const Index size = slot[static_cast<std::size_t>(r)];
    if (size >= params.min_size && size <= params.max_size) roots.push_back(r);
  }
  std::sort(roots.begin(), roots.end(), [&slot](Index a, Index b) {
    const Index sa = slot[static_cast<std::size_t>(a)], sb = slot[static_cast<std::size_t>(b)];
    return sa != sb ? sa > sb : a < b;
  });
  resize_clusters(out.clusters, roots.size(), ws.spare);
  for (std::size_t k = 0; k < roots.size(); ++k)
    out.clusters[k].indices.reserve(static_cast<std::size_t>(slot[static_cast<std::size_t>(roots[k])]));
  for (const Index r : pixels)
    if (parent[static_cast<std::size_t>(r)] == r) slot[static_cast<std::size_t>(r)] = -1;
  for (std::size_t k = 0; k < roots.size(); ++k) slot[static_cast<std::size_t>(roots[k])] = static_cast<Index>(k);
  for (const Index i : pixels) {
    const Index s = slot[static_cast<std::size_t>(find(i))];
    if (s >= 0) out.clusters[static_cast<std::size_t>(s)].indices.push_back(i);
  }
}

}  // namespace detail

/// Cluster the finite points of an organized cloud (`width` x `height`, row-major) that are listed
/// in `subset` (all finite points when `subset` is empty), with the image grid for neighbours,
/// into `out`, with the scratch in `ws`.
/// @param window neighbours are searched this many pixels away in x and y (>= 1)
/// out.status: invalid_argument when width * height != points.cols(), window < 1 or the
/// parameters are out of range; empty_input when no point qualifies
template <class Scalar>
void grid_clusters(PointSpan<Scalar> points, Index width, Index height, Span<const Index> subset,
                   const ClusterParams& params, int window, ClusterWorkspace<Scalar>& ws, Clusters& out) {
  detail::check_scalar<Scalar>();
  out.status = Status::ok;
  const Index n = static_cast<Index>(points.cols());
  const Scalar tolerance = static_cast<Scalar>(params.tolerance);  // in the cloud's precision
  Status bad = Status::ok;
  if (!(tolerance > Scalar(0)) || params.min_size < 0 || params.max_size < params.min_size || window < 1 ||
      width <= 0 || height <= 0 || width * height != n) {
    bad = Status::invalid_argument;
  } else {
    detail::take_pixels(points, subset, ws);
    if (ws.pixels.empty()) bad = Status::empty_input;
  }
  if (bad != Status::ok) {
    detail::resize_clusters(out.clusters, 0, ws.spare);
    out.status = bad;
    return;
  }
  detail::link_pixels(points, width, height, window, tolerance * tolerance, ws);
  detail::gather_roots(n, params, ws, out);
}

template <class Scalar>
Clusters grid_clusters(PointSpan<Scalar> points, Index width, Index height, Span<const Index> subset,
                       const ClusterParams& params, int window = 2) {
  ClusterWorkspace<Scalar> ws;
  Clusters out;
  grid_clusters(points, width, height, subset, params, window, ws, out);
  return out;
}

}  // namespace surfgrasp

// Compiled in the library for float and double (src/instantiate.cpp, the same list): a user of
// surfgrasp::surfgrasp (which defines SURFGRASP_EXTERN_TEMPLATES) links these rather than compiles
// them again; a user of the header-only surfgrasp::headers compiles them.
#if defined(SURFGRASP_EXTERN_TEMPLATES) && SURFGRASP_EXTERN_TEMPLATES
namespace surfgrasp {
#define SURFGRASP_EXTERN_CLUSTERS(S) \
  extern template Clusters euclidean_clusters<S>(PointSpan<S>, const NeighborIndex<S>&, const ClusterParams&);
SURFGRASP_EXTERN_CLUSTERS(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_EXTERN_CLUSTERS(double)
#endif
#undef SURFGRASP_EXTERN_CLUSTERS
}  // namespace surfgrasp
#endif
