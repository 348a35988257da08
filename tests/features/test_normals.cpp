// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "support/catch.hpp"

#include <numeric>

#include "support/features.hpp"
#include "support/surfaces.hpp"

using namespace surfgrasp;
using test::pose;

namespace {
// Largest angle (rad) between estimated and true normal lines over valid points.
template <class S>
double max_angle_error(const Normals<S>& n, const Matrix3X<S>& truth, bool oriented) {
  double worst = 0.0;
  for (Index i = 0; i < truth.cols(); ++i) {
    if (n.point_status[i] != PointStatus::ok) continue;
    const Eigen::Vector3d a = n.normals.col(i).template cast<double>();
    const Eigen::Vector3d b = truth.col(i).template cast<double>();
    double c = a.dot(b);
    if (!oriented) c = std::abs(c);
    // atan2 of |a x b| and a . b keeps small angles exact (acos near 1 does not).
    worst = std::max(worst, std::atan2(a.cross(b).norm(), c));
  }
  return worst;
}
}  // namespace

TEMPLATE_TEST_CASE("normals of a plane and a sphere match the analytic normals", "[normals]",
                   SURFGRASP_SCALARS) {
  using S = TestType;
  // Plane patch 20 cm square, 8000 points, tilted and moved; viewpoint above (+z side).
  const auto T = pose(0.7, {1, 2, 3}, {0.3, -0.2, 1.1});
  const auto plane = test::sample<S>(sim::Shape::plane(0.2, 0.2, T), 8000, 0.0, 1);
  test::Features<S> f;
  const Vector3<S> above = (T * Eigen::Vector3d(0, 0, 1)).cast<S>();
  test::compute_normals<S>(plane.points, S(0.015), above, f);
  REQUIRE(f.normals.valid == 8000);
  // Exact plane: the error is rounding only (float: ~1e-7 relative coordinates over 1.5 cm).
  CHECK(max_angle_error(f.normals, plane.normals, true) < (sizeof(S) == 4 ? 1e-3 : 1e-9));
  for (Index i = 0; i < 8000; ++i) CHECK(f.normals.curvature(i) < S(1e-5));

  // Sphere r = 5 cm, viewpoint at the centre: normals point inwards (towards the viewpoint).
  const auto sphere = test::sample<S>(sim::Shape::sphere(0.05), 10000, 0.0, 2);
  test::compute_normals<S>(sphere.points, S(0.01), Vector3<S>::Zero(), f);
  REQUIRE(f.normals.valid == 10000);
  const Matrix3X<S> inward = -sphere.normals;
  // The PCA normal of a spherical cap is radial up to sampling asymmetry: ~ (rho/r)^2 effects.
  CHECK(max_angle_error(f.normals, inward, true) < 0.05);
  // Surface variation of a cap of radius rho on a sphere r ~ rho^2 / (8 r^2)... small but > 0.
  CHECK(test::median_finite(f.normals.curvature) > 1e-4);
  CHECK(test::median_finite(f.normals.curvature) < 0.01);
}

TEMPLATE_TEST_CASE("normals are rigid-motion equivariant and point-order invariant", "[normals]",
                   SURFGRASP_SCALARS) {
  using S = TestType;
  const auto cyl = test::sample<S>(sim::Shape::cylinder(0.03, 0.12, false), 6000, 0.0002, 3);
  test::Features<S> a, b, c;
  test::compute_normals<S>(cyl.points, S(0.012), Vector3<S>(0, 0, 0), a);
  const auto T = pose(1.1, {0.2, -1, 0.4}, {2.0, 0.5, -3.0});
  const Matrix3X<S> moved = test::transform<S>(T, cyl.points);
  const Vector3<S> vp = (T * Eigen::Vector3d::Zero()).cast<S>();
  test::compute_normals<S>(moved, S(0.012), vp, b);
  REQUIRE(a.normals.valid == b.normals.valid);
  const Eigen::Matrix3d R = T.linear();
  // Float coordinates near 3 m carry ~2e-7 m rounding, ~2e-5 rad over 1.2 cm; now and then it
  // moves a neighbour across the radius, which turns a normal by up to ~1e-2 on this noisy
  // surface: require 99 % of the points within the rounding tolerance.
  const double tol = sizeof(S) == 4 ? 2e-3 : 1e-7;
  Index close = 0, valid = 0;
  for (Index i = 0; i < 6000; ++i) {
    REQUIRE(a.normals.point_status[i] == b.normals.point_status[i]);
    if (a.normals.point_status[i] != PointStatus::ok) continue;
    ++valid;
    const Eigen::Vector3d na = R * a.normals.normals.col(i).template cast<double>();
    close += (na - b.normals.normals.col(i).template cast<double>()).norm() < tol ? 1 : 0;
  }
  CHECK(valid > 5900);
  CHECK(close >= valid - valid / 100);
  // Reversed point order: the same normals, reversed.
  const Matrix3X<S> reversed = cyl.points.rowwise().reverse();
  test::compute_normals<S>(reversed, S(0.012), Vector3<S>(0, 0, 0), c);
  for (Index i = 0; i < 6000; ++i) {
    if (a.normals.point_status[i] != PointStatus::ok) continue;
    CHECK((a.normals.normals.col(i) - c.normals.normals.col(5999 - i)).norm() < S(tol));
  }
}

