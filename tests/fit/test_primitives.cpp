// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// RANSAC + LM primitive fits: planted planes, spheres and cylinders recovered from noisy, partial,
// outlier-ridden samples at random poses (float and double); Jacobians against finite
// differences; radius limits; degenerate samples and bad input.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "support/catch.hpp"
#include "surfgrasp/fit/primitives.hpp"
#include "surfgrasp/sim/shapes.hpp"

#include "../../src/fit/fit_detail.hpp"  // the fits' residuals and scorers, internal
#include "../../src/fit/levenberg_marquardt.hpp"  // the fits' LM, internal
#include "../../src/simd/cpu.hpp"

using namespace surfgrasp;

namespace {

Eigen::Isometry3d random_pose(sim::Rng& rng, double depth = 1.0) {
  const Eigen::Vector3d axis = Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized();
  return Eigen::Translation3d(rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 0.2), depth) *
         Eigen::AngleAxisd(rng.uniform(0, 3.14), axis);
}

// Points of `shape` seen from the origin (normals facing it: a one-view partial surface), with
// Gaussian noise and a fraction of uniform outliers in the shape's bounding box.
struct Sample {
  Eigen::Matrix3Xd pts, nrm;
};
Sample partial(const sim::Shape& shape, Index n, double noise, double outliers, sim::Rng& rng, bool cull = true) {
  const auto s = sim::sample_surface(shape, 4 * n, noise, rng);
  Sample out;
  out.pts.resize(3, 0);
  std::vector<Index> keep;
  for (Index i = 0; i < s.points.cols() && static_cast<Index>(keep.size()) < n; ++i)
    if (!cull || s.normals.col(i).dot(-s.points.col(i)) > 0.1) keep.push_back(i);
  const auto n_out = static_cast<Index>(outliers * double(keep.size()) / (1.0 - outliers));
  out.pts.resize(3, static_cast<Index>(keep.size()) + n_out);
  out.nrm.resize(3, out.pts.cols());
  for (std::size_t k = 0; k < keep.size(); ++k) {
    out.pts.col(static_cast<Index>(k)) = s.points.col(keep[k]);
    Eigen::Vector3d nn = s.normals.col(keep[k]) + 0.05 * Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian());
    out.nrm.col(static_cast<Index>(k)) = nn.normalized();
  }
  const Eigen::Vector3d c = shape.T_world_shape.translation();
  const double R = shape.bounding_radius();
  for (Index k = static_cast<Index>(keep.size()); k < out.pts.cols(); ++k) {
    out.pts.col(k) = c + R * Eigen::Vector3d(rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5), rng.uniform(-1.5, 1.5));
    out.nrm.col(k) = Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized();
  }
  return out;
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180.0 / constants::pi<double>;
}

// One of the cylinder tests' planted cylinders: r 2.5-8 cm, h 10-25 cm, a random pose, seen from
// one side with 1 mm noise and 30 % outliers (drawn in this order: one seed, the same cylinders).
struct PlantedCylinder {
  double r = 0.0, h = 0.0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  Sample s;
};
PlantedCylinder planted_cylinder(sim::Rng& rng) {
  PlantedCylinder c;
  c.r = rng.uniform(0.025, 0.08);
  c.h = rng.uniform(0.1, 0.25);
  c.pose = random_pose(rng);
  c.s = partial(sim::Shape::cylinder(c.r, c.h, false, c.pose), 2500, 0.001, 0.3, rng);
  return c;
}

}  // namespace

TEMPLATE_TEST_CASE("fit_plane recovers planted planes", "[fit][plane]", SURFGRASP_SCALARS) {
  sim::Rng rng(1);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Isometry3d pose = random_pose(rng);
    const sim::Shape shape = sim::Shape::plane(0.4, 0.3, pose);
    const Sample s = partial(shape, 3000, 0.002, 0.4, rng, false);  // a plane patch is seen from either side
    const Matrix3X<TestType> pts = s.pts.cast<TestType>();
    RansacParams p;
    p.seed = 10 + trial;
    const PlaneFit f = fit_plane(make_point_span(pts), p);
    REQUIRE(f.status == Status::ok);
    const Eigen::Vector3d n_true = pose.linear().col(2);
    CHECK(angle_deg(f.model.normal, n_true) < 0.5);
    CHECK(std::abs(f.model.normal.dot(pose.translation()) + f.model.d) < 0.001);
    CHECK(f.rms < 0.003);
    CHECK(f.rms > 0.001);  // the noise is 2 mm: a fit cannot beat it
    CHECK(f.inliers.size() >= 0.9 * 0.6 * double(pts.cols()));
    CHECK(f.covariance.diagonal().minCoeff() > 0.0);
    CHECK(std::sqrt(f.covariance(2, 2)) < 1e-3);  // offset known to well under a millimetre
  }
}

