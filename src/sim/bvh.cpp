// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "bvh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace surfgrasp::sim::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEdgeTolerance = 1e-12;  // barycentric: edges belong to both of their triangles
constexpr int kMaxDepth = 64;             // stack of the traversal; the median split keeps depth ~log2(n)

// 1/d with a huge finite value for 0, so that 0 * (1/d) stays 0 in the slab test.
Eigen::Vector3d inverse(const Eigen::Vector3d& d) {
  Eigen::Vector3d inv;
  for (int k = 0; k < 3; ++k) inv(k) = d(k) != 0.0 ? 1.0 / d(k) : std::copysign(1e300, d(k));
  return inv;
}

// Entry parameter of the ray into `box` when it enters before `t_max` and leaves after t_min.
bool slab(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& o, const Eigen::Vector3d& inv, double t_min,
          double t_max, double& t_entry) {
  double lo = t_min, hi = t_max;
  for (int k = 0; k < 3; ++k) {
    double a = (box.min()(k) - o(k)) * inv(k), b = (box.max()(k) - o(k)) * inv(k);
    if (a > b) std::swap(a, b);
    lo = std::max(lo, a);
    hi = std::min(hi, b);
  }
  t_entry = lo;
  return lo <= hi;
}

// The nearest point of triangle abc to p (regions of the vertices, the edges and the face).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace

Bvh::Bvh(const TriangleMesh& mesh) : mesh_(mesh) {
  const int n = static_cast<int>(mesh.triangles.size());
  order_.resize(static_cast<std::size_t>(n));
  std::vector<Eigen::Vector3d> centroids(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    order_[static_cast<std::size_t>(i)] = i;
    const Eigen::Vector3i& f = mesh.triangles[static_cast<std::size_t>(i)];
    centroids[static_cast<std::size_t>(i)] =
        (mesh.vertices.col(f(0)) + mesh.vertices.col(f(1)) + mesh.vertices.col(f(2))) / 3.0;
  }
  nodes_.reserve(static_cast<std::size_t>(2 * n / kLeafSize + 2));
  nodes_.emplace_back();
  build(centroids);
}

// Splits the root over every triangle, then each child in turn, with a list of pending nodes.
void Bvh::build(const std::vector<Eigen::Vector3d>& centroids) {
  struct Task {
    int node, begin, end;  // fill nodes_[node] over order_[begin, end)
  };
  std::vector<Task> tasks{{0, 0, static_cast<int>(order_.size())}};
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    Eigen::AlignedBox3d box, centre_box;
    for (int i = task.begin; i < task.end; ++i) {
      const int tri = order_[static_cast<std::size_t>(i)];
      const Eigen::Vector3i& f = mesh_.triangles[static_cast<std::size_t>(tri)];
      for (int k = 0; k < 3; ++k) box.extend(mesh_.vertices.col(f(k)));
      centre_box.extend(centroids[static_cast<std::size_t>(tri)]);
    }
    nodes_[static_cast<std::size_t>(task.node)].box = box;
    if (task.end - task.begin <= kLeafSize) {
      nodes_[static_cast<std::size_t>(task.node)].first = task.begin;
      nodes_[static_cast<std::size_t>(task.node)].count = task.end - task.begin;
      continue;
    }
    int axis = 0;
    centre_box.sizes().maxCoeff(&axis);
    const int mid = task.begin + (task.end - task.begin) / 2;
    std::nth_element(order_.begin() + task.begin, order_.begin() + mid, order_.begin() + task.end,
                     [&](int a, int b) {
                       return centroids[static_cast<std::size_t>(a)](axis) < centroids[static_cast<std::size_t>(b)](axis);
                     });
    const int left = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    nodes_.emplace_back();
    nodes_[static_cast<std::size_t>(task.node)].first = left;
    nodes_[static_cast<std::size_t>(task.node)].count = 0;
    tasks.push_back({left + 1, mid, task.end});
    tasks.push_back({left, task.begin, mid});
  }
}

