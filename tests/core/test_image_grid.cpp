// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "support/catch.hpp"
#include "../../src/simd/cpu.hpp"
#include "../../src/simd/grid_kernels.hpp"

#include "support/shared_data.hpp"
#include "support/surfaces.hpp"
#include "surfgrasp/core/image_grid.hpp"
#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/features/principal_curvature.hpp"
#include "surfgrasp/features/rsd.hpp"
#include "surfgrasp/sim/scenes.hpp"

using namespace surfgrasp;

namespace {

// An organized frame, and the pixels of a subset of it (the objects', as a clusterer would give).
template <class Scalar>
struct GridFrame {
  Matrix3X<Scalar> points;
  Index width = 0, height = 0;
  std::vector<Index> pixels;
};

template <class Scalar>
GridFrame<Scalar> sim_objects(std::uint64_t seed, const sim::PinholeCamera& camera = {}) {
  sim::TableSceneParams prm;
  prm.camera = camera;
  sim::TableScene s;
  REQUIRE(sim::make_table_scene(seed, prm, s) == Status::ok);
  GridFrame<Scalar> f;
  f.points = s.frame.points.cast<Scalar>();
  f.width = s.frame.width;
  f.height = s.frame.height;
  const Index first_object = static_cast<Index>(s.shapes.size() - s.objects.size());
  for (Index i = 0; i < f.width * f.height; ++i)
    if (s.frame.shape_id[static_cast<std::size_t>(i)] >= first_object) f.pixels.push_back(i);
  REQUIRE(f.pixels.size() > 1000);
  return f;
}

template <class Scalar>
Matrix3X<Scalar> subset(const GridFrame<Scalar>& f) {
  Matrix3X<Scalar> m(3, static_cast<Index>(f.pixels.size()));
  for (std::size_t k = 0; k < f.pixels.size(); ++k) m.col(static_cast<Index>(k)) = f.points.col(f.pixels[k]);
  return m;
}

// Every query's grid list is the tree's, entry for entry (sorted), with and without a cap.
template <class Scalar>
void check_same_lists(const GridFrame<Scalar>& f, Scalar radius, Index stride) {
  const GridProjection g = fit_grid_projection(make_point_span(f.points), f.width, f.height);
  REQUIRE(g.status == Status::ok);
  const Matrix3X<Scalar> pts = subset(f);
  NeighborIndex<Scalar> tree;
  REQUIRE(tree.build(make_point_span(pts)) == Status::ok);
  ImageGrid<Scalar> grid;
  REQUIRE(grid.build(make_point_span(f.points), f.width, f.height, Span<const Index>(f.pixels), g) == Status::ok);
  REQUIRE(grid.size() == tree.size());
  std::vector<Neighbor<Scalar>> a(4096), b(4096);
  Index checked = 0, neighbours = 0;
  for (Index i = 0; i < pts.cols(); i += stride) {
    for (const Index cap : {Index(4096), Index(7)}) {
      const Index na = tree.radius(pts.col(i), radius, cap, a.data(), true);
      const Index nb = grid.radius(pts.col(i), radius, cap, b.data(), true);
      REQUIRE(na == nb);
      Index first_difference = -1;  // one assertion per list: the suite runs under qemu and ASan too
      for (Index k = 0; k < na && first_difference < 0; ++k) {
        const auto &x = a[static_cast<std::size_t>(k)], &y = b[static_cast<std::size_t>(k)];
        if (x.index != y.index || x.sq_dist != y.sq_dist) first_difference = k;
      }
      INFO("query " << i << ", cap " << cap << ", " << na << " neighbours");
      REQUIRE(first_difference == -1);
      if (cap == 4096) neighbours += na;
    }
    ++checked;
  }
  CHECK(checked > 100);
  CHECK(neighbours > 20 * checked);  // real neighbourhoods, not a handful of points
}

}  // namespace