TEMPLATE_TEST_CASE("fit_sphere recovers planted spheres from one view", "[fit][sphere]", SURFGRASP_SCALARS) {
  sim::Rng rng(2);
  for (int trial = 0; trial < 10; ++trial) {
    const double r = rng.uniform(0.03, 0.12);
    const Eigen::Isometry3d pose = random_pose(rng);
    const Sample s = partial(sim::Shape::sphere(r, pose), 2000, 0.001, 0.3, rng);
    const Matrix3X<TestType> pts = s.pts.cast<TestType>();
    RansacParams p;
    p.threshold = 0.005;
    p.seed = trial;
    const SphereFit f = fit_sphere(make_point_span(pts), p);
    REQUIRE(f.status == Status::ok);
    CHECK((f.model.center - pose.translation()).norm() < 0.003);
    CHECK(std::abs(f.model.radius - r) < 0.002);
    CHECK(f.rms < 0.002);
    CHECK(std::sqrt(f.covariance(3, 3)) < 0.002);
  }
}

TEMPLATE_TEST_CASE("fit_cylinder recovers planted cylinders from one view", "[fit][cylinder]", SURFGRASP_SCALARS) {
  sim::Rng rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const PlantedCylinder c = planted_cylinder(rng);
    const double r = c.r, h = c.h;
    const Eigen::Isometry3d& pose = c.pose;
    const Sample& s = c.s;
    const Matrix3X<TestType> pts = s.pts.cast<TestType>();
    const Matrix3X<TestType> nrm = s.nrm.cast<TestType>();
    RansacParams p;
    p.threshold = 0.005;
    p.seed = trial;
    const CylinderFit f = fit_cylinder(make_point_span(pts), make_point_span(nrm), p);
    INFO("trial " << trial << " r " << r);
    REQUIRE(f.status == Status::ok);
    const Eigen::Vector3d axis = pose.linear().col(2);
    CHECK(angle_deg(f.model.axis, axis) < 1.5);
    const Eigen::Vector3d off = f.model.center - pose.translation();
    CHECK((off - off.dot(axis) * axis).norm() < 0.003);  // centre on the true axis
    CHECK(std::abs(f.model.radius - r) < 0.002);
    CHECK(f.model.radius > 0.0);
    CHECK(f.model.height > 0.6 * h);
    CHECK(f.model.height < 1.25 * h);  // inliers of the infinite surface can extend it a little
    CHECK(f.model.axis.norm() == Approx(1.0));
  }
}

TEMPLATE_TEST_CASE("fit_cylinder_with_axis: sampled, and started from a free fit", "[fit][cylinder]", SURFGRASP_SCALARS) {
  sim::Rng rng(3);  // the planted cylinders of the test above
  for (int trial = 0; trial < 8; ++trial) {
    const PlantedCylinder c = planted_cylinder(rng);
    const double r = c.r;
    const Eigen::Vector3d axis = c.pose.linear().col(2);
    const Eigen::Isometry3d& pose = c.pose;
    const Sample& s = c.s;
    const Matrix3X<TestType> pts = s.pts.cast<TestType>();
    const Matrix3X<TestType> nrm = s.nrm.cast<TestType>();
    RansacParams p;
    p.threshold = 0.005;
    p.seed = trial;
    INFO("trial " << trial << " r " << r);
    FitWorkspace ws;
    CylinderFit sampled, free, started;
    fit_cylinder_with_axis(make_point_span(pts), make_point_span(nrm), axis, p, RadiusLimits{}, 0.5, ws, sampled);
    REQUIRE(sampled.status == Status::ok);
    CHECK(sampled.iterations > 0);
    CHECK(sampled.model.axis == axis);  // held exactly, not refitted
    const Eigen::Vector3d off = sampled.model.center - pose.translation();
    CHECK((off - off.dot(axis) * axis).norm() < 0.003);
    CHECK(std::abs(sampled.model.radius - r) < 0.002);
    // A start off the axis by 3 mm (only its point and radius count: the axis is the given one).
    fit_cylinder(make_point_span(pts), make_point_span(nrm), p, RadiusLimits{}, 0.5, ws, free);
    REQUIRE(free.status == Status::ok);
    Cylinder start = free.model;
    start.point += 0.003 * axis.unitOrthogonal();
    start.radius += 0.002;
    fit_cylinder_with_axis(make_point_span(pts), make_point_span(nrm), axis, start, p, RadiusLimits{}, 0.5, ws, started);
    REQUIRE(started.status == Status::ok);
    CHECK(started.iterations == 0);
    CHECK(started.model.axis == axis);
    // The same optimum as the sampled fit's: the same inliers within a few, the same cylinder
    // within a fraction of the noise.
    CHECK(std::abs(started.model.radius - sampled.model.radius) < 2e-4);
    CHECK((started.model.center - sampled.model.center).norm() < 1e-3);
    CHECK(std::abs(double(started.inliers.size()) - double(sampled.inliers.size())) <= 0.01 * double(sampled.inliers.size()));
    // A start away from every point: no inliers to begin with.
    Cylinder away = free.model;
    away.point += 1.0 * axis.unitOrthogonal();
    fit_cylinder_with_axis(make_point_span(pts), make_point_span(nrm), axis, away, p, RadiusLimits{}, 0.5, ws, started);
    CHECK(started.status == Status::degenerate);
    // A start that is not a cylinder.
    away.radius = std::numeric_limits<double>::quiet_NaN();
    fit_cylinder_with_axis(make_point_span(pts), make_point_span(nrm), axis, away, p, RadiusLimits{}, 0.5, ws, started);
    CHECK(started.status == Status::invalid_argument);
  }
}

