// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "support/catch.hpp"

#include "support/features.hpp"
#include "support/surfaces.hpp"
#include "surfgrasp/features/rsd.hpp"

using namespace surfgrasp;
using test::pose;

namespace {
// The set-up: 2 cm RSD search radius; normals from 1.5 cm neighbourhoods.
constexpr double kRsdRadius = 0.02;
constexpr double kNormalRadius = 0.015;

template <class S>
Rsd<S> rsd_of(const Matrix3X<S>& pts, RsdMethod method, const Vector3<S>& viewpoint,
              double rsd_radius = kRsdRadius) {
  test::Features<S> f;
  test::compute_normals<S>(pts, S(kNormalRadius), viewpoint, f);
  Neighborhoods<S> nb;
  const auto span = make_point_span(pts);
  REQUIRE(f.tree.radius_all(span, S(rsd_radius), 4096, nb) == Status::ok);
  RsdParams p;
  p.method = method;
  p.radius = S(rsd_radius);
  return estimate_rsd(span, make_point_span(f.normals.normals), nb, p);
}

// Points of a sampled cylinder away from its ends (the caps and rims are not cylinder).
template <class S>
Matrix3X<S> middle_band(const Matrix3X<S>& pts, double half_height) {
  std::vector<Index> keep;
  for (Index i = 0; i < pts.cols(); ++i)
    if (std::abs(static_cast<double>(pts(2, i))) < half_height) keep.push_back(i);
  Matrix3X<S> out(3, static_cast<Index>(keep.size()));
  for (std::size_t j = 0; j < keep.size(); ++j) out.col(static_cast<Index>(j)) = pts.col(keep[j]);
  return out;
}

template <class V>
VectorX<double> subset(const V& v, Index n) {
  return v.head(n).template cast<double>();
}
}  // namespace

TEMPLATE_TEST_CASE("exact RSD of a clean sphere is its radius", "[rsd]", SURFGRASP_SCALARS) {
  using S = TestType;
  // 12000 points on r = 5 cm (~ 480 neighbours per 2 cm ball).
  const auto sphere = test::sample<S>(sim::Shape::sphere(0.05), 12000, 0.0, 21);
  const Rsd<S> r = rsd_of<S>(sphere.points, RsdMethod::exact, Vector3<S>::Zero());
  REQUIRE(r.status == Status::ok);
  REQUIRE(r.valid == 12000);
  // Measured: every point within 2.8 %, the median within 0.4 %.
  CHECK(test::quantile_rel_error(r.r_min, 0.05, 0.5) < 0.01);
  CHECK(test::quantile_rel_error(r.r_max, 0.05, 0.5) < 0.01);
  CHECK(test::quantile_rel_error(r.r_min, 0.05, 0.95) < 0.03);
  CHECK(test::quantile_rel_error(r.r_max, 0.05, 0.95) < 0.03);
}

TEMPLATE_TEST_CASE("exact RSD of a clean cylinder: r_min is its radius, r_max the plane cap",
                   "[rsd]", SURFGRASP_SCALARS) {
  using S = TestType;
  const auto T = pose(0.9, {1, 1, 0}, {0.2, 0.1, 0.9});
  // Open cylinder r = 3 cm, 20 cm long; test the points at least 3 cm from the ends.
  auto cyl = test::sample<S>(sim::Shape::cylinder(0.03, 0.2, false), 20000, 0.0, 22);
  const Matrix3X<S> local = cyl.points;
  const Matrix3X<S> pts = test::transform<S>(T, local);
  const Rsd<S> r = rsd_of<S>(pts, RsdMethod::exact, (T * Eigen::Vector3d::Zero()).cast<S>());
  std::vector<double> rmin, rmax;
  for (Index i = 0; i < pts.cols(); ++i) {
    if (std::abs(static_cast<double>(local(2, i))) > 0.07) continue;
    REQUIRE(r.point_status[i] == PointStatus::ok);
    rmin.push_back(r.r_min(i));
    rmax.push_back(r.r_max(i));
  }
  const Eigen::Map<const Eigen::VectorXd> rmin_v(rmin.data(), Index(rmin.size())), rmax_v(rmax.data(), Index(rmax.size()));
  CHECK(test::quantile_rel_error(rmin_v, 0.03, 0.5) < 0.01);
  CHECK(test::quantile_rel_error(rmin_v, 0.03, 0.95) < 0.03);
  CHECK(test::median_finite(rmax_v) > 0.9 * 0.2);
}

