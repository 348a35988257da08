// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Internal: the convex hull of 2-D points (support-plane extent, box footprint yaw).
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace surfgrasp::geometry_internal {

// Andrew's monotone chain. Returns the hull counter-clockwise without repeating the first vertex;
// collinear points are dropped. Fewer than 3 input points come back sorted, unchanged otherwise.
// The hull of p (sorted in place) into h, counter-clockwise; h's capacity is kept between calls.
inline void convex_hull(std::vector<Eigen::Vector2d>& p, std::vector<Eigen::Vector2d>& h) {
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

}  // namespace surfgrasp::geometry_internal