TEST_CASE("grid projection: a rendered frame gives back its camera", "[image_grid]") {
  sim::PinholeCamera cam;
  cam.width = 320;
  cam.height = 240;
  cam.fx = 300.0;
  cam.fy = 290.0;
  cam.cx = 161.0;
  cam.cy = 118.5;
  for (const auto& c : {sim::PinholeCamera{}, cam}) {
    const GridFrame<double> f = sim_objects<double>(3, c);
    const GridProjection g = fit_grid_projection(make_point_span(f.points), f.width, f.height);
    REQUIRE(g.status == Status::ok);
    CHECK(g.fx == Approx(c.fx).epsilon(1e-6));
    CHECK(g.fy == Approx(c.fy).epsilon(1e-6));
    CHECK(g.cx == Approx(c.cx).margin(1e-4));
    CHECK(g.cy == Approx(c.cy).margin(1e-4));
    CHECK(g.slack < 1e-3);
    CHECK(g.points > f.width * f.height / 2);
  }
}

// Over a subset of the pixels: the subset's slack and finite points only, the whole frame's when the
// subset is every pixel; bad pixels and points refused.
TEST_CASE("grid projection: re-measured on a subset of the pixels", "[image_grid]") {
  GridFrame<double> f = sim_objects<double>(3);
  const auto fs = make_point_span(f.points);
  const GridProjection own = fit_grid_projection(fs, f.width, f.height);
  REQUIRE(own.status == Status::ok);
  // A background point (not an object's) moved 3 px off its pixel: the frame's slack, not the objects'.
  std::vector<bool> object(static_cast<std::size_t>(f.width * f.height), false);
  for (const Index px : f.pixels) object[static_cast<std::size_t>(px)] = true;
  Index moved = -1;
  for (Index i = 0; i < f.points.cols() && moved < 0; ++i)
    if (!object[static_cast<std::size_t>(i)] && f.points.col(i).allFinite()) moved = i;
  REQUIRE(moved >= 0);
  f.points(0, moved) += 3.0 * f.points(2, moved) / own.fx;
  const GridProjection frame = measure_grid_projection(fs, f.width, f.height, own);
  REQUIRE(frame.status == Status::ok);
  CHECK(frame.slack > 2.9);
  std::vector<Index> all(static_cast<std::size_t>(f.width * f.height));
  for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<Index>(k);
  const GridProjection every = measure_grid_projection(fs, f.width, f.height, own, Span<const Index>(all));
  CHECK(every.status == Status::ok);
  CHECK(every.slack == frame.slack);
  CHECK(every.points == frame.points);
  const GridProjection objects = measure_grid_projection(fs, f.width, f.height, own, Span<const Index>(f.pixels));
  REQUIRE(objects.status == Status::ok);
  CHECK(objects.slack < 1e-3);
  Index finite = 0;
  for (const Index px : f.pixels) finite += f.points.col(px).allFinite() ? 1 : 0;
  CHECK(objects.points == finite);
  CHECK(objects.fx == own.fx);
  // Bad input: a pixel out of the frame, a point behind the camera, no finite point.
  std::vector<Index> outside{f.pixels[0], f.width * f.height};
  CHECK(measure_grid_projection(fs, f.width, f.height, own, Span<const Index>(outside)).status == Status::invalid_argument);
  std::vector<Index> negative{-1};
  CHECK(measure_grid_projection(fs, f.width, f.height, own, Span<const Index>(negative)).status == Status::invalid_argument);
  CHECK(measure_grid_projection(fs, f.width, f.height, GridProjection{}, Span<const Index>(f.pixels)).status ==
        Status::invalid_argument);
  f.points(2, f.pixels[5]) = -std::abs(f.points(2, f.pixels[5]));
  CHECK(measure_grid_projection(fs, f.width, f.height, own, Span<const Index>(f.pixels)).status == Status::degenerate);
  CHECK(measure_grid_projection(fs, f.width, f.height, own, Span<const Index>()).status == Status::empty_input);
}

