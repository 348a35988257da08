// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "support/catch.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "support/surfaces.hpp"
#include "surfgrasp/helpers.hpp"
#include "surfgrasp/sim/objects.hpp"

using namespace surfgrasp;
using test::pose;

TEMPLATE_TEST_CASE("helpers: normals of a matrix from k neighbours or a radius, facing the viewpoint", "[helpers]", float,
                   double) {
  using S = TestType;
  const test::TestCloud<S> c = test::sample<S>(sim::Shape::sphere(0.05, pose(0, {0, 0, 1}, {0, 0, 1})), 4000, 0.0, 3);
  const Vector3<S> viewpoint = Vector3<S>::Zero();
  for (const bool by_radius : {false, true}) {
    CAPTURE(by_radius);
    const Normals<S> n = by_radius ? estimate_normals(c.points, Within{0.015}, viewpoint)
                                   : estimate_normals(c.points, Knn{20}, viewpoint);
    REQUIRE(n.status == Status::ok);
    REQUIRE(n.normals.cols() == c.points.cols());
    CHECK(n.valid == c.points.cols());
    Index off = 0, away = 0;
    for (Index i = 0; i < c.points.cols(); ++i) {
      const Vector3<S> nn = n.normals.col(i);
      off += std::abs(nn.dot(c.normals.col(i))) < S(0.99);
      away += nn.dot(viewpoint - c.points.col(i)) < S(0);
    }
    CHECK(off < c.points.cols() / 100);
    CHECK(away == 0);
  }
}

TEST_CASE("helpers: bad neighbourhoods and empty clouds give a status and NaN, never a crash", "[helpers]") {
  const test::TestCloud<float> c = test::sample<float>(sim::Shape::sphere(0.05), 500, 0.0, 4);
  for (const Normals<float>& n : {estimate_normals(c.points, Knn{0}),
                                  estimate_normals(c.points, Within{std::numeric_limits<double>::quiet_NaN()}),
                                  estimate_normals(c.points, Within{-0.01})}) {
    CHECK(n.status == Status::invalid_argument);
    REQUIRE(n.normals.cols() == c.points.cols());
    CHECK(n.normals.hasNaN());
    CHECK(n.valid == 0);
  }
  const Matrix3Xf none(3, 0);
  CHECK(estimate_normals(none, Knn{10}).status != Status::ok);
  Matrix3Xf nans = Matrix3Xf::Constant(3, 20, std::numeric_limits<float>::quiet_NaN());
  const Normals<float> n = estimate_normals(nans, Within{0.02});
  CHECK(n.status != Status::ok);
  CHECK(n.valid == 0);
  CHECK(estimate_rsd(c.points, Matrix3Xf(3, 2)).status == Status::invalid_argument);  // normals of another size
}

TEST_CASE("helpers: RSD of a sphere is its radius, of a plane the cap", "[helpers]") {
  const test::TestCloud<double> ball = test::sample<double>(sim::Shape::sphere(0.05), 6000, 0.0, 5);
  const Rsd<double> r = estimate_rsd(ball.points, ball.normals, Within{0.02});
  REQUIRE(r.status == Status::ok);
  std::vector<double> rmin, rmax;
  for (Index i = 0; i < ball.points.cols(); ++i)
    if (r.point_status[static_cast<std::size_t>(i)] == PointStatus::ok) {
      rmin.push_back(r.r_min(i));
      rmax.push_back(r.r_max(i));
    }
  REQUIRE(rmin.size() > 5000);
  std::nth_element(rmin.begin(), rmin.begin() + rmin.size() / 2, rmin.end());
  std::nth_element(rmax.begin(), rmax.begin() + rmax.size() / 2, rmax.end());
  CHECK(rmin[rmin.size() / 2] == Approx(0.05).epsilon(0.05));
  CHECK(rmax[rmax.size() / 2] == Approx(0.05).epsilon(0.05));
  const test::TestCloud<double> plane = test::sample<double>(sim::Shape::plane(0.3, 0.3), 4000, 0.0, 6);
  const Rsd<double> p = estimate_rsd(plane.points, plane.normals, Within{0.02});
  REQUIRE(p.status == Status::ok);
  Index capped = 0, valid = 0;
  for (Index i = 0; i < plane.points.cols(); ++i)
    if (p.point_status[static_cast<std::size_t>(i)] == PointStatus::ok) {
      ++valid;
      capped += p.r_min(i) >= 0.2 - 1e-9;
    }
  CHECK(capped > valid * 9 / 10);
}