TEMPLATE_TEST_CASE("exact RSD with 0.3 mm noise stays within 10 %", "[rsd]", SURFGRASP_SCALARS) {
  using S = TestType;
  const auto sphere = test::sample<S>(sim::Shape::sphere(0.05), 12000, 0.0003, 23);
  const Rsd<S> rs = rsd_of<S>(sphere.points, RsdMethod::exact, Vector3<S>::Zero());
  CHECK(test::median_finite(rs.r_min) == Approx(0.05).epsilon(0.10));
  CHECK(test::median_finite(rs.r_max) == Approx(0.05).epsilon(0.10));

  auto cyl = test::sample<S>(sim::Shape::cylinder(0.03, 0.2, false), 20000, 0.0003, 24);
  const Rsd<S> rc = rsd_of<S>(cyl.points, RsdMethod::exact, Vector3<S>::Zero());
  std::vector<double> rmin;
  for (Index i = 0; i < cyl.points.cols(); ++i)
    if (std::abs(static_cast<double>(cyl.points(2, i))) < 0.07 && rc.point_status[i] == PointStatus::ok)
      rmin.push_back(rc.r_min(i));
  std::nth_element(rmin.begin(), rmin.begin() + static_cast<std::ptrdiff_t>(rmin.size() / 2), rmin.end());
  CHECK(rmin[rmin.size() / 2] == Approx(0.03).epsilon(0.10));
}

TEMPLATE_TEST_CASE("RSD of a plane reaches the plane cap", "[rsd]", SURFGRASP_SCALARS) {
  using S = TestType;
  const auto plane = test::sample<S>(sim::Shape::plane(0.3, 0.3), 20000, 0.0, 25);
  const Rsd<S> ex = rsd_of<S>(plane.points, RsdMethod::exact, Vector3<S>(0, 0, 1));
  CHECK(test::median_finite(ex.r_min) == Approx(0.2));
  CHECK(test::median_finite(ex.r_max) == Approx(0.2));
  // PCL: both fits hit the cap, then 0.9 * 0.2 and 1.1 * 0.2.
  const Rsd<S> pc = rsd_of<S>(plane.points, RsdMethod::pcl, Vector3<S>(0, 0, 1));
  CHECK(test::median_finite(pc.r_min) == Approx(0.9 * 0.2).epsilon(1e-6));
  CHECK(test::median_finite(pc.r_max) == Approx(1.1 * 0.2).epsilon(1e-6));
}

TEMPLATE_TEST_CASE("PCL's RSD has its documented bias on a sphere and a cylinder", "[rsd]", SURFGRASP_SCALARS) {
  using S = TestType;
  // REFERENCE.md: on r = 5 cm with R = 2 cm PCL gives r_min ~ 38 mm, r_max ~ 65 mm; on a 3 cm
  // cylinder r_min ~ 23 mm. The binned min/max angles make the bias; it depends weakly on density.
  const auto sphere = test::sample<S>(sim::Shape::sphere(0.05), 12000, 0.0, 26);
  const Rsd<S> r = rsd_of<S>(sphere.points, RsdMethod::pcl, Vector3<S>::Zero());
  CHECK(test::median_finite(r.r_min) == Approx(0.038).epsilon(0.12));
  CHECK(test::median_finite(r.r_max) == Approx(0.065).epsilon(0.12));
  auto cyl = test::sample<S>(sim::Shape::cylinder(0.03, 0.2, false), 20000, 0.0, 27);
  const Rsd<S> rc = rsd_of<S>(cyl.points, RsdMethod::pcl, Vector3<S>::Zero());
  CHECK(test::median_finite(subset(rc.r_min, rc.r_min.size())) == Approx(0.023).epsilon(0.15));
}

TEMPLATE_TEST_CASE("RSD is invariant to rigid motion and point order", "[rsd]", SURFGRASP_SCALARS) {
  using S = TestType;
  const auto sphere = test::sample<S>(sim::Shape::sphere(0.04), 6000, 0.0002, 28);
  const auto T = pose(2.0, {0.3, 1, -0.5}, {1.5, -0.7, 2.2});
  const Matrix3X<S> moved = test::transform<S>(T, sphere.points);
  for (RsdMethod m : {RsdMethod::exact, RsdMethod::pcl}) {
    const Rsd<S> a = rsd_of<S>(sphere.points, m, Vector3<S>::Zero());
    const Rsd<S> b = rsd_of<S>(moved, m, (T * Eigen::Vector3d::Zero()).cast<S>());
    const Matrix3X<S> rev = sphere.points.rowwise().reverse();
    const Rsd<S> c = rsd_of<S>(rev, m, Vector3<S>::Zero());
    // Float rounding near 2 m moves a neighbour across the radius or a bin edge now and then:
    // compare the medians and require 99 % of points to agree closely.
    CHECK(test::median_finite(a.r_min) == Approx(test::median_finite(b.r_min)).epsilon(0.01));
    CHECK(test::median_finite(a.r_max) == Approx(test::median_finite(b.r_max)).epsilon(0.01));
    Index agree_b = 0, agree_c = 0;
    const double tol = sizeof(S) == 4 ? 1e-3 : 1e-9;
    for (Index i = 0; i < 6000; ++i) {
      if (std::abs(double(a.r_min(i)) - double(b.r_min(i))) <= tol * double(a.r_min(i))) ++agree_b;
      if (std::abs(double(a.r_min(i)) - double(c.r_min(5999 - i))) <= tol * double(a.r_min(i))) ++agree_c;
    }
    CHECK(agree_b >= 5940);
    CHECK(agree_c >= 5940);
  }
}