TEST_CASE("grid projection: an earlier fit re-measured on a frame", "[image_grid]") {
  sim::PinholeCamera other;
  other.fx = other.fy = 600.0;
  other.cx = 330.0;
  const GridFrame<double> f = sim_objects<double>(3), g = sim_objects<double>(3, other);
  const auto fs = make_point_span(f.points), gs = make_point_span(g.points);
  const GridProjection own = fit_grid_projection(fs, f.width, f.height);
  REQUIRE(own.status == Status::ok);
  // On its own frame: the fit's slack and points.
  const GridProjection again = measure_grid_projection(fs, f.width, f.height, own);
  REQUIRE(again.status == Status::ok);
  CHECK(again.slack == own.slack);
  CHECK(again.points == own.points);
  CHECK(again.fx == own.fx);
  CHECK(again.cy == own.cy);
  // On another camera's frame: a slack of many pixels (the scene analysis then fits afresh).
  const GridProjection off = measure_grid_projection(gs, g.width, g.height, own);
  REQUIRE(off.status == Status::ok);
  CHECK(off.slack > 5.0);
  CHECK(fit_grid_projection(gs, g.width, g.height).slack < 1e-3);
  // Bad input.
  CHECK(measure_grid_projection(fs, f.width + 1, f.height, own).status == Status::invalid_argument);
  CHECK(measure_grid_projection(fs, f.width, f.height, GridProjection{}).status == Status::invalid_argument);
  GridProjection negative = own;
  negative.fx = -own.fx;
  CHECK(measure_grid_projection(fs, f.width, f.height, negative).status == Status::invalid_argument);
  Matrix3Xd behind = f.points;
  for (Index i = 0; i < behind.cols(); ++i)
    if (behind.col(i).allFinite()) {
      behind(2, i) = -behind(2, i);
      break;
    }
  CHECK(measure_grid_projection(make_point_span(behind), f.width, f.height, own).status == Status::degenerate);
  Matrix3Xd nan = Matrix3Xd::Constant(3, 12, constants::nan<double>);
  CHECK(measure_grid_projection(make_point_span(nan), 4, 3, own).status == Status::empty_input);
}

TEST_CASE("grid projection: PCL's real organized frames are pinhole grids", "[image_grid]") {
  for (const char* name : {"table_scene_mug_stereo_textured.pcd", "milk_cartoon_all_small_clorox.pcd"}) {
    INFO(name);
    io::Cloud c;
    if (!test::load_shared(name, c)) continue;
    const Matrix3Xf p = c.xyz<float>();
    const GridProjection g = fit_grid_projection(make_point_span(p), Index(c.width), Index(c.height));
    REQUIRE(g.status == Status::ok);
    CHECK(g.slack < 0.05);                // px: every point sits on its pixel
    CHECK(g.fx == Approx(g.fy).epsilon(1e-4));  // square pixels
  }
}

TEST_CASE("grid projection: what is not a camera's grid", "[image_grid]") {
  GridFrame<double> f = sim_objects<double>(1);
  const auto span = make_point_span(f.points);
  CHECK(fit_grid_projection(span, f.width + 1, f.height).status == Status::invalid_argument);
  CHECK(fit_grid_projection(span, 0, 0).status == Status::invalid_argument);
  Matrix3Xd nan = Matrix3Xd::Constant(3, 12, constants::nan<double>);
  CHECK(fit_grid_projection(make_point_span(nan), 4, 3).status == Status::empty_input);
  // A point behind the camera: not a camera-frame grid.
  Matrix3Xd behind = f.points;
  for (Index i = 0; i < behind.cols(); ++i)
    if (behind.col(i).allFinite()) {
      behind(2, i) = -behind(2, i);
      break;
    }
  CHECK(fit_grid_projection(make_point_span(behind), f.width, f.height).status == Status::degenerate);
  // The same frame turned into another frame: it fits, with a slack that says it is no grid.
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 0).normalized()).toRotationMatrix();
  const Matrix3Xd turned = rot * f.points;
  const GridProjection g = fit_grid_projection(make_point_span(turned), f.width, f.height);
  CHECK((g.status != Status::ok || g.slack > 5.0));
}

