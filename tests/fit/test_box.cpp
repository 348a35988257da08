// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Oriented boxes on a support plane from one view: planted boxes at random yaws, sizes and
// camera positions recovered (centre, extents, yaw, height) with noise and outliers; the LM
// residual's Jacobian against finite differences; hidden faces reported as unseen; float and
// double; bad input.

#include <algorithm>
#include <cmath>
#include <vector>

#include "support/catch.hpp"
#include "surfgrasp/fit/box.hpp"
#include "surfgrasp/sim/shapes.hpp"
#include "surfgrasp/sim/random.hpp"

#include "../../src/fit/fit_detail.hpp"  // the fit's residuals and cells, internal
#include "../../src/geometry/convex_hull.hpp"

using namespace surfgrasp;

namespace {


struct View {
  Eigen::Matrix3Xd pts, nrm;
};

// The faces of `box` (world z up, standing on z = 0) that a camera at `eye` sees, in the camera's
// frame `T_cam_world`, with noise along the normal and a fraction of outliers around the box.
View see_box(const sim::Shape& box, const Eigen::Vector3d& eye, const Eigen::Isometry3d& T_cam_world, Index n,
             double noise, double outliers, sim::Rng& rng) {
  const auto s = sim::sample_surface(box, 6 * n, noise, rng);
  std::vector<Index> keep;
  for (Index i = 0; i < s.points.cols() && static_cast<Index>(keep.size()) < n; ++i) {
    const Eigen::Vector3d p = s.points.col(i), nn = s.normals.col(i);
    if (nn.z() < -0.5) continue;                        // the bottom is on the table
    if (nn.dot((eye - p).normalized()) > 0.05) keep.push_back(i);  // a convex box hides nothing else
  }
  const auto n_out = static_cast<Index>(outliers * double(keep.size()));
  View v;
  v.pts.resize(3, static_cast<Index>(keep.size()) + n_out);
  v.nrm.resize(3, v.pts.cols());
  for (std::size_t k = 0; k < keep.size(); ++k) {
    v.pts.col(static_cast<Index>(k)) = T_cam_world * Eigen::Vector3d(s.points.col(keep[k]));
    Eigen::Vector3d nn = s.normals.col(keep[k]) + 0.03 * Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian());
    v.nrm.col(static_cast<Index>(k)) = T_cam_world.linear() * nn.normalized();
  }
  const Eigen::Vector3d c = box.T_world_shape.translation();
  for (Index k = static_cast<Index>(keep.size()); k < v.pts.cols(); ++k) {
    const Eigen::Vector3d p = c + Eigen::Vector3d(rng.uniform(-0.15, 0.15), rng.uniform(-0.15, 0.15), rng.uniform(0.0, 0.15));
    v.pts.col(k) = T_cam_world * p;
    v.nrm.col(k) = Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian()).normalized();
  }
  return v;
}

Eigen::Isometry3d camera_looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();  // right
  const Eigen::Vector3d y = z.cross(x);                                       // down
  Eigen::Matrix3d R;
  R << x, y, z;  // columns: camera axes in the world
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  T_world_cam.linear() = R;
  T_world_cam.translation() = eye;
  return T_world_cam.inverse();
}

// Yaw difference between two horizontal axes, modulo 180 deg (a box's axis has no sign).
double yaw_error_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180.0 / constants::pi<double>;
}

}  // namespace