TEMPLATE_TEST_CASE("RSD reports bad input and parameters", "[rsd]", SURFGRASP_SCALARS) {
  using S = TestType;
  const S nan = std::numeric_limits<S>::quiet_NaN();
  Matrix3X<S> pts(3, 4);
  pts << 0, S(0.001), 0, 1, 0, 0, S(0.001), 1, 0, 0, 0, 1;  // a tiny triangle and a loner
  pts.colwise() += Vector3<S>(S(0.5), S(0.25), S(2));      // (off the origin: no return there)
  Matrix3X<S> nrm = Matrix3X<S>::Zero(3, 4);
  nrm.row(2).setOnes();
  nrm(0, 1) = nan;  // one neighbour without a normal
  NeighborIndex<S> tree;
  REQUIRE(tree.build(make_point_span(pts)) == Status::ok);
  Neighborhoods<S> nb;
  REQUIRE(tree.radius_all(make_point_span(pts), S(0.02), 16, nb) == Status::ok);
  RsdParams p;
  for (RsdMethod m : {RsdMethod::exact, RsdMethod::pcl}) {
    p.method = m;
    const Rsd<S> r = estimate_rsd(make_point_span(pts), make_point_span(nrm), nb, p);
    CHECK(r.point_status[3] == PointStatus::too_few_neighbors);  // alone
    CHECK(r.point_status[1] == PointStatus::invalid_point);  // its own normal is NaN
    CHECK(std::isnan(r.r_min(3)));
    CHECK(std::isnan(r.r_max(1)));
  }
  // exact needs 3 usable neighbours: point 0 has two (one without a normal): too few.
  p.method = RsdMethod::exact;
  const Rsd<S> r = estimate_rsd(make_point_span(pts), make_point_span(nrm), nb, p);
  CHECK(r.point_status[0] == PointStatus::too_few_neighbors);
  for (auto bad : {RsdParams{RsdMethod::exact, S(0)}, RsdParams{RsdMethod::pcl, S(0.02), S(-1)},
                   RsdParams{RsdMethod::pcl, S(0.02), S(0.2), 0},
                   RsdParams{RsdMethod::pcl, S(0.02), S(0.2), 65}}) {
    CHECK(estimate_rsd(make_point_span(pts), make_point_span(nrm), nb, bad).status ==
          Status::invalid_argument);
  }
}

TEST_CASE("exact RSD flags neighbours on one line as degenerate", "[rsd]") {
  // Query at q with normal z; neighbours only along the x axis: the y curvature is
  // unobservable.
  const Eigen::Vector3d q(0.5, 0.25, 1.0);
  Matrix3Xd pts(3, 6);
  Matrix3Xd nrm(3, 6);
  for (Index i = 0; i < 6; ++i) {
    pts.col(i) = q + Eigen::Vector3d(0.003 * i, 0, 0);
    nrm.col(i) << 0, 0, 1;
  }
  std::vector<Neighbor<double>> nb;
  for (Index i = 0; i < 6; ++i) nb.push_back({i, (pts.col(i) - q).squaredNorm()});
  double lo, hi;
  RsdWorkspace ws;
  CHECK(rsd_exact_at<double>(q, Eigen::Vector3d::UnitZ(), make_point_span(pts),
                             make_point_span(nrm), Span<const Neighbor<double>>(nb.data(), nb.size()),
                             RsdParams{}, ws, lo, hi) == PointStatus::degenerate);
  CHECK(std::isnan(lo));
}

TEST_CASE("PCL's RSD on a hand-computed neighbourhood", "[rsd]") {
  // Reference normal z; neighbour 1 at 5 mm with 0.1 rad, neighbour 2 at 15 mm with 0.25 rad;
  // R = 2 cm, 5 bins of 4 mm: bins 1 and 3. min and max angle per bin coincide, so both fits give
  // r = (0.1 * 0.006 + 0.25 * 0.014) / (0.1^2 + 0.25^2) through the bin centres 6 and 14 mm.
  Matrix3Xd nrm(3, 3);
  nrm.col(0) << 0, 0, 1;
  nrm.col(1) << std::sin(0.1), 0, std::cos(0.1);
  nrm.col(2) << 0, std::sin(0.25), std::cos(0.25);
  std::vector<Neighbor<double>> nb = {{0, 0.0}, {1, 0.005 * 0.005}, {2, 0.015 * 0.015}};
  double lo, hi;
  REQUIRE(rsd_pcl_at<double>(make_point_span(nrm), Span<const Neighbor<double>>(nb.data(), 3),
                             RsdParams{RsdMethod::pcl}, lo, hi) == PointStatus::ok);
  const double r = (0.1 * 0.006 + 0.25 * 0.014) / (0.1 * 0.1 + 0.25 * 0.25);
  CHECK(lo == Approx(float(float(r) * 0.9f)).epsilon(1e-6));
  CHECK(hi == Approx(float(float(r) * 1.1f)).epsilon(1e-6));
}