TEMPLATE_TEST_CASE("grid radius search equals the kd-tree's", "[image_grid]", SURFGRASP_SCALARS) {
  using S = TestType;
  SECTION("simulated frame") { check_same_lists(sim_objects<S>(5), S(0.02), 7); }
  SECTION("simulated frame, 5 cm") { check_same_lists(sim_objects<S>(2), S(0.05), 31); }
  SECTION("PCL's mug scene") {
    io::Cloud c;
    if (!test::load_shared("table_scene_mug_stereo_textured.pcd", c)) return;
    GridFrame<S> f;
    f.points = c.xyz<S>();
    f.width = Index(c.width);
    f.height = Index(c.height);
    for (Index i = 0; i < f.points.cols(); ++i)  // the near part of the table and the mug
      if (f.points.col(i).allFinite() && f.points(2, i) < S(1.0)) f.pixels.push_back(i);
    check_same_lists(f, S(0.02), 97);
  }
}

TEMPLATE_TEST_CASE("grid radius search: queries off the subset, and near the camera", "[image_grid]", SURFGRASP_SCALARS) {
  using S = TestType;
  // A 40 x 30 grid at z = 1 cm with a 2 cm radius: the window is the whole box; and queries
  // anywhere, brute force is the truth.
  const Index w = 40, h = 30;
  Matrix3X<S> p(3, w * h);
  std::vector<Index> pixels;
  sim::Rng rng(4);
  for (Index v = 0; v < h; ++v)
    for (Index u = 0; u < w; ++u) {
      const double z = 0.01 + 0.005 * rng.uniform(0.0, 1.0);
      p.col(u + v * w) = Vector3<S>(S((u - 19.5) * z / 50.0), S((v - 14.5) * z / 50.0), S(z));
      if ((u + v) % 3 != 0) pixels.push_back(u + v * w);
    }
  p.col(5) = Vector3<S>::Constant(constants::nan<S>);  // a hole in the subset
  const GridProjection g = fit_grid_projection(make_point_span(p), w, h);
  REQUIRE(g.status == Status::ok);
  ImageGrid<S> grid;
  REQUIRE(grid.build(make_point_span(p), w, h, Span<const Index>(pixels), g) == Status::ok);
  Matrix3X<S> sub(3, static_cast<Index>(pixels.size()));
  for (std::size_t k = 0; k < pixels.size(); ++k) sub.col(static_cast<Index>(k)) = p.col(pixels[k]);
  CHECK(grid.size() == grid.source_size() - (std::find(pixels.begin(), pixels.end(), 5) != pixels.end() ? 1 : 0));
  std::vector<Neighbor<S>> out(2000);
  for (int q = 0; q < 50; ++q) {
    const Vector3<S> query(S(rng.uniform(-0.01, 0.01)), S(rng.uniform(-0.01, 0.01)), S(rng.uniform(0.005, 0.03)));
    const auto truth = test::brute_radius<S>(make_point_span(sub), query, S(0.02));
    const Index n = grid.radius(query, S(0.02), 2000, out.data(), true);
    REQUIRE(n == static_cast<Index>(truth.size()));
    for (Index k = 0; k < n; ++k) CHECK(out[static_cast<std::size_t>(k)].index == truth[static_cast<std::size_t>(k)].index);
  }
  // Far queries find nothing; a NaN query finds nothing.
  CHECK(grid.radius(Vector3<S>(S(0), S(0), S(5)), S(0.02), 2000, out.data()) == 0);
  CHECK(grid.radius(Vector3<S>::Constant(constants::nan<S>), S(0.02), 2000, out.data()) == 0);
}

