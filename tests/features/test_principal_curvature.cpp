// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "support/catch.hpp"

#include "support/features.hpp"
#include "support/surfaces.hpp"
#include "surfgrasp/features/principal_curvature.hpp"

using namespace surfgrasp;
using test::pose;

namespace {
template <class S>
PrincipalCurvatures<S> pc_of(const Matrix3X<S>& pts, double radius, const Vector3<S>& vp) {
  test::Features<S> f;
  test::compute_normals<S>(pts, S(0.01), vp, f);
  Neighborhoods<S> nb;
  REQUIRE(f.tree.radius_all(make_point_span(pts), S(radius), 4096, nb) == Status::ok);
  return estimate_principal_curvatures(make_point_span(pts), make_point_span(f.normals.normals), nb);
}
}  // namespace

TEMPLATE_TEST_CASE("principal curvatures of a sphere, a cylinder and a plane", "[pc]", SURFGRASP_SCALARS) {
  using S = TestType;
  const double rho = 0.015;
  {
    const auto s = test::sample<S>(sim::Shape::sphere(0.05), 12000, 0.0, 31);
    const auto pc = pc_of<S>(s.points, rho, Vector3<S>::Zero());
    REQUIRE(pc.valid == 12000);
    // 1/r = 20 1/m for both; PCL's pc ~ rho^2 / (4 r^2) = 0.0225 on a full disc of radius rho.
    // k1 >= k2 by definition, so the sampling's anisotropy splits them about 1/r: measured, k1 is
    // 3.2 % high and k2 3.3 % low at the median (6.9 % for 95 % of the points); their mean, the
    // mean curvature, is 1/r within 0.1 % at the median.
    const VectorX<double> mean = (pc.k1.template cast<double>() + pc.k2.template cast<double>()) / 2.0;
    CHECK(test::quantile_rel_error(mean, 20.0, 0.5) < 0.01);
    CHECK(test::quantile_rel_error(mean, 20.0, 0.95) < 0.03);
    CHECK(test::quantile_rel_error(pc.k1, 20.0, 0.5) < 0.04);
    CHECK(test::quantile_rel_error(pc.k2, 20.0, 0.5) < 0.04);
    CHECK(test::quantile_rel_error(pc.k1, 20.0, 0.95) < 0.08);
    CHECK(test::quantile_rel_error(pc.k2, 20.0, 0.95) < 0.08);
    CHECK(test::median_finite(pc.pc1) == Approx(rho * rho / (4 * 0.05 * 0.05)).epsilon(0.1));
  }
  {
    const auto c = test::sample<S>(sim::Shape::cylinder(0.03, 0.2, false), 20000, 0.0, 32);
    const auto pc = pc_of<S>(c.points, rho, Vector3<S>::Zero());
    std::vector<double> k1, k2, along;
    for (Index i = 0; i < c.points.cols(); ++i) {
      if (std::abs(double(c.points(2, i))) > 0.07 || pc.point_status[i] != PointStatus::ok) continue;
      k1.push_back(pc.k1(i));
      k2.push_back(pc.k2(i));
      along.push_back(std::abs(double(pc.direction(2, i))));  // direction vs the axis (z)
    }
    const auto med = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    const Eigen::Map<const Eigen::VectorXd> k1_v(k1.data(), Index(k1.size()));
    // Measured: 1.8 % at the median, 5.3 % for 95 % of the points (k1 is the larger of two).
    CHECK(test::quantile_rel_error(k1_v, 1.0 / 0.03, 0.5) < 0.025);
    CHECK(test::quantile_rel_error(k1_v, 1.0 / 0.03, 0.95) < 0.065);
    // ~0: what remains is the estimated normals' ~1 % error against k1 = 33 1/m.
    CHECK(med(k2) < 1.0);
    CHECK(med(along) < 0.05);            // the principal direction goes round, not along
  }
  {
    const auto p = test::sample<S>(sim::Shape::plane(0.2, 0.2), 10000, 0.0, 33);
    const auto pc = pc_of<S>(p.points, rho, Vector3<S>(0, 0, 1));
    CHECK(test::median_finite(pc.pc1) < 1e-8);
    CHECK(test::median_finite(pc.k1) < 0.05);
  }
}

TEMPLATE_TEST_CASE("principal curvatures are rigid-motion invariant", "[pc]", SURFGRASP_SCALARS) {
  using S = TestType;
  const auto s = test::sample<S>(sim::Shape::cylinder(0.04, 0.2, false), 8000, 0.0, 34);
  const auto T = pose(0.8, {1, -1, 2}, {0.5, 1.0, -1.5});
  const auto a = pc_of<S>(s.points, 0.015, Vector3<S>::Zero());
  const auto b = pc_of<S>(test::transform<S>(T, s.points), 0.015, (T * Eigen::Vector3d::Zero()).cast<S>());
  Index agree = 0;
  for (Index i = 0; i < 8000; ++i) {
    if (a.point_status[i] != PointStatus::ok) continue;
    const double rel = std::abs(double(a.pc1(i)) - double(b.pc1(i))) / double(a.pc1(i));
    if (rel < (sizeof(S) == 4 ? 1e-3 : 1e-9)) ++agree;
  }
  CHECK(agree >= 7920);  // a neighbour may cross the radius under float rounding
}

TEMPLATE_TEST_CASE("principal curvatures report bad input", "[pc]", SURFGRASP_SCALARS) {
  using S = TestType;
  Matrix3X<S> pts(3, 5);
  pts << 0, S(0.001), 0, 1, std::numeric_limits<S>::quiet_NaN(), 0, 0, S(0.001), 1, 0, 0, 0, 0, 1, 0;
  pts.colwise() += Vector3<S>(S(0.5), S(0.25), S(2));  // (off the origin: no return there)
  Matrix3X<S> nrm = Matrix3X<S>::Zero(3, 5);
  nrm.row(2).setOnes();
  NeighborIndex<S> tree;
  REQUIRE(tree.build(make_point_span(pts)) == Status::ok);
  Neighborhoods<S> nb;
  REQUIRE(tree.radius_all(make_point_span(pts), S(0.01), 16, nb) == Status::ok);
  const auto pc = estimate_principal_curvatures(make_point_span(pts), make_point_span(nrm), nb);
  CHECK(pc.point_status[0] == PointStatus::ok);
  CHECK(pc.pc1(0) == S(0));  // identical normals: zero curvature, defined
  CHECK(pc.point_status[3] == PointStatus::too_few_neighbors);
  CHECK(pc.point_status[4] == PointStatus::invalid_point);
  CHECK(std::isnan(pc.pc1(3)));
  CHECK(std::isnan(pc.k1(4)));
}