TEST_CASE("cylinder MSAC score: the plain sum of min(r^2, t^2), bit for bit", "[fit][cylinder]") {
  // The scorer skips the exact residual for points clearly off the threshold's shell; it must
  // give the sum of the plain terms exactly (in order), points on the shell's
  // edges included.
  sim::Rng rng(23);
  std::vector<double> cols;
  for (int trial = 0; trial < 300; ++trial) {
    Cylinder c;
    c.point = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.5, 2));
    c.axis = Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized();
    c.radius = trial % 5 == 0 ? rng.uniform(0.001, 0.006) : rng.uniform(0.01, 0.3);  // also under t
    const double t = 0.006, t2 = t * t;
    const double cos_max = trial % 3 == 0 ? -1.0 : std::cos(0.5);
    const Eigen::Vector3d e1 = c.axis.unitOrthogonal(), e2 = c.axis.cross(e1);
    const std::size_t n = 397 + static_cast<std::size_t>(trial % 4);  // a tail of 0-3 after the lanes
    cols.assign(6 * n, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      const double phi = rng.uniform(0, 6.283);
      const Eigen::Vector3d radial = std::cos(phi) * e1 + std::sin(phi) * e2;
      // Distances from the axis: anywhere, or within a few ulps of radius -/+ t.
      double rho = rng.uniform(0.0, c.radius + 3 * t);
      if (k % 4 == 1) rho = c.radius + t * (1.0 + 1e-15 * rng.uniform(-4, 4));
      if (k % 4 == 2) rho = std::max(0.0, c.radius - t * (1.0 + 1e-15 * rng.uniform(-4, 4)));
      const Eigen::Vector3d p = c.point + rng.uniform(-0.2, 0.2) * c.axis + rho * radial;
      Eigen::Vector3d nr = (radial + rng.uniform(-1.5, 1.5) * e1.cross(radial)).normalized();
      for (int d = 0; d < 3; ++d) {
        cols[d * n + k] = p(d);
        cols[(3 + d) * n + k] = nr(d);
      }
    }
    // The plain terms, added in order.
    double ref = 0.0;
    Index ref_in = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d p(cols[k], cols[n + k], cols[2 * n + k]);
      const Eigen::Vector3d nr(cols[3 * n + k], cols[4 * n + k], cols[5 * n + k]);
      const double r = fit_detail::cylinder_ransac_residual(c, p, nr, cos_max);
      ref += r * r < t2 ? r * r : t2;
      ref_in += r * r < t2;
    }
    Index in = -1;
    const double got =
        fit_detail::cylinder_msac_score(c, cols.data(), n, cos_max, t2, std::numeric_limits<double>::infinity(), in);
    REQUIRE(got == ref);
    REQUIRE(in == ref_in);
    // With a bound under the sum, it stops at or above the bound.
    CHECK(fit_detail::cylinder_msac_score(c, cols.data(), n, cos_max, t2, 0.5 * ref, in) >= 0.5 * ref);
  }
}