TEMPLATE_TEST_CASE("fit_box recovers planted boxes from one view", "[fit][box]", SURFGRASP_SCALARS) {
  sim::Rng rng(7);
  for (int trial = 0; trial < 12; ++trial) {
    const double sx = rng.uniform(0.06, 0.25), sy = rng.uniform(0.04, 0.12), sz = rng.uniform(0.05, 0.3);
    const double yaw = rng.uniform(0.0, constants::pi<double>);
    const Eigen::Vector3d c(rng.uniform(-0.2, 0.2), rng.uniform(-0.1, 0.1), 0.5 * sz);
    Eigen::Isometry3d pose = Eigen::Translation3d(c) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
    const sim::Shape box = sim::Shape::box(sx, sy, sz, pose);
    const double az = rng.uniform(0.0, 2 * constants::pi<double>), el = rng.uniform(0.5, 0.9), dist = rng.uniform(0.8, 1.4);
    const Eigen::Vector3d eye = dist * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    const Eigen::Isometry3d T_cam_world = camera_looking_at(eye, c);
    const View v = see_box(box, eye, T_cam_world, 4000, 0.001, 0.05, rng);
    const Matrix3X<TestType> pts = v.pts.cast<TestType>(), nrm = v.nrm.cast<TestType>();
    Plane table;  // z = 0 in the camera's frame
    table.normal = T_cam_world.linear() * Eigen::Vector3d::UnitZ();
    table.d = -table.normal.dot(T_cam_world.translation());

    for (const bool with_normals : {true, false}) {
      CAPTURE(trial, with_normals, sx, sy, sz, yaw, az, el);
      const Matrix3X<TestType> none(3, 0);
      const BoxFit f = fit_box(make_point_span(pts), make_point_span(with_normals ? nrm : none), table);
      REQUIRE(f.status == Status::ok);
      const Eigen::Vector3d center_world = T_cam_world.inverse() * f.model.center;
      CHECK((center_world - c).norm() < 0.005);
      // Without normals the yaw comes from the hull and stray points near the unseen sides weigh
      // more: 1 cm there, 6 mm with normals.
      const double side_tol = with_normals ? 0.006 : 0.01;
      CHECK(std::abs(f.model.extents(0) - std::max(sx, sy)) < side_tol);
      CHECK(std::abs(f.model.extents(1) - std::min(sx, sy)) < side_tol);
      CHECK(std::abs(f.model.extents(2) - sz) < 0.003);
      const Eigen::Vector3d long_axis_world = T_cam_world.linear().transpose() * f.model.axes.col(0);
      const Eigen::Vector3d true_long = pose.linear().col(sx >= sy ? 0 : 1);
      CHECK(yaw_error_deg(long_axis_world, true_long) < (std::abs(sx - sy) > 0.01 ? 1.5 : 45.0));
      // Right-handed axes, axis 2 the table normal, extents ordered.
      CHECK(std::abs(f.model.axes.determinant() - 1.0) < 1e-9);
      CHECK((f.model.axes.col(2) - table.normal).norm() < 1e-9);
      CHECK(f.model.extents(0) >= f.model.extents(1));
      CHECK(f.rms < 0.002);
      CHECK((f.faces_seen & box_face_top) != 0);
      // A single view of a box shows at most two of its four sides: the far ones are unseen.
      int sides = 0;
      for (int b = 0; b < 4; ++b) sides += (f.faces_seen >> b) & 1;
      CHECK(sides <= 2);
      CHECK(sides >= 1);
      for (int b = 0; b < 4; ++b) {
        const bool seen = (f.faces_seen >> b) & 1;
        CHECK(std::isnan(f.covariance(b + 1, b + 1)) == !seen);
      }
      CHECK(f.covariance(5, 5) > 0.0);
      CHECK(std::sqrt(f.covariance(5, 5)) < 0.001);
    }
  }
}

TEST_CASE("fit_box without a support: the far side through the lowest point", "[fit][box]") {
  sim::Rng rng(3);
  const sim::Shape box = sim::Shape::box(0.2, 0.1, 0.15, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.075)));
  const Eigen::Vector3d eye(0.3, -0.5, 0.9);
  const Eigen::Isometry3d T = camera_looking_at(eye, Eigen::Vector3d(0, 0, 0.075));
  const View v = see_box(box, eye, T, 4000, 0.0005, 0.0, rng);
  const Eigen::Matrix3Xf pts = v.pts.cast<float>(), nrm = v.nrm.cast<float>();
  const BoxFit f = fit_box(make_point_span(pts), make_point_span(nrm));
  REQUIRE(f.status == Status::ok);
  // The largest face seen (here the front, 20 x 15 cm) stands in for the table: axis 2 is its
  // normal, and the box is found whole all the same.
  CHECK((T.inverse() * f.model.center - Eigen::Vector3d(0, 0, 0.075)).norm() < 0.005);
  Eigen::Vector3d e = f.model.extents;
  std::sort(e.data(), e.data() + 3);
  CHECK(std::abs(e(0) - 0.1) < 0.005);
  CHECK(std::abs(e(1) - 0.15) < 0.005);
  CHECK(std::abs(e(2) - 0.2) < 0.005);
  CHECK(std::abs(f.model.axes.determinant() - 1.0) < 1e-9);
}

