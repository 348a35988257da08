// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The footprint of points on a support plane: the circle and the roundness of their projected
// hull, and the height of their top, on shapes with known answers.
#include "support/catch.hpp"

#include <cmath>
#include <vector>

#include "support/surfaces.hpp"
#include "surfgrasp/fit/footprint.hpp"
#include "surfgrasp/sim/shapes.hpp"

using namespace surfgrasp;

namespace {


// Points of `shape` (sampled on its surface) above z = 0, as floats, in the frame `T`.
Eigen::Matrix3Xf sampled(const sim::Shape& shape, const Eigen::Isometry3d& T, Index count, double noise) {
  sim::Rng rng(5);
  const sim::SurfaceSample s = sim::sample_surface(shape, count, noise, rng);
  Eigen::Matrix3Xf out(3, s.points.cols());
  for (Index i = 0; i < s.points.cols(); ++i) out.col(i) = (T * s.points.col(i)).cast<float>();
  return out;
}

}  // namespace

TEST_CASE("footprint: a flat can's circle, roundness and top, in any frame", "[fit][footprint]") {
  // A can of radius 4 cm and height 3 cm standing on z = 0, seen in a tilted, shifted frame.
  const sim::Shape can = sim::Shape::cylinder(0.04, 0.03, true, Eigen::Isometry3d(Eigen::Translation3d(0.1, -0.2, 0.015)));
  const Eigen::Isometry3d T = test::pose(0.6, {0.3, -0.5, 0.2}, {0.2, 0.1, 1.1});
  const Eigen::Matrix3Xf pts = sampled(can, T, 6000, 0.0);
  Plane table;
  table.normal = T.linear() * Eigen::Vector3d::UnitZ();
  table.d = -table.normal.dot(T.translation());
  FootprintWorkspace ws;
  Footprint f;
  footprint(make_point_span(pts), table, ws, f);
  REQUIRE(f.status == Status::ok);
  CHECK(f.radius == Approx(0.04).margin(2e-4));
  CHECK((f.center - T * Eigen::Vector3d(0.1, -0.2, 0.0)).norm() < 2e-4);
  CHECK(f.circularity > 0.99);
  CHECK(f.rms < 1e-4);
  CHECK(f.top == Approx(0.03).margin(1e-6));  // the top disc, exactly
  CHECK(f.area == Approx(constants::pi<double> * 0.04 * 0.04).epsilon(0.01));
}

TEST_CASE("footprint: boxes are not round; noise does not move the top", "[fit][footprint]") {
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  Plane table;  // z = 0
  FootprintWorkspace ws;
  Footprint f;
  const Eigen::Matrix3Xf square = sampled(sim::Shape::box(0.08, 0.08, 0.03, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.015))), I, 6000, 0.0);
  footprint(make_point_span(square), table, ws, f);
  REQUIRE(f.status == Status::ok);
  CHECK(f.circularity == Approx(constants::pi<double> / 4).epsilon(0.01));
  const Eigen::Matrix3Xf oblong = sampled(sim::Shape::box(0.16, 0.08, 0.03, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.015))), I, 6000, 0.0);
  footprint(make_point_span(oblong), table, ws, f);
  CHECK(f.circularity == Approx(constants::pi<double> * 2.0 / 9.0).epsilon(0.01));  // 4 pi 2 a^2 / (6 a)^2
  // 2 mm of noise along the normals: the top face's height stays within a millimetre.
  const Eigen::Matrix3Xf noisy = sampled(sim::Shape::box(0.16, 0.08, 0.03, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.015))), I, 6000, 0.002);
  footprint(make_point_span(noisy), table, ws, f);
  CHECK(f.top == Approx(0.03).margin(1e-3));
}

TEST_CASE("footprint: no points, NaN points and a line give a status", "[fit][footprint]") {
  Plane table;
  FootprintWorkspace ws;
  Footprint f;
  Eigen::Matrix3Xf none(3, 0);
  footprint(make_point_span(none), table, ws, f);
  CHECK(f.status == Status::empty_input);
  Eigen::Matrix3Xf nan = Eigen::Matrix3Xf::Constant(3, 5, std::nanf(""));
  footprint(make_point_span(nan), table, ws, f);
  CHECK(f.status == Status::empty_input);
  Eigen::Matrix3Xf line(3, 10);
  for (int i = 0; i < 10; ++i) line.col(i) = Eigen::Vector3f(0.01f * float(i), 0.0f, 0.02f);
  footprint(make_point_span(line), table, ws, f);
  CHECK(f.status == Status::degenerate);
  CHECK(f.top == Approx(0.02).margin(1e-6));
}