TEST_CASE("cylinder LM normal equations: the row loop's sums, bit for bit", "[fit][cylinder][simd]") {
  // Where the CPU has AVX, cylinder_normal_equations takes its first rows from the four-point
  // kernel (src/simd/cylinder_kernels.cpp): this compares it with its specification, the row loop.
  if (simd::isa() == simd::Isa::scalar) WARN("no AVX: only the row loop itself is tested");
  sim::Rng rng(29);
  std::vector<double> cols;
  std::vector<Index> idx;
  for (int trial = 0; trial < 200; ++trial) {
    Cylinder c;
    c.point = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.5, 2));
    c.axis = Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized();
    c.radius = rng.uniform(0.01, 0.2);
    const bool fixed = trial % 2 == 1;
    // The basis of a nearby axis, as an LM step's trial model has.
    const Eigen::Vector3d near_axis = (c.axis + 0.01 * Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian())).normalized();
    const Eigen::Vector3d e1 = near_axis.unitOrthogonal(), e2 = near_axis.cross(e1);
    // 0-3 points after the lanes; a few clusters under four points.
    const std::size_t n = trial % 10 == 0 ? static_cast<std::size_t>(trial / 10 % 4) : 397 + static_cast<std::size_t>(trial % 4);
    cols.assign(3 * n, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      const double phi = rng.uniform(0, 6.283);
      const Eigen::Vector3d radial =
          std::cos(phi) * c.axis.unitOrthogonal() + std::sin(phi) * c.axis.cross(c.axis.unitOrthogonal());
      // Points on the axis in every third trial (rho = 0: the row's direction is zero).
      const double rho = trial % 3 == 0 && k % 37 == 5 ? 0.0 : c.radius + rng.gaussian() * 0.003;
      const Eigen::Vector3d p = c.point + rng.uniform(-0.2, 0.2) * c.axis + rho * radial;
      for (int d = 0; d < 3; ++d) cols[d * n + k] = p(d);
    }
    // The LM's row loop (levenberg_marquardt, all columns or Columns<0b10011>).
    Eigen::Matrix<double, 5, 5> ref_A = Eigen::Matrix<double, 5, 5>::Zero();
    Eigen::Matrix<double, 5, 1> ref_g = Eigen::Matrix<double, 5, 1>::Zero();
    double ref_ss = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      double J[5];
      const double r = fit_detail::cylinder_residual(c, e1, e2, Eigen::Vector3d(cols[k], cols[n + k], cols[2 * n + k]), J);
      for (int b = 0; b < 5; ++b) {
        if (fixed && (b == 2 || b == 3)) continue;
        for (int a = 0; a <= b; ++a)
          if (!fixed || (a != 2 && a != 3)) ref_A(a, b) += J[a] * J[b];
        ref_g(b) += J[b] * r;
      }
      ref_ss += r * r;
    }
    ref_A.triangularView<Eigen::StrictlyLower>() = ref_A.transpose();
    {
      Eigen::Matrix<double, 5, 5> A;
      Eigen::Matrix<double, 5, 1> g;
      const double ss = fit_detail::cylinder_normal_equations(c, e1, e2, cols.data(), n, fixed, A, g);
      INFO("trial " << trial << ", n " << n << ", fixed " << fixed);
      REQUIRE(ss == ref_ss);
      for (int a = 0; a < 5; ++a) {
        REQUIRE(g(a) == ref_g(a));
        for (int b = 0; b < 5; ++b) REQUIRE(A(a, b) == ref_A(a, b));
      }
    }
    // The same sums, so the same LM path: the bulk iteration against the row loop's from a start
    // off the cylinder (on the trials without points on the axis, which pull a fit off).
    if (n < 50 || trial % 3 == 0) continue;
    idx.resize(n);
    for (std::size_t k = 0; k < n; ++k) idx[k] = static_cast<Index>(k);
    Eigen::Vector3d b1, b2, basis_of = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    const auto basis = [&](const Eigen::Vector3d& axis) {
      if (axis == basis_of) return;
      basis_of = axis;
      b1 = axis.unitOrthogonal();
      b2 = axis.cross(b1);
    };
    const auto apply = [&](Cylinder& m, const Eigen::Matrix<double, 5, 1>& st) {
      basis(m.axis);
      m.point += st(0) * b1 + st(1) * b2;
      if (!fixed) m.axis = (m.axis + st(2) * b1 + st(3) * b2).normalized();
      m.radius += st(4);
    };
    Cylinder start = c;
    start.point += 0.004 * c.axis.unitOrthogonal();
    start.radius *= 1.1;
    if (!fixed) start.axis = near_axis;
    Cylinder by_rows = start, in_bulk = start;
    Eigen::Matrix<double, 5, 5> JtJ_rows, JtJ_bulk;
    const auto row = [&](const Cylinder& m, Index i, double* J) {
      basis(m.axis);
      const double r = fit_detail::cylinder_residual(
          m, b1, b2, Eigen::Vector3d(cols[std::size_t(i)], cols[n + std::size_t(i)], cols[2 * n + std::size_t(i)]), J);
      if (fixed) J[2] = J[3] = 0.0;
      return r;
    };
    const double ss_rows = fixed ? fit_internal::levenberg_marquardt<5>(by_rows, idx, row, apply, JtJ_rows,
                                                                        fit_internal::HoldNothing{},
                                                                        fit_internal::Columns<0b10011>{})
                                 : fit_internal::levenberg_marquardt<5>(by_rows, idx, row, apply, JtJ_rows);
    basis_of.setConstant(std::numeric_limits<double>::quiet_NaN());
    const auto bulk = [&](const Cylinder& m, Eigen::Matrix<double, 5, 5>& A, Eigen::Matrix<double, 5, 1>& g) {
      basis(m.axis);
      return fit_detail::cylinder_normal_equations(m, b1, b2, cols.data(), n, fixed, A, g);
    };
    const double ss_bulk = fit_internal::levenberg_marquardt_with<5>(in_bulk, bulk, apply, JtJ_bulk);
    INFO("trial " << trial << ", fixed " << fixed);
    REQUIRE(ss_bulk == ss_rows);
    REQUIRE(in_bulk.point == by_rows.point);
    REQUIRE(in_bulk.axis == by_rows.axis);
    REQUIRE(in_bulk.radius == by_rows.radius);
    REQUIRE(JtJ_bulk == JtJ_rows);
    CHECK(std::abs(in_bulk.radius - c.radius) < 0.002);  // and the fit found the cylinder
  }
}