TEST_CASE("box residual Jacobian agrees with finite differences", "[fit][box]") {
  sim::Rng rng(11);
  for (int trial = 0; trial < 200; ++trial) {
    double p[6] = {rng.uniform(-3, 3), rng.uniform(0.02, 0.2), rng.uniform(0.02, 0.2), rng.uniform(0.02, 0.2),
                   rng.uniform(0.02, 0.2), rng.uniform(0.02, 0.3)};
    const double u = rng.uniform(-0.3, 0.3), v = rng.uniform(-0.3, 0.3), z = rng.uniform(0.0, 0.35);
    double J[6];
    int face = -1;
    const double r = fit_detail::box_residual(p, u, v, z, J, &face);
    REQUIRE(face >= 0);
    REQUIRE(face <= 4);
    for (int j = 0; j < 6; ++j) {
      const double h = 1e-7;
      double q[6];
      std::copy(p, p + 6, q);
      q[j] += h;
      int face2 = -1;
      const double r2 = fit_detail::box_residual(q, u, v, z, nullptr, &face2);
      if (face2 != face) continue;  // across a face change the residual has a kink
      CHECK(std::abs((r2 - r) / h - J[j]) < 1e-5);
    }
  }
}

// The robust extreme against its definition over the fully sorted values: the partial sort must
// read the same values. Clean extents (the dense value found among the last few), sparse tails of
// stray points longer than the part sorted first (the full sort's path), ties, small inputs, both
// ends.
TEST_CASE("box robust extreme: the partial sort reads the full sort's values", "[fit][box]") {
  const auto reference = [](std::vector<double> v, bool upper, std::size_t support, double gap, double trim) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    double e = v[n / 2];
    if (n <= support) {
      e = upper ? v.back() : v.front();
    } else if (upper) {
      for (std::size_t i = n - 1; i >= support; --i)
        if (v[i] - v[i - support] < gap) {
          e = v[i];
          break;
        }
    } else {
      for (std::size_t i = 0; i + support < n; ++i)
        if (v[i + support] - v[i] < gap) {
          e = v[i];
          break;
        }
    }
    const double q = upper ? 1.0 - trim : trim;
    const double t = v[static_cast<std::size_t>(q * double(n - 1) + 0.5)];
    return upper ? std::min(e, t) : std::max(e, t);
  };
  sim::Rng rng(5);
  int checked = 0, stray_tails = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t n = trial % 10 == 0 ? static_cast<std::size_t>(1 + trial % 37)
                                          : static_cast<std::size_t>(rng.uniform(200, 20000));
    std::vector<double> v(n);
    for (double& x : v) x = rng.uniform(-0.1, 0.1);
    if (trial % 3 == 1)  // a sparse sprinkle beyond both ends, more values than the part sorted first
      for (std::size_t k = 0; k < std::min<std::size_t>(n / 3, 300); ++k)
        v[k] = (k % 2 == 0 ? 1.0 : -1.0) * (0.2 + 0.01 * double(k));
    if (trial % 5 == 2)  // ties
      for (double& x : v) x = std::round(x * 200.0) / 200.0;
    for (std::size_t k = n; k > 1; --k) std::swap(v[k - 1], v[rng.next() % k]);  // shuffled
    for (const bool upper : {true, false}) {
      const double gap = trial % 7 == 3 ? 1e-9 : 0.002;  // 1e-9: no dense value, the middle one
      std::vector<double> w = v;
      const double got = fit_detail::robust_extreme(w, upper, 4, gap, 0.0015);
      const double want = reference(v, upper, 4, gap, 0.0015);
      if (got != want) {
        FAIL_CHECK("trial " << trial << " n " << n << (upper ? " upper: " : " lower: ") << got << " != " << want);
      }
      ++checked;
      if (trial % 3 == 1 && n > 1000) ++stray_tails;
    }
  }
  CHECK(checked == 800);
  CHECK(stray_tails > 100);
  std::vector<double> empty;
  CHECK(std::isnan(fit_detail::robust_extreme(empty, true, 4, 0.002, 0.0015)));
}

