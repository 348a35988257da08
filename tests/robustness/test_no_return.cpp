// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Pixels with no return stored as (0, 0, 0), as many drivers and ROS bridges store them: every
// stage must treat them as NaN points. The reference is the same frame with NaN: the results must
// be the same.

#include <algorithm>
#include <cmath>
#include <numeric>

#include "support/catch.hpp"
#include "support/shared_data.hpp"
#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/scene/table_top.hpp"
#include "surfgrasp/segment/euclidean_clusters.hpp"
#include "surfgrasp/segment/support_plane.hpp"

using namespace surfgrasp;

namespace {

// `pts` with every non-finite point replaced by the origin; the count replaced.
Index zero_the_invalid(Matrix3Xf& pts) {
  Index n = 0;
  for (Index i = 0; i < pts.cols(); ++i)
    if (!is_finite_point(pts.col(i))) {
      pts.col(i).setZero();
      ++n;
    }
  return n;
}

}  // namespace

TEST_CASE("is_valid_point: finite and not the origin", "[robustness][no-return]") {
  CHECK(is_valid_point(Vector3<float>(0.f, 0.f, 1.f)));
  CHECK(is_valid_point(Vector3<double>(-0.0, 0.0, 1e-30)));
  CHECK_FALSE(is_valid_point(Vector3<float>(0.f, 0.f, 0.f)));
  CHECK_FALSE(is_valid_point(Vector3<double>(-0.0, 0.0, -0.0)));
  CHECK_FALSE(is_valid_point(Vector3<float>(std::nanf(""), 1.f, 1.f)));
  CHECK_FALSE(is_valid_point(Vector3<double>(1.0, INFINITY, 1.0)));
}

TEST_CASE("no return as (0,0,0): the search, the normals and the clusters leave it out", "[robustness][no-return]") {
  // A patch of a plane at z = 1 with every third point zeroed.
  Matrix3Xf pts(3, 300);
  for (Index i = 0; i < 300; ++i) pts.col(i) = Vector3<float>(0.01f * float(i % 20), 0.01f * float(i / 20), 1.f);
  for (Index i = 0; i < 300; i += 3) pts.col(i).setZero();
  NeighborIndex<float> tree;
  REQUIRE(tree.build(make_point_span(pts)) == Status::ok);
  CHECK(tree.size() == 200);
  const Normals<float> n = estimate_normals(make_point_span(pts), KnnSearch<float>{tree, 8});
  CHECK(n.valid == 200);
  for (Index i = 0; i < 300; i += 3) {
    CHECK(n.point_status[static_cast<std::size_t>(i)] == PointStatus::invalid_point);
    CHECK(std::isnan(n.normals(0, i)));
  }
  ClusterParams cp;
  cp.tolerance = 0.015f;
  const Clusters cl = euclidean_clusters(make_point_span(pts), tree, cp);
  REQUIRE(cl.clusters.size() == 1);
  CHECK(cl.clusters[0].indices.size() == 200);
}

TEST_CASE("no return as (0,0,0): a cloud of origins has no support plane", "[robustness][no-return]") {
  Matrix3Xf pts = Matrix3Xf::Zero(3, 5000);
  const SupportPlane sp = find_support_plane(make_point_span(pts));
  CHECK(sp.status != Status::ok);
  CHECK(sp.inliers.empty());
}

TEST_CASE("no return as (0,0,0): PCL's milk frame gives the scene it gives with NaN", "[robustness][no-return][data]") {
  io::Cloud cloud;
  if (!test::load_shared("milk_cartoon_all_small_clorox.pcd", cloud)) return;
  const Matrix3Xf nan_pts = cloud.xyz<float>();
  Matrix3Xf zero_pts = nan_pts;
  REQUIRE(zero_the_invalid(zero_pts) > 60000);
  const auto w = static_cast<Index>(cloud.width), h = static_cast<Index>(cloud.height);
  const SceneResult a = analyze_table_top(make_point_span(nan_pts), w, h);
  const SceneResult b = analyze_table_top(make_point_span(zero_pts), w, h);
  REQUIRE(a.status == Status::ok);
  REQUIRE(b.status == Status::ok);
  CHECK(b.support.inliers == a.support.inliers);
  CHECK(b.support.plane.normal.isApprox(a.support.plane.normal, 1e-12));
  REQUIRE(b.objects.size() == a.objects.size());
  CHECK(a.objects.size() >= 5);
  for (std::size_t k = 0; k < a.objects.size(); ++k) {
    CHECK(b.objects[k].indices == a.objects[k].indices);
    CHECK(b.objects[k].cls == a.objects[k].cls);
  }

  SECTION("unorganized: the same frame as a list of points, origins and all") {
    const SceneResult c = analyze_table_top(make_point_span(zero_pts), 0, 0);
    const SceneResult d = analyze_table_top(make_point_span(nan_pts), 0, 0);
    REQUIRE(c.status == Status::ok);
    CHECK(c.support.inliers == d.support.inliers);
    REQUIRE(c.objects.size() == d.objects.size());
    for (std::size_t k = 0; k < c.objects.size(); ++k) CHECK(c.objects[k].indices == d.objects[k].indices);
  }
}
