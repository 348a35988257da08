// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "support/catch.hpp"

#include <set>

#include "support/surfaces.hpp"
#include "surfgrasp/segment/euclidean_clusters.hpp"

using namespace surfgrasp;
using test::pose;

TEMPLATE_TEST_CASE("Euclidean clusters separate objects farther apart than the tolerance",
                   "[clusters]", float, double) {
  using S = TestType;
  // Three spheres of different sizes, 5 cm apart at the closest, and some NaN points.
  const auto a = test::sample<S>(sim::Shape::sphere(0.04, pose(0, {0, 0, 1}, {0, 0, 1})), 3000, 0, 1);
  const auto b = test::sample<S>(sim::Shape::sphere(0.03, pose(0, {0, 0, 1}, {0.12, 0, 1})), 1500, 0, 2);
  const auto c = test::sample<S>(sim::Shape::sphere(0.02, pose(0, {0, 0, 1}, {0, 0.11, 1})), 600, 0, 3);
  Matrix3X<S> pts(3, 5100 + 10);
  pts << a.points, b.points, c.points, Matrix3X<S>::Constant(3, 10, std::numeric_limits<S>::quiet_NaN());
  KdTree<S> tree;
  REQUIRE(tree.build(make_point_span(pts)) == Status::ok);
  ClusterParams<S> p;
  p.tolerance = S(0.01);
  const Clusters cl = euclidean_clusters(make_point_span(pts), tree, p);
  REQUIRE(cl.status == Status::ok);
  REQUIRE(cl.clusters.size() == 3);
  CHECK(cl.clusters[0].indices.size() == 3000);
  CHECK(cl.clusters[1].indices.size() == 1500);
  CHECK(cl.clusters[2].indices.size() == 600);
  CHECK(cl.clusters[1].indices.front() == 3000);
  CHECK(std::is_sorted(cl.clusters[2].indices.begin(), cl.clusters[2].indices.end()));
  // Size limits drop the smallest and the largest.
  p.min_size = 700;
  p.max_size = 2000;
  const Clusters mid = euclidean_clusters(make_point_span(pts), tree, p);
  REQUIRE(mid.clusters.size() == 1);
  CHECK(mid.clusters[0].indices.size() == 1500);
  // A tolerance larger than the gaps joins everything finite.
  p = ClusterParams<S>{};
  p.tolerance = S(0.2);
  CHECK(euclidean_clusters(make_point_span(pts), tree, p).clusters.at(0).indices.size() == 5100);
}

TEMPLATE_TEST_CASE("Euclidean clusters: bad parameters and empty input", "[clusters]", float,
                   double) {
  using S = TestType;
  Matrix3X<S> pts = Matrix3X<S>::Random(3, 50);
  KdTree<S> tree;
  REQUIRE(tree.build(make_point_span(pts)) == Status::ok);
  ClusterParams<S> p;
  p.tolerance = 0;
  CHECK(euclidean_clusters(make_point_span(pts), tree, p).status == Status::invalid_argument);
  p.tolerance = S(0.1);
  p.min_size = 10;
  p.max_size = 5;
  CHECK(euclidean_clusters(make_point_span(pts), tree, p).status == Status::invalid_argument);
  Matrix3X<S> other = Matrix3X<S>::Random(3, 51);
  CHECK(euclidean_clusters(make_point_span(other), tree, ClusterParams<S>{}).status ==
        Status::invalid_argument);  // a tree over another cloud
  Matrix3X<S> none(3, 0);
  KdTree<S> empty;
  CHECK(empty.build(make_point_span(none)) == Status::empty_input);
  CHECK(euclidean_clusters(make_point_span(none), empty, ClusterParams<S>{}).status ==
        Status::empty_input);
}