TEST_CASE("box dense cells: the grid's counts are the sorted keys'", "[fit][box]") {
  // Faces of points 1-3 mm apart with strays around them, at any offset (negative cells too): the
  // counting grid and the sorted keys give every point the same count and mark.
  sim::Rng rng(31);
  BoxWorkspace a, b;
  for (int trial = 0; trial < 40; ++trial) {
    const std::size_t m = 50 + static_cast<std::size_t>(rng.uniform(0.0, 5000.0));
    const Eigen::Vector3d o(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-1, 1));
    a.u.clear(), a.v.clear(), a.z.clear();
    const bool solid = trial % 2 == 1;  // every cube of a block occupied, its faces' too
    for (std::size_t k = 0; k < m && solid; ++k) {
      a.u.push_back(o.x() + rng.uniform(0.0, 0.05));
      a.v.push_back(o.y() + rng.uniform(0.0, 0.06));
      a.z.push_back(o.z() + rng.uniform(0.0, 0.07));
    }
    for (std::size_t k = 0; k < m && !solid; ++k) {
      const bool stray = k % 17 == 0;
      const double s = stray ? 0.15 : 0.12;
      const double h = stray ? rng.uniform(0.0, 0.15) : (k % 3 == 0 ? 0.1 : rng.uniform(0.0, 0.1));
      a.u.push_back(o.x() + rng.uniform(-s, s));
      a.v.push_back(o.y() + (k % 3 == 1 ? 0.05 : rng.uniform(-s, s)));
      a.z.push_back(o.z() + h);
    }
    b.u = a.u, b.v = a.v, b.z = a.z;
    a.cell_grid.clear();
    fit_detail::dense_points(a, 0.01);
    REQUIRE(!a.cell_grid.empty());  // the counting grid ran (a box of at most 31 x 31 x 16 cubes)
    fit_detail::dense_points(b, 0.01, true);
    REQUIRE(a.cell_count == b.cell_count);
    REQUIRE(a.dense == b.dense);
    std::size_t marked = 0;
    for (const auto d : a.dense) marked += d;
    CHECK(marked > 0);
    if (!solid) CHECK(marked < m);  // some strays stand alone
  }
}

TEMPLATE_TEST_CASE("fit_box rejects bad input with a status", "[fit][box]", SURFGRASP_SCALARS) {
  using S = TestType;
  Plane table;
  Matrix3X<S> few = Matrix3X<S>::Random(3, 5);
  const Matrix3X<S> none(3, 0);
  CHECK(fit_box(make_point_span(few), make_point_span(none), table).status == Status::too_few_points);
  Matrix3X<S> nan = Matrix3X<S>::Constant(3, 50, std::numeric_limits<S>::quiet_NaN());
  CHECK(fit_box(make_point_span(nan), make_point_span(none), table).status == Status::too_few_points);
  Matrix3X<S> pts = Matrix3X<S>::Random(3, 50);
  const Matrix3X<S> wrong(3, 7);
  CHECK(fit_box(make_point_span(pts), make_point_span(wrong), table).status == Status::invalid_argument);
  Plane bad;
  bad.normal = Eigen::Vector3d(0, 0, 2);
  CHECK(fit_box(make_point_span(pts), make_point_span(none), bad).status == Status::invalid_argument);
  BoxFitParams p;
  p.threshold = -1;
  CHECK(fit_box(make_point_span(pts), make_point_span(none), table, p).status == Status::invalid_argument);
  // All points on one vertical line: no footprint.
  Matrix3X<S> line(3, 50);
  for (Index i = 0; i < 50; ++i) line.col(i) = Vector3<S>(S(0.1), S(0.2), S(0.002) * S(i));
  CHECK(fit_box(make_point_span(line), make_point_span(none), table).status == Status::degenerate);
}

