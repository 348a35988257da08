// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/fit/footprint.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "../geometry/convex_hull.hpp"

namespace surfgrasp {
namespace {

constexpr double kTopQuantile = 0.998;
constexpr double kTopBand = 0.012;  // m

// The weighted least-squares circle x^2 + y^2 + D x + E y + F = 0 through the hull's vertices.
// Vertex i's weight: half the length of its two edges.
double vertex_weight(const std::vector<Eigen::Vector2d>& h, std::size_t i) {
  const std::size_t n = h.size();
  return 0.5 * ((h[i] - h[(i + n - 1) % n]).norm() + (h[(i + 1) % n] - h[i]).norm());
}

bool kasa_circle(const std::vector<Eigen::Vector2d>& h, Eigen::Vector2d& centre, double& radius, double& rms) {
  const std::size_t n = h.size();
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const double w = vertex_weight(h, i);
    const Eigen::Vector3d row(h[i].x(), h[i].y(), 1.0);
    A += w * row * row.transpose();
    b -= w * row * h[i].squaredNorm();
  }
  const Eigen::Vector3d s = A.ldlt().solve(b);
  centre = -0.5 * s.head<2>();
  const double r2 = centre.squaredNorm() - s(2);
  if (!(r2 > 0.0) || !s.allFinite()) return false;
  radius = std::sqrt(r2);
  double sum = 0.0, wsum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = vertex_weight(h, i), e = (h[i] - centre).norm() - radius;
    sum += w * e * e;
    wsum += w;
  }
  rms = std::sqrt(sum / wsum);
  return true;
}

}  // namespace

template <class Scalar>
void footprint(PointSpan<Scalar> points, const Plane& support, FootprintWorkspace& ws, Footprint& out) {
  out = Footprint{};
  const Eigen::Vector3d& n = support.normal;
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  ws.projected.clear();
  ws.heights.clear();
  for (Index i = 0; i < points.cols(); ++i) {
    if (!is_valid_point(points.col(i))) continue;
    const Eigen::Vector3d p = points.col(i).template cast<double>();
    ws.projected.emplace_back(e1.dot(p), e2.dot(p));
    ws.heights.push_back(n.dot(p) + support.d);
  }
  if (ws.projected.empty()) {
    out.status = Status::empty_input;
    return;
  }
  // The top face's height: the median of the points within kTopBand below the robust maximum
  // (most of a flat object's points are on its top; the maximum itself is biased by the noise).
  const auto k = static_cast<std::size_t>(kTopQuantile * double(ws.heights.size() - 1));
  std::nth_element(ws.heights.begin(), ws.heights.begin() + static_cast<std::ptrdiff_t>(k), ws.heights.end());
  const double highest = ws.heights[k];
  const auto band = std::partition(ws.heights.begin(), ws.heights.end(), [&](double z) { return z >= highest - kTopBand; });
  const auto mid = ws.heights.begin() + (band - ws.heights.begin()) / 2;
  std::nth_element(ws.heights.begin(), mid, band);
  out.top = *mid;
  geometry_internal::convex_hull(ws.projected, ws.hull);
  const std::vector<Eigen::Vector2d>& h = ws.hull;
  if (h.size() < 3) return;
  double area = 0.0, perimeter = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d& a = h[i];
    const Eigen::Vector2d& b = h[(i + 1) % h.size()];
    area += 0.5 * (a.x() * b.y() - a.y() * b.x());
    perimeter += (b - a).norm();
  }
  Eigen::Vector2d c;
  if (!(area > 0.0) || !kasa_circle(h, c, out.radius, out.rms)) return;
  out.area = area;
  out.circularity = 4.0 * constants::pi<double> * area / (perimeter * perimeter);
  // The centre in 3-D, on the plane: the plane's point nearest the origin plus the 2-D offset.
  out.center = -support.d * n + c.x() * e1 + c.y() * e2;
  out.status = Status::ok;
}

#define SURFGRASP_INSTANTIATE_FOOTPRINT(S) \
  template void footprint<S>(PointSpan<S>, const Plane&, FootprintWorkspace&, Footprint&);
SURFGRASP_INSTANTIATE_FOOTPRINT(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_INSTANTIATE_FOOTPRINT(double)
#endif
#undef SURFGRASP_INSTANTIATE_FOOTPRINT

}  // namespace surfgrasp