TEST_CASE("helpers: a simulated capture's cluster is classified in one call", "[helpers]") {
  const std::pair<const char*, PrimitiveClass> cases[] = {
      {"carton", PrimitiveClass::box}, {"can", PrimitiveClass::cylinder}, {"ball", PrimitiveClass::sphere}};
  for (const auto& [family, cls] : cases) {
    CAPTURE(family);
    sim::ObjectCapture cap;
    sim::View v;
    v.elevation = 0.6;
    REQUIRE(sim::capture_object(sim::find_object_family(family), v, 11, sim::CaptureParams{}, cap) == Status::ok);
    for (const DescriptorKind kind : {DescriptorKind::grsd, DescriptorKind::gpcsd}) {
      const Classification c = classify_cluster(make_point_span(cap.cluster), kind);
      REQUIRE(c.status == Status::ok);
      CHECK(c.cls == cls);
      CHECK(c.scores[0] + c.scores[1] + c.scores[2] == Approx(1.0f).margin(1e-4));
    }
  }
  // Too few points to describe: a status, and no class drawn from NaN scores.
  const Matrix3Xf few = Matrix3Xf::Random(3, 5) * 0.01f;
  const Classification c = classify_cluster(make_point_span(few));
  CHECK(c.status != Status::ok);
  CHECK(std::isnan(c.scores[0]));
}

TEST_CASE("helpers: fit_primitive gives each class's primitive on the support", "[helpers]") {
  Plane table;  // z = 0, normal up
  table.normal = Eigen::Vector3d::UnitZ();
  table.d = 0.0;
  const Vector3<float> above(0.3f, -0.4f, 0.8f);  // a sensor above the table (float: the firmware profile fits in float only)
  const test::TestCloud<float> ball = test::sample<float>(sim::Shape::sphere(0.04, pose(0, {0, 0, 1}, {0.1, 0, 0.04})), 3000, 0.0005, 7);
  const PrimitiveFit s = fit_primitive(make_point_span(ball.points), PrimitiveClass::sphere, table, above);
  REQUIRE(s.status == Status::ok);
  CHECK(s.sphere.radius == Approx(0.04).margin(0.001));
  CHECK((s.sphere.center - Eigen::Vector3d(0.1, 0, 0.04)).norm() < 0.002);

  const test::TestCloud<float> can = test::sample<float>(sim::Shape::cylinder(0.035, 0.12, true, pose(0, {0, 0, 1}, {0, 0.1, 0.06})), 4000, 0.0005, 8);
  // Its lowest 1.5 cm cut with the table, as a segmentation leaves it: a standing cylinder still
  // spans from the table to its top (stand_on_support, as the scene does).
  std::vector<Index> kept;
  for (Index i = 0; i < can.points.cols(); ++i)
    if (can.points(2, i) > 0.015f) kept.push_back(i);
  Matrix3Xf cut(3, static_cast<Index>(kept.size()));
  for (std::size_t k = 0; k < kept.size(); ++k) cut.col(static_cast<Index>(k)) = can.points.col(kept[k]);
  const PrimitiveFit c = fit_primitive(make_point_span(cut), PrimitiveClass::cylinder, table, above);
  REQUIRE(c.status == Status::ok);
  CHECK(c.cylinder.radius == Approx(0.035).margin(0.001));
  CHECK(c.cylinder.axis.dot(Eigen::Vector3d::UnitZ()) > 0.999);  // away from the table
  CHECK(c.cylinder.height == Approx(0.12).margin(0.002));
  CHECK(c.cylinder.center.z() == Approx(0.06).margin(0.001));

  const test::TestCloud<float> box = test::sample<float>(sim::Shape::box(0.10, 0.06, 0.08, pose(0.3, {0, 0, 1}, {-0.1, 0, 0.04})), 5000, 0.0005, 9);
  const PrimitiveFit b = fit_primitive(make_point_span(box.points), PrimitiveClass::box, table, above);
  REQUIRE(b.status == Status::ok);
  Eigen::Vector3d e = b.box.extents;
  std::sort(e.data(), e.data() + 3);
  CHECK(e(0) == Approx(0.06).margin(0.005));
  CHECK(e(1) == Approx(0.08).margin(0.005));
  CHECK(e(2) == Approx(0.10).margin(0.005));
  CHECK(b.cls == PrimitiveClass::box);
}