TEST_CASE("sphere MSAC score: the generic loop's sum, bit for bit", "[fit][sphere]") {
  sim::Rng rng(37);
  std::vector<double> cols;
  for (int trial = 0; trial < 200; ++trial) {
    Sphere sp{Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.5, 2)), rng.uniform(0.01, 0.3)};
    const double t = 0.006, t2 = t * t;
    const std::size_t n = 397 + static_cast<std::size_t>(trial % 4);
    cols.assign(3 * n, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d dir = Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized();
      const double rho = k % 3 == 0 ? rng.uniform(0.0, 2.0 * sp.radius) : sp.radius + rng.gaussian() * 0.004;
      for (int d = 0; d < 3; ++d) cols[d * n + k] = sp.center(d) + rho * dir(d);
    }
    // RANSAC's generic loop: each point's term added in order.
    double ref = 0.0;
    Index ref_in = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const double r = fit_detail::sphere_residual(sp, Eigen::Vector3d(cols[k], cols[n + k], cols[2 * n + k]), nullptr);
      const double r2 = r * r;
      if (r2 < t2) {
        ref += r2;
        ++ref_in;
      } else {
        ref += t2;
      }
    }
    Index in = -1;
    INFO("trial " << trial);
    REQUIRE(fit_detail::sphere_msac_score(sp, cols.data(), n, t2, std::numeric_limits<double>::infinity(), in) == ref);
    REQUIRE(in == ref_in);
    CHECK(fit_detail::sphere_msac_score(sp, cols.data(), n, t2, 0.5 * ref, in) >= 0.5 * ref);
  }
}

TEST_CASE("sort_ascending: std::sort's sequence", "[fit]") {
  sim::Rng rng(31);
  std::vector<double> v, w;
  std::vector<std::uint64_t> buf;
  for (int trial = 0; trial < 62; ++trial) {
    const std::size_t n = trial < 5 ? std::size_t(trial) * 60 : 300 + std::size_t(trial) * 157;
    v.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      if (trial >= 60) {  // one sign, one exponent: the passes over the top bytes find one digit and move nothing
        v[k] = trial == 60 ? rng.uniform(0.125, 0.25) : -rng.uniform(0.125, 0.25);
        continue;
      }
      switch (k % 7) {
        case 0: v[k] = rng.uniform(-0.3, 0.3); break;                        // along an axis
        case 1: v[k] = std::ldexp(rng.uniform(-1, 1), int(rng.uniform(-1070, 1020))); break;  // any magnitude, subnormals too
        case 2: v[k] = k > 1 ? v[k - 2] : 1.0; break;                         // duplicates
        case 3: v[k] = trial % 2 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity(); break;
        default: v[k] = trial % 3 == 0 ? 0.125 : rng.uniform(-1e3, 1e3);     // one digit in many places
      }
    }
    w = v;
    std::sort(w.begin(), w.end());
    fit_detail::sort_ascending(v, buf);
    INFO("trial " << trial << ", n " << n);
    REQUIRE(v.size() == w.size());
    for (std::size_t k = 0; k < n; ++k) REQUIRE(std::memcmp(&v[k], &w[k], sizeof(double)) == 0);
  }
}

TEST_CASE("LM Jacobians agree with finite differences", "[fit]") {
  sim::Rng rng(4);
  for (int k = 0; k < 50; ++k) {
    const Sphere s{Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.1, rng.uniform(0.02, 0.2)};
    const Eigen::Vector3d p = s.center + Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.1;
    double J[4];
    fit_detail::sphere_residual(s, p, J);
    const double h = 1e-7;
    for (int a = 0; a < 4; ++a) {
      Sphere sp = s, sm = s;
      if (a < 3) {
        sp.center(a) += h;
        sm.center(a) -= h;
      } else {
        sp.radius += h;
        sm.radius -= h;
      }
      const double fd = (fit_detail::sphere_residual(sp, p, nullptr) - fit_detail::sphere_residual(sm, p, nullptr)) / (2 * h);
      CHECK(J[a] == Approx(fd).margin(1e-6));
    }
    Cylinder c;
    c.point = Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.1;
    c.axis = Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized();
    c.radius = rng.uniform(0.02, 0.1);
    const Eigen::Vector3d e1 = c.axis.unitOrthogonal(), e2 = c.axis.cross(e1);
    const Eigen::Vector3d q = c.point + Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.1;
    double Jc[5];
    fit_detail::cylinder_residual(c, e1, e2, q, Jc);
    for (int a = 0; a < 5; ++a) {
      Cylinder cp = c, cm = c;
      const auto move = [&](Cylinder& x, double t) {
        if (a == 0) x.point += t * e1;
        if (a == 1) x.point += t * e2;
        if (a == 2) x.axis = (x.axis + t * e1).normalized();
        if (a == 3) x.axis = (x.axis + t * e2).normalized();
        if (a == 4) x.radius += t;
      };
      move(cp, h);
      move(cm, -h);
      const double fd = (fit_detail::cylinder_residual(cp, e1, e2, q, nullptr) -
                         fit_detail::cylinder_residual(cm, e1, e2, q, nullptr)) / (2 * h);
      CHECK(Jc[a] == Approx(fd).margin(1e-6));
    }
  }
}

