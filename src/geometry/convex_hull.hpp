// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Internal: the convex hull of 2-D points (support-plane extent, box footprint yaw).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace surfgrasp::geometry_internal {

// Andrew's monotone chain over all of p (sorted in place): the hull counter-clockwise into h,
// without repeating the first vertex; collinear points are dropped. Fewer than 3 points come back
// sorted. h's capacity is kept between calls.
inline void monotone_chain(std::vector<Eigen::Vector2d>& p, std::vector<Eigen::Vector2d>& h) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) {
    h.assign(p.begin(), p.end());
    return;
  }
  const auto turn = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  h.resize(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {  // lower chain
    while (k >= 2 && turn(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {  // upper chain
    while (k >= t && turn(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
}

// The same hull, faster on many points: first the points well inside the octagon of the extreme
// points along x, y, x + y and x - y are dropped (Akl and Toussaint's heuristic). The octagon's
// corners are points of p, so it lies inside the hull, and a point inside it by a margin far above
// the rounding of its cross products (1e-9 of the squared extent, for coordinates within about
// 10^6 extents of the origin) is no hull vertex. In the full chain such a point is pushed and
// popped again; that changes which triples are tested, so the two chains could differ only where
// the full one misjudges a nearly collinear triple with it (then the filtered one is right). They
// gave the same hull, vertex for vertex, on every set tested. p loses those points and is sorted
// in place.
inline void convex_hull(std::vector<Eigen::Vector2d>& p, std::vector<Eigen::Vector2d>& h) {
  if (p.size() >= 64) {
    // The extreme points, counter-clockwise: along -y, x - y, x, x + y, y, y - x, -x, -x - y.
    std::array<Eigen::Vector2d, 8> c;
    c.fill(p.front());
    const auto key = [](const Eigen::Vector2d& q, int k) {
      switch (k) {
        case 0: return -q.y();
        case 1: return q.x() - q.y();
        case 2: return q.x();
        case 3: return q.x() + q.y();
        case 4: return q.y();
        case 5: return q.y() - q.x();
        case 6: return -q.x();
        default: return -q.x() - q.y();
      }
    };
    for (const Eigen::Vector2d& q : p)
      for (int k = 0; k < 8; ++k)
        if (key(q, k) > key(c[static_cast<std::size_t>(k)], k)) c[static_cast<std::size_t>(k)] = q;
    const double extent = std::max(c[2].x() - c[6].x(), c[4].y() - c[0].y());
    const double margin = 1e-9 * extent * extent;
    // The octagon's edges (a repeated corner makes none) as start and direction.
    std::array<Eigen::Vector2d, 8> from, dir;
    std::size_t edges = 0;
    for (std::size_t k = 0; k < 8; ++k) {
      const Eigen::Vector2d d = c[(k + 1) % 8] - c[k];
      if (d.x() == 0.0 && d.y() == 0.0) continue;
      from[edges] = c[k];
      dir[edges++] = d;
    }
    if (edges >= 3 && std::isfinite(margin) && margin > 0.0) {
      const auto well_inside = [&](const Eigen::Vector2d& q) {
        for (std::size_t e = 0; e < edges; ++e)
          if (!(dir[e].x() * (q.y() - from[e].y()) - dir[e].y() * (q.x() - from[e].x()) > margin)) return false;
        return true;
      };
      p.erase(std::remove_if(p.begin(), p.end(), well_inside), p.end());
    }
  }
  monotone_chain(p, h);
}

}  // namespace surfgrasp::geometry_internal