TEMPLATE_TEST_CASE("normals far from the origin keep their accuracy", "[normals]", SURFGRASP_SCALARS) {
  using S = TestType;
  // 100 m away a float has 7.6e-6 m resolution: 5e-4 rad over a 1.5 cm neighbourhood. A one-pass
  // float covariance would lose the plane entirely (sums of ~1e4 m^2 against 1e-4 m^2 spreads).
  const auto T = pose(0.3, {1, 0, 0}, {100.0, 50.0, 80.0});
  const auto plane = test::sample<S>(sim::Shape::plane(0.2, 0.2, T), 6000, 0.0, 4);
  test::Features<S> f;
  test::compute_normals<S>(plane.points, S(0.015), (T * Eigen::Vector3d(0, 0, 1)).cast<S>(), f);
  REQUIRE(f.normals.valid == 6000);
  CHECK(max_angle_error(f.normals, plane.normals, true) < (sizeof(S) == 4 ? 0.01 : 1e-8));
}

TEMPLATE_TEST_CASE("normals report NaN input, small and degenerate neighbourhoods", "[normals]",
                   SURFGRASP_SCALARS) {
  using S = TestType;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  // 0: isolated point; 1..2: a pair far away (2 neighbours each); 3..7: collinear;
  // 8..11: four coincident points; 12: NaN.
  Matrix3X<S> pts(3, 13);
  pts.col(0) << 10, 0, 0;
  pts.col(1) << 0, 10, 0;
  pts.col(2) << 0, S(10.001), 0;
  for (Index i = 0; i < 5; ++i) pts.col(3 + i) << S(0.001) * S(i), 0, 5;
  for (Index i = 0; i < 4; ++i) pts.col(8 + i) << -5, -5, -5;
  pts.col(12) << nan, 0, 0;
  test::Features<S> f;
  test::compute_normals<S>(pts, S(0.01), Vector3<S>::Zero(), f);
  const auto& st = f.normals.point_status;
  CHECK(st[0] == PointStatus::too_few_neighbors);
  CHECK(st[1] == PointStatus::too_few_neighbors);
  CHECK(st[2] == PointStatus::too_few_neighbors);
  for (Index i = 3; i < 8; ++i) CHECK(st[i] == PointStatus::degenerate);
  for (Index i = 8; i < 12; ++i) CHECK(st[i] == PointStatus::degenerate);
  CHECK(st[12] == PointStatus::invalid_point);
  CHECK(f.normals.valid == 0);
  for (Index i = 0; i < 13; ++i) {
    CHECK(std::isnan(f.normals.normals(0, i)));
    CHECK(std::isnan(f.normals.curvature(i)));
  }
}

TEMPLATE_TEST_CASE("normals face the viewpoint", "[normals]", SURFGRASP_SCALARS) {
  using S = TestType;
  const auto plane = test::sample<S>(sim::Shape::plane(0.1, 0.1), 2000, 0.0, 5);
  test::Features<S> f;
  test::compute_normals<S>(plane.points, S(0.01), Vector3<S>(0, 0, -1), f);
  for (Index i = 0; i < 2000; ++i) CHECK(f.normals.normals(2, i) < S(-0.999));
  test::compute_normals<S>(plane.points, S(0.01), Vector3<S>(0, 0, 1), f);
  for (Index i = 0; i < 2000; ++i) CHECK(f.normals.normals(2, i) > S(0.999));
}

TEMPLATE_TEST_CASE("every neighbour source gives the same normals", "[normals]", SURFGRASP_SCALARS) {
  using S = TestType;
  const auto s = test::sample<S>(sim::Shape::sphere(0.05), 3000, 0.0002, 9);
  Matrix3X<S> pts = s.points;
  pts(0, 17) = std::numeric_limits<S>::quiet_NaN();
  const PointSpan<S> span = make_point_span(pts);
  NeighborIndex<S> tree;
  REQUIRE(tree.build(span) == Status::ok);
  Neighborhoods<S> lists;
  REQUIRE(tree.radius_all(span, S(0.01), 512, lists, true) == Status::ok);
  const Normals<S> a = estimate_normals(span, lists);
  // Sorted on-demand search: the same lists, visited in the tree's order: bit for bit.
  const Normals<S> b = estimate_normals(span, RadiusSearch<S>{tree, S(0.01), 512, true});
  REQUIRE(a.valid == b.valid);
  CHECK(a.valid == 2999);
  CHECK(b.point_status[17] == PointStatus::invalid_point);
  for (Index i = 0; i < pts.cols(); ++i) {
    REQUIRE(a.point_status[i] == b.point_status[i]);
    if (a.point_status[i] == PointStatus::ok) CHECK(a.normals.col(i) == b.normals.col(i));
  }
  // k nearest: the on-demand search bounds each query by the previous one's k-th distance
  // (triangle inequality) and must still give exactly knn_all's lists.
  Neighborhoods<S> knn_lists;
  REQUIRE(tree.knn_all(span, 24, knn_lists) == Status::ok);
  const Normals<S> c = estimate_normals(span, knn_lists);
  const Normals<S> d = estimate_normals(span, KnnSearch<S>{tree, 24});
  REQUIRE(c.valid == d.valid);
  for (Index i = 0; i < pts.cols(); ++i)
    if (c.point_status[i] == PointStatus::ok) CHECK(c.normals.col(i) == d.normals.col(i));
  // A source over another cloud is refused.
  Matrix3X<S> other = pts.leftCols(100);
  CHECK(estimate_normals(make_point_span(other), RadiusSearch<S>{tree, S(0.01)}).status ==
        Status::invalid_argument);
}