TEMPLATE_TEST_CASE("grid normals equal the kd-tree's", "[image_grid]", SURFGRASP_SCALARS) {
  using S = TestType;
  const GridFrame<S> f = sim_objects<S>(4);
  const GridProjection g = fit_grid_projection(make_point_span(f.points), f.width, f.height);
  const Matrix3X<S> pts = subset(f);
  NeighborIndex<S> tree;
  REQUIRE(tree.build(make_point_span(pts)) == Status::ok);
  ImageGrid<S> grid;
  REQUIRE(grid.build(make_point_span(f.points), f.width, f.height, Span<const Index>(f.pixels), g) == Status::ok);
  for (const Index cap : {Index(4096), Index(40)}) {  // 40: the capped lists' way
    INFO("cap " << cap);
    RadiusSearch<S> ts{tree, S(0.02), cap};
    GridRadiusSearch<S> gs{grid, S(0.02), cap};
    const Normals<S> a = estimate_normals(make_point_span(pts), ts);
    const Normals<S> b = estimate_normals(make_point_span(pts), gs);
    REQUIRE(a.status == Status::ok);
    REQUIRE(b.status == Status::ok);
    CHECK(a.valid == b.valid);
    CHECK(a.valid > pts.cols() * 9 / 10);
    double worst = 0.0;
    for (Index i = 0; i < pts.cols(); ++i) {
      REQUIRE(a.point_status[static_cast<std::size_t>(i)] == b.point_status[static_cast<std::size_t>(i)]);
      if (a.point_status[static_cast<std::size_t>(i)] != PointStatus::ok) continue;
      worst = std::max(worst, double((a.normals.col(i) - b.normals.col(i)).norm()));
      worst = std::max(worst, double(std::abs(a.curvature(i) - b.curvature(i))));
    }
    CHECK(worst < (std::is_same<S, float>::value ? 1e-5 : 1e-9));
  }
  // RSD and the principal curvatures take the grid's lists: the same values as the tree's.
  const Normals<S> nrm = estimate_normals(make_point_span(pts), RadiusSearch<S>{tree, S(0.02)});
  RsdParams rp;
  rp.method = RsdMethod::pcl;
  const Rsd<S> ra = estimate_rsd(make_point_span(pts), make_point_span(nrm.normals), RadiusSearch<S>{tree, S(0.02)}, rp);
  const Rsd<S> rb = estimate_rsd(make_point_span(pts), make_point_span(nrm.normals), GridRadiusSearch<S>{grid, S(0.02)}, rp);
  REQUIRE(ra.valid == rb.valid);
  CHECK(ra.valid > pts.cols() / 2);
  Index rsd_differences = 0;
  for (Index i = 0; i < pts.cols(); ++i)
    if (ra.point_status[static_cast<std::size_t>(i)] == PointStatus::ok &&
        (ra.r_min(i) != rb.r_min(i) || ra.r_max(i) != rb.r_max(i)))
      ++rsd_differences;
  CHECK(rsd_differences == 0);  // PCL's RSD is a histogram of the list: order does not matter
  const PrincipalCurvatures<S> ca =
      estimate_principal_curvatures(make_point_span(pts), make_point_span(nrm.normals), RadiusSearch<S>{tree, S(0.02)});
  const PrincipalCurvatures<S> cb = estimate_principal_curvatures(make_point_span(pts), make_point_span(nrm.normals),
                                                                  GridRadiusSearch<S>{grid, S(0.02)});
  REQUIRE(ca.valid == cb.valid);
  double pc_worst = 0.0;
  for (Index i = 0; i < pts.cols(); ++i)
    if (ca.point_status[static_cast<std::size_t>(i)] == PointStatus::ok)
      pc_worst = std::max(pc_worst, double(std::abs(ca.pc1(i) - cb.pc1(i)) + std::abs(ca.pc2(i) - cb.pc2(i))));
  CHECK(pc_worst < (std::is_same<S, float>::value ? 1e-3 : 1e-9));
  // A source over another subset's size is refused.
  const Matrix3X<S> fewer = pts.leftCols(pts.cols() - 1);
  CHECK(estimate_normals(make_point_span(fewer), GridRadiusSearch<S>{grid, S(0.02)}).status == Status::invalid_argument);
}

TEST_CASE("grid index: bad input", "[image_grid]") {
  const GridFrame<float> f = sim_objects<float>(1);
  const GridProjection g = fit_grid_projection(make_point_span(f.points), f.width, f.height);
  const auto span = make_point_span(f.points);
  ImageGrid<float> grid;
  std::vector<Index> repeated{f.pixels[0], f.pixels[1], f.pixels[0]};
  CHECK(grid.build(span, f.width, f.height, Span<const Index>(repeated), g) == Status::invalid_argument);
  CHECK(grid.source_size() == 0);
  std::vector<Index> outside{f.pixels[0], f.width * f.height};
  CHECK(grid.build(span, f.width, f.height, Span<const Index>(outside), g) == Status::invalid_argument);
  std::vector<Index> negative{-1};
  CHECK(grid.build(span, f.width, f.height, Span<const Index>(negative), g) == Status::invalid_argument);
  GridProjection bad = g;
  bad.status = Status::degenerate;
  CHECK(grid.build(span, f.width, f.height, Span<const Index>(f.pixels), bad) == Status::invalid_argument);
  CHECK(grid.build(span, f.width, f.height - 1, Span<const Index>(f.pixels), g) == Status::invalid_argument);
  // No pixels: an empty index that finds nothing.
  REQUIRE(grid.build(span, f.width, f.height, Span<const Index>(), g) == Status::ok);
  std::vector<Neighbor<float>> out(16);
  CHECK(grid.size() == 0);
  CHECK(grid.radius(f.points.col(f.pixels[0]), 0.02f, 16, out.data()) == 0);
}