TEMPLATE_TEST_CASE("fit_cylinder_on_support: standing ones straightened, the others free", "[fit][cylinder]",
                   SURFGRASP_SCALARS) {
  sim::Rng rng(3);
  for (int trial = 0; trial < 8; ++trial) {
    const PlantedCylinder c = planted_cylinder(rng);
    const double r = c.r;
    const Eigen::Vector3d axis = c.pose.linear().col(2);
    const Eigen::Isometry3d& pose = c.pose;
    const Sample& s = c.s;
    const Matrix3X<TestType> pts = s.pts.cast<TestType>();
    const Matrix3X<TestType> nrm = s.nrm.cast<TestType>();
    RansacParams p;
    p.threshold = 0.005;
    p.seed = trial;
    INFO("trial " << trial << " r " << r);
    FitWorkspace ws;
    CylinderFit f;
    bool stands = true;
    // The support's normal 0.1 rad off the axis: standing within 0.2 rad, straightened onto it.
    const Eigen::Vector3d up = Eigen::AngleAxisd(0.1, axis.unitOrthogonal()) * axis;
    fit_cylinder_on_support(make_point_span(pts), make_point_span(nrm), up, 0.2, p, RadiusLimits{}, 0.5, ws, f, stands);
    REQUIRE(f.status == Status::ok);
    CHECK(stands);
    CHECK(f.model.axis == up);
    CHECK(f.iterations > 0);  // the free fit's hypotheses (the standing fit draws none)
    // Tilted by 0.1 rad, the cylinder's radius seen along `up` is no longer r, but its axis still
    // runs through the middle of the points.
    const Eigen::Vector3d off = f.model.center - pose.translation();
    CHECK((off - off.dot(up) * up).norm() < 0.01);
    // Within 0.05 rad only: not standing, the free fit (polished), as fit_cylinder gives it.
    fit_cylinder_on_support(make_point_span(pts), make_point_span(nrm), up, 0.05, p, RadiusLimits{}, 0.5, ws, f, stands);
    REQUIRE(f.status == Status::ok);
    CHECK_FALSE(stands);
    const CylinderFit free = fit_cylinder(make_point_span(pts), make_point_span(nrm), p);
    CHECK(f.model.axis == free.model.axis);
    CHECK(f.model.radius == free.model.radius);
    CHECK(f.inliers == free.inliers);
    CHECK(angle_deg(f.model.axis, axis) < 1.5);
    // A support normal that is not a unit vector.
    stands = true;
    fit_cylinder_on_support(make_point_span(pts), make_point_span(nrm), Eigen::Vector3d(0, 0, 2), 0.2, p, RadiusLimits{},
                            0.5, ws, f, stands);
    CHECK(f.status == Status::invalid_argument);
    CHECK_FALSE(stands);
  }
}

TEMPLATE_TEST_CASE("stand_on_support: a standing cylinder spans from the plane to its top", "[fit][cylinder]",
                   SURFGRASP_SCALARS) {
  // A can of radius 4 cm and height 15 cm on a tilted table, its lowest 1.5 cm hidden (cut with the
  // table), its side seen from one side, and two stray points far above it.
  const Eigen::Vector3d up = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  const Eigen::Vector3d foot(0.2, -0.1, 1.1);
  Plane table;
  table.normal = up;
  table.d = -up.dot(foot);
  const Eigen::Vector3d u = up.unitOrthogonal(), v = up.cross(u);
  const double r = 0.04, h = 0.15;
  std::vector<Eigen::Vector3d> side;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 40; ++j) {
      const double a = constants::pi<double> * (0.1 + 0.8 * i / 59.0);
      const double z = 0.015 + (h - 0.015) * j / 39.0;
      side.push_back(foot + r * (std::cos(a) * u + std::sin(a) * v) + z * up);
    }
  side.push_back(foot + 0.4 * up);
  side.push_back(foot + 0.5 * up);
  Matrix3X<TestType> pts(3, static_cast<Index>(side.size()));
  for (std::size_t k = 0; k < side.size(); ++k) pts.col(static_cast<Index>(k)) = side[k].cast<TestType>();
  // As the side fit would leave it: the axis right, its extent the visible side's.
  Cylinder cy;
  cy.axis = up;
  cy.radius = r;
  cy.point = foot + 0.3 * up;
  cy.center = foot + 0.5 * (0.015 + h) * up;
  cy.height = h - 0.015;
  std::vector<double> scratch;
  REQUIRE(stand_on_support(make_point_span(pts), table, scratch, cy) == Status::ok);
  CHECK(cy.height == Approx(h).margin(1e-4));  // the stray points are 0.08 % of them: not the top
  CHECK((cy.center - (foot + 0.5 * h * up)).norm() < 1e-4);
  CHECK(cy.point == cy.center);
  CHECK(cy.axis == up);
  CHECK(cy.radius == r);

  // An axis along the table does not stand; no finite point has no top. Either leaves it as it was.
  const Cylinder before = cy;
  Cylinder lying = cy;
  lying.axis = u;
  CHECK(stand_on_support(make_point_span(pts), table, scratch, lying) == Status::degenerate);
  CHECK(lying.height == before.height);
  const Matrix3X<TestType> nan = Matrix3X<TestType>::Constant(3, 10, std::numeric_limits<TestType>::quiet_NaN());
  CHECK(stand_on_support(make_point_span(nan), table, scratch, cy) == Status::empty_input);
  CHECK(cy.center == before.center);
  CHECK(cy.height == before.height);
}

