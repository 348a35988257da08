// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The features on PCL's real clouds in ../shared/data (skipped when the folder is absent).
#include "support/catch.hpp"

#include <fstream>

#include "support/shared_data.hpp"
#include "support/surfaces.hpp"
#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/features/principal_curvature.hpp"
#include "surfgrasp/features/rsd.hpp"
#include "surfgrasp/io/cloud.hpp"

using namespace surfgrasp;

namespace {

template <class S>
struct Run {
  Normals<S> normals;
  Rsd<S> exact, pcl;
  PrincipalCurvatures<S> pc;
};

template <class S>
Run<S> run_features(const Matrix3X<S>& pts, S normal_radius) {
  const PointSpan<S> span = make_point_span(pts);
  NeighborIndex<S> tree;
  REQUIRE(tree.build(span) == Status::ok);
  Run<S> r;
  r.normals = estimate_normals(span, RadiusSearch<S>{tree, normal_radius});
  const PointSpan<S> ns = make_point_span(r.normals.normals);
  RsdParams p;
  r.exact = estimate_rsd(span, ns, RadiusSearch<S>{tree, S(p.radius)}, p);
  p.method = RsdMethod::pcl;
  r.pcl = estimate_rsd(span, ns, RadiusSearch<S>{tree, S(p.radius)}, p);
  r.pc = estimate_principal_curvatures(span, ns, RadiusSearch<S>{tree, S(0.02)});
  return r;
}
}  // namespace

TEMPLATE_TEST_CASE("features of milk.pcd (a Kinect carton)", "[real]", SURFGRASP_SCALARS) {
  using S = TestType;
  io::Cloud c;
  if (!test::load_shared("milk.pcd", c)) return;
  const Matrix3X<S> pts = c.xyz<S>();
  REQUIRE(pts.cols() == 13704);
  const Run<S> r = run_features<S>(pts, S(0.015));
  CHECK(r.normals.valid == 13704);
  CHECK(r.exact.valid == 13704);
  CHECK(r.pcl.valid == 13704);
  CHECK(r.pc.valid == 13704);
  for (Index i = 0; i < pts.cols(); ++i) {
    CHECK(std::abs(r.normals.normals.col(i).norm() - S(1)) < S(1e-5));
    // Normals face the sensor at the origin.
    CHECK(r.normals.normals.col(i).dot(-pts.col(i)) >= S(0));
    CHECK(r.exact.r_min(i) > S(0));
    CHECK(r.exact.r_min(i) <= r.exact.r_max(i));
    CHECK(r.exact.r_max(i) <= S(0.2));
    CHECK(r.pcl.r_min(i) <= r.pcl.r_max(i));
    CHECK(r.pcl.r_max(i) <= S(0.22) * S(1.0000001));
    CHECK(r.pc.pc1(i) >= r.pc.pc2(i));
  }
  // A carton: flat faces dominate, so most points have an r_max at the plane cap.
  Index capped = 0;
  for (Index i = 0; i < pts.cols(); ++i) capped += r.exact.r_max(i) >= S(0.2) * S(0.999) ? 1 : 0;
  INFO("exact r_max at the cap for " << capped << " of 13704 points");
  CHECK(capped > 13704 / 2);
}

TEST_CASE("features of milk.pcd agree in float and double", "[real]") {
  io::Cloud c;
  if (!test::load_shared("milk.pcd", c)) return;
  const Run<float> f = run_features<float>(c.xyz<float>(), 0.015f);
  const Run<double> d = run_features<double>(c.xyz<double>(), 0.015);
  // The same points (float values widened), so the lists are the same but for neighbours within
  // float rounding of the radius; the medians agree to 0.1 %.
  CHECK(test::median_finite(f.exact.r_min) == Approx(test::median_finite(d.exact.r_min)).epsilon(1e-3));
  CHECK(test::median_finite(f.pcl.r_min) == Approx(test::median_finite(d.pcl.r_min)).epsilon(1e-3));
  CHECK(test::median_finite(f.pc.pc1) == Approx(test::median_finite(d.pc.pc1)).epsilon(1e-3));
  Index close = 0;
  for (Index i = 0; i < 13704; ++i)
    close += (f.normals.normals.col(i).cast<double>() - d.normals.normals.col(i)).norm() < 1e-4 ? 1 : 0;
  CHECK(close >= 13704 * 99 / 100);
}

TEST_CASE("sac_plane_test.pcd reads as mostly planar", "[real]") {
  io::Cloud c;
  if (!test::load_shared("sac_plane_test.pcd", c)) return;
  const Matrix3Xd pts = c.xyz<double>();
  REQUIRE(pts.cols() == 3283);
  const Run<double> r = run_features<double>(pts, 0.03);
  // A plane for RANSAC tests (with outliers): most points get a normal, and the exact RSD
  // reads most of it as plane-like.
  CHECK(r.normals.valid > 3283 * 95 / 100);
  CHECK(test::median_finite(r.exact.r_min) > 0.1);
}