TEST_CASE("helpers: plan_grasps from a fitted primitive, with and without obstacles", "[helpers][grasp]") {
  Plane table;  // z = 0, normal up
  const Vector3<float> above(0.3f, -0.4f, 0.8f);
  const test::TestCloud<float> can =
      test::sample<float>(sim::Shape::cylinder(0.035, 0.12, true, pose(0, {0, 0, 1}, {0, 0.1, 0.06})), 4000, 0.0005, 8);
  const PrimitiveFit fit = fit_primitive(make_point_span(can.points), PrimitiveClass::cylinder, table, above);
  REQUIRE(fit.status == Status::ok);
  const Primitive prim = fit.primitive();
  REQUIRE(class_of(prim) == PrimitiveClass::cylinder);
  CHECK(std::get_if<Cylinder>(&prim)->radius == fit.cylinder.radius);
  const Eigen::Isometry3d T_base_camera = default_camera_pose(table, fit.cylinder.center);
  const SerialChain arm = jaco2_arm();

  const GraspPlan bare = plan_grasps(prim, table, arm, T_base_camera);
  REQUIRE(bare.status == Status::ok);
  REQUIRE(bare.ranked.size() == 1);
  REQUIRE(bare.ranked[0].size() > 4);  // side grasps around it and one from the top
  REQUIRE(bare.selected() != nullptr);
  const RankedGrasp& best = *bare.selected();
  CHECK(best.collision_free);
  CHECK((best.kappa > 0.0 && best.kappa <= 1.0));
  for (std::size_t k = 1; k < bare.ranked[0].size(); ++k)  // best first among the collision-free
    if (bare.ranked[0][k].collision_free) CHECK(bare.ranked[0][k].kappa <= best.kappa);
  // The grasp point within the can's reach: at its axis, between the table and the top.
  const Eigen::Vector3d g = best.grasp.position;
  CHECK(Eigen::Vector2d(g.x(), g.y() - 0.1).norm() < 0.035 + 1e-6);
  CHECK((g.z() > 0.0 && g.z() < 0.12 + 1e-6));

  // With the can's own points as obstacles a grasp that closes around it stays free; a wall of
  // points through the can's middle leaves none.
  const GraspPlan own = plan_grasps(prim, table, arm, T_base_camera, make_point_span(can.points));
  REQUIRE(own.selected() != nullptr);
  Matrix3Xf wall(3, 0);
  std::vector<Eigen::Vector3f> cols;
  for (int i = -30; i <= 30; ++i)
    for (int j = 1; j <= 40; ++j) cols.emplace_back(0.005f * float(i), 0.1f, 0.005f * float(j));
  wall.resize(3, static_cast<Index>(cols.size()));
  for (std::size_t k = 0; k < cols.size(); ++k) wall.col(static_cast<Index>(k)) = cols[k];
  const GraspPlan blocked = plan_grasps(prim, table, arm, T_base_camera, make_point_span(wall));
  CHECK(blocked.selected() == nullptr);
  for (const RankedGrasp& r : blocked.ranked[0]) CHECK_FALSE(r.collision_free);
}