TEST_CASE("LM holds a parameter at its bound while the step pushes it past", "[fit]") {
  // y = a + b x with b* = 2 unconstrained, b <= 1 enforced by the step (a clamp). The constrained
  // optimum is b = 1, a = mean(y - x).
  std::vector<Index> in;
  std::vector<double> xs, ys;
  sim::Rng rng(2);
  for (Index i = 0; i < 200; ++i) {
    in.push_back(i);
    xs.push_back(rng.uniform(0.0, 1.0));
    ys.push_back(0.5 + 2.0 * xs.back() + 0.01 * rng.gaussian());
  }
  double a_star = 0.0;
  for (std::size_t i = 0; i < xs.size(); ++i) a_star += (ys[i] - xs[i]) / double(xs.size());
  struct Line {
    double a = 0.0, b = 0.0;
  };
  int evaluations = 0;
  const auto f = [&](const Line& m, Index i, double* J) {
    if (i == 0) ++evaluations;
    const auto k = static_cast<std::size_t>(i);
    J[0] = 1.0;
    J[1] = xs[k];
    return m.a + m.b * xs[k] - ys[k];
  };
  const auto apply = [](Line& m, const Eigen::Vector2d& s) {
    m.a += s(0);
    m.b = std::min(1.0, m.b + s(1));
  };
  const auto hold = [](const Line& m, int k, double s) { return k == 1 && m.b >= 1.0 && s > 0.0; };
  Eigen::Matrix2d JtJ;
  Line held;
  fit_internal::levenberg_marquardt<2>(held, in, f, apply, JtJ, hold);
  const int held_evaluations = evaluations;
  CHECK(held.b == 1.0);
  CHECK(std::abs(held.a - a_star) < 1e-6);
  CHECK(held_evaluations <= 8);
  // Without the hold, every step moves a as though b had gone on to 2: LM creeps along the bound.
  evaluations = 0;
  Line crept;
  fit_internal::levenberg_marquardt<2>(crept, in, f, apply, JtJ);
  CHECK(evaluations > 2 * held_evaluations);
}

TEST_CASE("levenberg_marquardt: columns known to be zero or rows written sparse, the same fit bit for bit", "[fit]") {
  // y = a + c exp(x), with a third parameter b that the residual never moves (its column, the
  // last, is zeros): leaving that column out of the normal equations skips only exact zeros. (The
  // mask 0b011 is not its own mirror: a mask read the wrong way round would drop a's column.)
  sim::Rng rng(11);
  std::vector<Index> in;
  std::vector<double> xs, ys;
  for (Index i = 0; i < 500; ++i) {
    in.push_back(i);
    xs.push_back(rng.uniform(-1.0, 1.0));
    ys.push_back(0.3 + 1.7 * std::exp(xs.back()) + 0.02 * rng.gaussian());
  }
  struct Model {
    Eigen::Vector3d p = Eigen::Vector3d(0.0, 0.5, 5.0);  // a, c, b
  };
  const auto f = [&](const Model& m, Index i, double* J) {
    const auto k = static_cast<std::size_t>(i);
    J[0] = 1.0;
    J[1] = std::exp(xs[k]);
    J[2] = 0.0;
    return m.p(0) + m.p(1) * J[1] - ys[k];
  };
  const auto apply = [](Model& m, const Eigen::Vector3d& s) { m.p += s; };
  Model dense, masked;
  Eigen::Matrix3d JtJ_dense, JtJ_masked;
  const double ss_dense = fit_internal::levenberg_marquardt<3>(dense, in, f, apply, JtJ_dense);
  const double ss_masked = fit_internal::levenberg_marquardt<3>(masked, in, f, apply, JtJ_masked,
                                                                fit_internal::HoldNothing{}, fit_internal::Columns<0b011>{});
  CHECK(std::abs(dense.p(0) - 0.3) < 0.02);  // the fit itself is right
  CHECK(std::abs(dense.p(1) - 1.7) < 0.02);
  CHECK(dense.p(2) == 5.0);
  CHECK(ss_masked == ss_dense);
  for (int j = 0; j < 3; ++j) CHECK(masked.p(j) == dense.p(j));
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) CHECK(JtJ_masked(a, b) == JtJ_dense(a, b));
  CHECK(JtJ_dense(2, 2) == 0.0);
  // The same rows written sparse: the nonzero entries and their columns only.
  const auto sparse = [&](const Model& m, Index i, double* J, int* cols, int& count) {
    double row[3];
    const double r = f(m, i, row);
    count = 0;
    for (int c = 0; c < 3; ++c)
      if (row[c] != 0.0) {
        J[count] = row[c];
        cols[count++] = c;
      }
    return r;
  };
  Model rows;
  Eigen::Matrix3d JtJ_rows;
  const double ss_rows = fit_internal::levenberg_marquardt<3>(rows, in, sparse, apply, JtJ_rows,
                                                              fit_internal::HoldNothing{}, fit_internal::SparseRows{});
  CHECK(ss_rows == ss_dense);
  for (int j = 0; j < 3; ++j) CHECK(rows.p(j) == dense.p(j));
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) CHECK(JtJ_rows(a, b) == JtJ_dense(a, b));
}