// The moment scan's kernel (src/simd/grid_kernels.hpp): where the CPU has AVX, eight float cells at
// a time over ranges widened to packs of four and computed in float, against its specification,
// cell by cell in double ranges. They find the same runs, so the same count and, to 1e-12 of the
// sums' scale, the same sums; and every count is the radius list's.
TEST_CASE("grid moments: the wide kernel gives its specification's sums, and counts the radius lists", "[image_grid][simd]") {
  const GridFrame<float> f = sim_objects<float>(2);
  const GridProjection g = fit_grid_projection(make_point_span(f.points), f.width, f.height);
  REQUIRE(g.status == Status::ok);
  ImageGrid<float> grid;
  REQUIRE(grid.build(make_point_span(f.points), f.width, f.height, Span<const Index>(f.pixels), g) == Status::ok);
#if SURFGRASP_GRID_AVX
  const bool wide = simd::has(simd::Isa::avx);
#else
  const bool wide = false;
#endif
  if (!wide) WARN("this CPU or build has no AVX scan: the specification alone is checked");
  // 12 cm: windows over 64 cells wide, whose rows take more than one 64-cell mask.
  const Index cap = 1 << 17;
  std::vector<Neighbor<float>> out(static_cast<std::size_t>(cap));
  Index mismatched = 0, miscounted = 0, checked = 0, wide_windows = 0;
  for (std::size_t k = 0; k < f.pixels.size(); k += 3) {
    for (const float radius : {0.02f, 0.05f, 0.12f}) {
      if (radius > 0.1f && k % 9 != 0) continue;
      Vector3<float> q = f.points.col(f.pixels[k]);
      if (!is_finite_point(q)) continue;
      if (k % 2 == 1) q += Vector3<float>(0.003f, -0.002f, 0.004f);  // off the surface
      const float qa[3] = {q.x(), q.y(), q.z()};
      const detail::GridWindow w = grid.window(q, radius);
      double spec[10], got[10];
      simd::scalar::grid_moments(grid.cells(), w, qa, radius * radius, spec);
#if SURFGRASP_GRID_AVX
      if (wide) {
        simd::x86::grid_moments(grid.cells(), w, qa, radius * radius, got);
      } else
#endif
      {
        simd::grid_moments(grid.cells(), w, qa, radius * radius, got);
      }
      double scale = 1.0;
      for (const double v : spec) scale = std::max(scale, std::abs(v));
      bool same = got[0] == spec[0];
      for (int j = 1; j < 10; ++j) same = same && std::abs(got[j] - spec[j]) <= 1e-12 * scale;
      if (!same) ++mismatched;
      GridMoments m;
      grid.moments(q, radius, m);
      if (m.n != Index(spec[0]) || m.n != grid.radius(q, radius, cap, out.data())) ++miscounted;
      if (2.0 * double(radius) * g.fx / double(q.z()) > 70.0) ++wide_windows;
      ++checked;
    }
  }
  CHECK(checked > 1000);
  CHECK(wide_windows > 100);
  CHECK(mismatched == 0);
  CHECK(miscounted == 0);
}

// The objects of simulated scene `seed` as one subset on the image grid.
template <class S>
struct ObjectsGrid {
  GridFrame<S> f;
  Matrix3X<S> pts;
  ImageGrid<S> grid;
  explicit ObjectsGrid(std::uint64_t seed) : f(sim_objects<S>(seed)), pts(subset(f)) {
    const GridProjection g = fit_grid_projection(make_point_span(f.points), f.width, f.height);
    REQUIRE(grid.build(make_point_span(f.points), f.width, f.height, Span<const Index>(f.pixels), g) == Status::ok);
  }
};