TEST_CASE("convex hull: the octagon's interior dropped first, the same hull vertex for vertex", "[fit][box]") {
  sim::Rng rng(21);
  // A filled disc, a filled rectangle, a thin sliver, points on an integer grid (collinear runs and
  // exact duplicates), a ring (every point near the hull) and a footprint at 1 m from the origin.
  for (int shape = 0; shape < 6; ++shape)
    for (const std::size_t n : {std::size_t(64), std::size_t(500), std::size_t(5000)}) {
      std::vector<Eigen::Vector2d> p;
      for (std::size_t i = 0; i < n; ++i) {
        const double a = rng.uniform(0.0, 6.283185307179586), r = std::sqrt(rng.uniform(0.0, 1.0));
        switch (shape) {
          case 0: p.emplace_back(0.1 * r * std::cos(a), 0.1 * r * std::sin(a)); break;
          case 1: p.emplace_back(rng.uniform(-0.2, 0.2), rng.uniform(-0.05, 0.05)); break;
          case 2: p.emplace_back(rng.uniform(0.0, 1.0), 1e-3 * rng.uniform(-1.0, 1.0)); break;
          case 3: p.emplace_back(std::floor(rng.uniform(0.0, 12.0)), std::floor(rng.uniform(0.0, 7.0))); break;
          case 4: p.emplace_back(std::cos(a) * (1.0 - 1e-4 * r), std::sin(a) * (1.0 - 1e-4 * r)); break;
          default: p.emplace_back(1.0 + rng.uniform(-0.06, 0.06), -0.7 + rng.uniform(-0.04, 0.04)); break;
        }
      }
      std::vector<Eigen::Vector2d> all = p, fast = p, h_all, h_fast;
      geometry_internal::monotone_chain(all, h_all);
      geometry_internal::convex_hull(fast, h_fast);
      INFO("shape " << shape << ", " << n << " points: " << fast.size() << " left after the octagon");
      REQUIRE(h_fast.size() == h_all.size());
      for (std::size_t k = 0; k < h_all.size(); ++k) CHECK((h_fast[k] - h_all[k]).norm() == 0.0);
      if (shape == 0 && n == 5000) CHECK(fast.size() < n / 4);  // the filter does drop most of a disc
      // Every point on or inside the hull.
      double worst = 0.0;
      for (const Eigen::Vector2d& q : p)
        for (std::size_t k = 0; k < h_all.size(); ++k) {
          const Eigen::Vector2d a = h_all[k], b = h_all[(k + 1) % h_all.size()];
          worst = std::min(worst, (b.x() - a.x()) * (q.y() - a.y()) - (b.y() - a.y()) * (q.x() - a.x()));
        }
      CHECK(worst > -1e-12);
    }
}

TEST_CASE("box residual: the sparse row is the dense row's two entries", "[fit][box]") {
  sim::Rng rng(4);
  for (int t = 0; t < 2000; ++t) {
    const double p[6] = {rng.uniform(-3.2, 3.2), rng.uniform(0.01, 0.2), rng.uniform(0.01, 0.2),
                         rng.uniform(0.01, 0.2), rng.uniform(0.01, 0.2), rng.uniform(0.02, 0.3)};
    const double u = rng.uniform(-0.3, 0.3), v = rng.uniform(-0.3, 0.3), z = rng.uniform(-0.05, 0.35);
    double J[6];
    int face = -1, face_row = -1;
    const double r = fit_detail::box_residual(p, u, v, z, J, &face);
    double dyaw = 0.0;
    const double r_row = fit_detail::box_residual_row(p, std::cos(p[0]), std::sin(p[0]), u, v, z, dyaw, face_row);
    REQUIRE(r_row == r);
    REQUIRE(face_row == face);
    REQUIRE(dyaw == J[0]);
    for (int j = 1; j < 6; ++j) REQUIRE(J[j] == (j == face + 1 ? -1.0 : 0.0));
  }
}