TEMPLATE_TEST_CASE("radius limits hold through the refinement", "[fit]", SURFGRASP_SCALARS) {
  using S = TestType;
  sim::Rng rng(5);
  const Eigen::Isometry3d pose = random_pose(rng);
  const Sample s = partial(sim::Shape::sphere(0.05, pose), 1500, 0.001, 0.0, rng);
  RansacParams p;
  p.threshold = 0.01;
  const Matrix3X<S> s_pts = s.pts.cast<S>();
  const SphereFit in = fit_sphere(make_point_span(s_pts), p, RadiusLimits{0.04, 0.06});
  REQUIRE(in.status == Status::ok);
  CHECK(std::abs(in.model.radius - 0.05) < 0.002);
  const SphereFit capped = fit_sphere(make_point_span(s_pts), p, RadiusLimits{0.01, 0.03});
  if (capped.status == Status::ok) {
    CHECK(capped.model.radius >= 0.01);
    CHECK(capped.model.radius <= 0.03);
  }
  const Sample c = partial(sim::Shape::cylinder(0.04, 0.2, false, pose), 1500, 0.001, 0.0, rng);
  const Matrix3X<S> c_pts = c.pts.cast<S>(), c_nrm = c.nrm.cast<S>();
  const CylinderFit cc = fit_cylinder(make_point_span(c_pts), make_point_span(c_nrm), p, RadiusLimits{0.01, 0.02});
  if (cc.status == Status::ok) {
    CHECK(cc.model.radius >= 0.01);
    CHECK(cc.model.radius <= 0.02);
  }
}

TEMPLATE_TEST_CASE("degenerate samples and bad input", "[fit]", SURFGRASP_SCALARS) {
  using S = TestType;
  // Collinear points: no plane, no sphere, no cylinder.
  Matrix3X<S> line(3, 50), nrm(3, 50);
  for (Index i = 0; i < 50; ++i) {
    line.col(i) = Vector3<S>(S(0.01) * S(i), S(0), S(1));
    nrm.col(i) = Vector3<S>::UnitZ();
  }
  CHECK(fit_plane(make_point_span(line)).status == Status::degenerate);
  CHECK(fit_sphere(make_point_span(line)).status == Status::degenerate);
  // A plane's normals are all parallel: no cylinder axis.
  sim::Rng rng(6);
  const auto plane_d = sim::sample_surface(sim::Shape::plane(0.3, 0.3), 200, 0.0, rng);
  struct {
    Matrix3X<S> points, normals;
  } const plane{plane_d.points.cast<S>(), plane_d.normals.cast<S>()};
  CHECK(fit_cylinder(make_point_span(plane.points), make_point_span(plane.normals)).status == Status::degenerate);
  // Coplanar points have no circumsphere within the default limits... or any: degenerate.
  CHECK(fit_sphere(make_point_span(plane.points)).status == Status::degenerate);

  Matrix3X<S> two = line.leftCols(2);
  CHECK(fit_plane(make_point_span(two)).status == Status::too_few_points);
  Matrix3X<S> nan = Matrix3X<S>::Constant(3, 10, std::numeric_limits<S>::quiet_NaN());
  CHECK(fit_sphere(make_point_span(nan)).status == Status::too_few_points);
  RansacParams bad;
  bad.threshold = 0;
  CHECK(fit_plane(make_point_span(plane.points), bad).status == Status::invalid_argument);
  bad = {};
  bad.confidence = 1.0;
  CHECK(fit_sphere(make_point_span(plane.points), bad).status == Status::invalid_argument);
  CHECK(fit_sphere(make_point_span(plane.points), {}, RadiusLimits{0.0, 1.0}).status == Status::invalid_argument);
  CHECK(fit_sphere(make_point_span(plane.points), {}, RadiusLimits{0.2, 0.1}).status == Status::invalid_argument);
  Matrix3X<S> fewer = plane.normals.leftCols(10);
  CHECK(fit_cylinder(make_point_span(plane.points), make_point_span(fewer)).status == Status::invalid_argument);
  CHECK(fit_cylinder(make_point_span(plane.points), make_point_span(plane.normals), {}, {}, 2.0).status ==
        Status::invalid_argument);
}