// At a stride, a point's normal is its anchor's exact one (turned towards the viewpoint from the
// point itself) and its curvature the anchor's; a point without an anchor keeps its own. The
// approximation stays close: the median angle to the exact normals is small.
TEMPLATE_TEST_CASE("grid normals at a stride: the anchors' normals", "[image_grid]", SURFGRASP_SCALARS) {
  using S = TestType;
  const ObjectsGrid<S> og(3);
  const Matrix3X<S>& pts = og.pts;
  const ImageGrid<S>& grid = og.grid;
  NormalParams np;  // viewpoint: the camera
  const Normals<S> exact = estimate_normals(make_point_span(pts), GridRadiusSearch<S>{grid, S(0.02)}, np);
  REQUIRE(exact.status == Status::ok);
  for (const Index stride : {Index(2), Index(3)}) {
    INFO("stride " << stride);
    GridRadiusSearch<S> src{grid, S(0.02)};
    src.stride = stride;
    const Normals<S> a = estimate_normals(make_point_span(pts), src, np);
    REQUIRE(a.status == Status::ok);
    Index anchored = 0, own = 0, unanchored = 0, wrong = 0, differ = 0;
    std::vector<double> angle;
    for (Index i = 0; i < pts.cols(); ++i) {
      std::array<Index, 2> px;
      const Index k = grid.anchor(i, stride, px);
      const auto st = static_cast<std::size_t>(i), sk = static_cast<std::size_t>(k);
      if (!is_finite_point(pts.col(i))) continue;
      if (k == i) {
        ++own;
        if (px[0] % stride != 0 || px[1] % stride != 0) ++unanchored;
        if (a.point_status[st] != exact.point_status[st] || (exact.point_status[st] == PointStatus::ok && a.normals.col(i) != exact.normals.col(i)))
          ++wrong;
        continue;
      }
      ++anchored;
      CHECK(px[0] % stride == 0);
      CHECK(px[1] % stride == 0);
      if (a.point_status[st] != exact.point_status[sk]) {
        ++wrong;
        continue;
      }
      if (exact.point_status[sk] != PointStatus::ok) continue;
      const Vector3<S> n = exact.normals.col(k);
      const Vector3<S> to_view = np.viewpoint.template cast<S>() - pts.col(i);
      const Vector3<S> expected = to_view.dot(n) < S(0) ? Vector3<S>(-n) : n;
      if (a.normals.col(i) != expected || a.curvature(i) != exact.curvature(k)) ++wrong;
      if (a.normals.col(i) != exact.normals.col(i)) ++differ;
      angle.push_back(std::acos(std::min(1.0, std::abs(double(exact.normals.col(i).dot(a.normals.col(i)))))));
    }
    CHECK(wrong == 0);
    CHECK(anchored > pts.cols() / 2);
    CHECK(unanchored > 0);  // off the lattice, with the anchor pixel off the subset: the objects' edges
    CHECK(differ > anchored / 2);  // an approximation, not the exact normals again
    REQUIRE_FALSE(angle.empty());
    std::nth_element(angle.begin(), angle.begin() + static_cast<std::ptrdiff_t>(angle.size() / 2), angle.end());
    CHECK(angle[angle.size() / 2] < 0.1);  // 5.7 degrees: about 3 here, for points between anchors
  }
  // Stride 1 is the exact estimate; stride 0 is refused.
  GridRadiusSearch<S> one{grid, S(0.02)};
  one.stride = 1;
  const Normals<S> e1 = estimate_normals(make_point_span(pts), one, np);
  REQUIRE(e1.status == exact.status);
  Index unequal = 0;
  for (Index i = 0; i < pts.cols(); ++i)
    if (exact.point_status[static_cast<std::size_t>(i)] == PointStatus::ok &&
        (e1.normals.col(i) != exact.normals.col(i) || e1.curvature(i) != exact.curvature(i)))
      ++unequal;
  CHECK(unequal == 0);
  GridRadiusSearch<S> zero{grid, S(0.02)};
  zero.stride = 0;
  CHECK(estimate_normals(make_point_span(pts), zero, np).status == Status::invalid_argument);
}