bool Bvh::hit_triangle(int tri, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double& t) const {
  const Eigen::Vector3i& f = mesh_.triangles[static_cast<std::size_t>(tri)];
  const Eigen::Vector3d v0 = mesh_.vertices.col(f(0));
  const Eigen::Vector3d e1 = mesh_.vertices.col(f(1)) - v0, e2 = mesh_.vertices.col(f(2)) - v0;
  const Eigen::Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-300) return false;  // the ray runs in the triangle's plane
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = o - v0;
  const double u = s.dot(p) * inv;
  if (u < -kEdgeTolerance || u > 1.0 + kEdgeTolerance) return false;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < -kEdgeTolerance || u + v > 1.0 + kEdgeTolerance) return false;
  t = e2.dot(q) * inv;
  return t > t_min;
}

bool Bvh::nearest(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min, double& t_out, int& tri_out) const {
  if (order_.empty()) return false;
  const Eigen::Vector3d inv = inverse(d);
  double best = kInf;
  int best_tri = -1;
  int stack[kMaxDepth];
  int top = 0;
  double entry;
  if (!slab(nodes_[0].box, o, inv, t_min, best, entry)) return false;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
    if (!slab(node.box, o, inv, t_min, best, entry)) continue;  // a nearer hit was found meanwhile
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        double t;
        const int tri = order_[static_cast<std::size_t>(i)];
        if (hit_triangle(tri, o, d, t_min, t) && t < best) {
          best = t;
          best_tri = tri;
        }
      }
      continue;
    }
    double t_left, t_right;
    const bool left = slab(nodes_[static_cast<std::size_t>(node.first)].box, o, inv, t_min, best, t_left);
    const bool right = slab(nodes_[static_cast<std::size_t>(node.first + 1)].box, o, inv, t_min, best, t_right);
    // The nearer child is popped first.
    if (left && right) {
      const bool left_first = t_left <= t_right;
      stack[top++] = left_first ? node.first + 1 : node.first;
      stack[top++] = left_first ? node.first : node.first + 1;
    } else if (left) {
      stack[top++] = node.first;
    } else if (right) {
      stack[top++] = node.first + 1;
    }
  }
  if (best_tri < 0) return false;
  t_out = best;
  tri_out = best_tri;
  return true;
}

Index Bvh::count(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  if (order_.empty()) return 0;
  const Eigen::Vector3d inv = inverse(d);
  Index hits = 0;
  int stack[kMaxDepth];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
    double entry;
    if (!slab(node.box, o, inv, 0.0, kInf, entry)) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        double t;
        if (hit_triangle(order_[static_cast<std::size_t>(i)], o, d, 0.0, t)) ++hits;
      }
      continue;
    }
    stack[top++] = node.first;
    stack[top++] = node.first + 1;
  }
  return hits;
}

double Bvh::nearest_squared_distance(const Eigen::Vector3d& p) const {
  double best = kInf;
  if (order_.empty()) return best;
  int stack[kMaxDepth];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[static_cast<std::size_t>(stack[--top])];
    if (node.box.squaredExteriorDistance(p) >= best) continue;
    if (node.count > 0) {
      for (int i = node.first; i < node.first + node.count; ++i) {
        const Eigen::Vector3i& f = mesh_.triangles[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])];
        const Eigen::Vector3d q =
            closest_on_triangle(p, mesh_.vertices.col(f(0)), mesh_.vertices.col(f(1)), mesh_.vertices.col(f(2)));
        best = std::min(best, (q - p).squaredNorm());
      }
      continue;
    }
    // The nearer child is searched first (popped last pushed).
    const double dl = nodes_[static_cast<std::size_t>(node.first)].box.squaredExteriorDistance(p);
    const double dr = nodes_[static_cast<std::size_t>(node.first + 1)].box.squaredExteriorDistance(p);
    stack[top++] = dl <= dr ? node.first + 1 : node.first;
    stack[top++] = dl <= dr ? node.first : node.first + 1;
  }
  return best;
}

}  // namespace surfgrasp::sim::detail