// Threads (each with its own anchor-row cache) give the serial strided normals, bit for bit.
TEMPLATE_TEST_CASE("grid normals at a stride: the same on threads", "[image_grid][threads]", SURFGRASP_SCALARS) {
  using S = TestType;
  const ObjectsGrid<S> og(3);
  const Matrix3X<S>& pts = og.pts;
  const ImageGrid<S>& grid = og.grid;
  for (const Index stride : {Index(2), Index(3)}) {
    INFO("stride " << stride);
    GridRadiusSearch<S> src{grid, S(0.02)};
    src.stride = stride;
    const Normals<S> a = estimate_normals(make_point_span(pts), src);
    REQUIRE(a.status == Status::ok);
    Matrix3X<S> tn(3, pts.cols());
    VectorX<S> tc(pts.cols());
    std::vector<PointStatus> ts(static_cast<std::size_t>(pts.cols()));
    const BatchResult t = estimate_normals(make_point_span(pts), src, NormalParams{}, make_mutable_point_span(tn),
                                           Eigen::Ref<VectorX<S>>(tc), Span<PointStatus>(ts), Execution::parallel(2));
    REQUIRE(t.status == Status::ok);
    CHECK(t.valid == a.valid);
    CHECK(t.valid > pts.cols() / 2);
    Index mismatched = 0;
    for (Index i = 0; i < pts.cols(); ++i)
      if (ts[static_cast<std::size_t>(i)] != a.point_status[static_cast<std::size_t>(i)] ||
          (a.point_status[static_cast<std::size_t>(i)] == PointStatus::ok &&
           (tn.col(i) != a.normals.col(i) || tc(i) != a.curvature(i))))
        ++mismatched;
    CHECK(mismatched == 0);
  }
}

TEST_CASE("a carried projection is re-measured on the pixels, and fitted afresh when it no longer holds", "[grid]") {
  const GridFrame<float> a = sim_objects<float>(3);
  sim::PinholeCamera other;
  other.fx = other.fy = 570.0;  // another sensor
  const GridFrame<float> b = sim_objects<float>(4, other);
  const double max_slack = 0.5;
  CarriedProjection carried;
  // Nothing to carry: the whole frame's fit.
  REQUIRE(carry_grid_projection(make_point_span(a.points), a.width, a.height, Span<const Index>(a.pixels), max_slack, carried));
  const GridProjection whole = fit_grid_projection(make_point_span(a.points), a.width, a.height);
  CHECK(carried.fit.fx == whole.fx);
  CHECK(carried.fit.points == whole.points);
  // The same sensor again: the intrinsics carry, measured on the pixels only.
  REQUIRE(carry_grid_projection(make_point_span(a.points), a.width, a.height, Span<const Index>(a.pixels), max_slack, carried));
  CHECK(carried.fit.fx == whole.fx);
  CHECK(carried.fit.cy == whole.cy);
  CHECK(carried.fit.points == static_cast<Index>(a.pixels.size()));
  CHECK(carried.fit.slack <= whole.slack);
  // Another sensor: the carried fit does not hold there, so the frame is fitted afresh.
  REQUIRE(carry_grid_projection(make_point_span(b.points), b.width, b.height, Span<const Index>(b.pixels), max_slack, carried));
  CHECK(carried.fit.fx == Approx(570.0).epsilon(1e-3));
  CHECK(carried.fit.points == fit_grid_projection(make_point_span(b.points), b.width, b.height).points);
  // A frame that is no pinhole grid (rows shuffled): no fit holds.
  GridFrame<float> c = a;
  for (Index v = 0; v + 1 < c.height; v += 2)
    for (Index u = 0; u < c.width; ++u) c.points.col(v * c.width + u).swap(c.points.col((v + 1) * c.width + u));
  CHECK_FALSE(carry_grid_projection(make_point_span(c.points), c.width, c.height, Span<const Index>(c.pixels), max_slack, carried));
  CHECK_FALSE(carried.holds);
}
