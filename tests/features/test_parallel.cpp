// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Execution: the per-point stages on threads give the serial results bit for bit (NaNs and statuses
// included), on a noisy sampled sphere with NaN holes and on PCL's mug scene; a bad policy is a
// status; the scene's features on threads give the same scene.
#include "support/catch.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "support/shared_data.hpp"
#include "support/surfaces.hpp"
#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/features/principal_curvature.hpp"
#include "surfgrasp/features/rsd.hpp"
#include "surfgrasp/scene/table_top.hpp"
#include "surfgrasp/sim/scenes.hpp"

using namespace surfgrasp;

namespace {

// Bit-identical, NaN payloads aside: equal, or NaN in both.
template <class S>
bool same_value(S a, S b) {
  return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, sizeof(S)) == 0;
}

template <class Derived1, class Derived2>
Index differing(const Eigen::DenseBase<Derived1>& a, const Eigen::DenseBase<Derived2>& b) {
  Index bad = 0;
  for (Index j = 0; j < a.cols(); ++j)
    for (Index i = 0; i < a.rows(); ++i) bad += !same_value(a(i, j), b(i, j));
  return bad;
}

// The threads Execution::parallel(threads) runs on over the test clouds (thousands of points, 64
// a thread at least): 0 is the machine's count.
int expected_threads(int threads) {
  const int machine = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  return threads == 0 ? std::min(machine, Execution::kMaxThreads) : threads;
}

template <class S>
void check_all_stages(const Matrix3X<S>& pts, S radius, NeighborBackend backend,
                      const std::vector<int>& thread_counts = {2, 3, 0}) {
  const PointSpan<S> span = make_point_span(pts);
  const Index n = static_cast<Index>(pts.cols());
  NeighborIndexParams tp;
  tp.backend = backend;
  NeighborIndex<S> tree;
  REQUIRE(tree.build(span, tp) == Status::ok);
  const RadiusSearch<S> src{tree, radius};

  Matrix3X<S> n1(3, n), n2(3, n);
  VectorX<S> c1(n), c2(n);
  std::vector<PointStatus> s1(static_cast<std::size_t>(n)), s2(s1);
  const BatchResult r1 = estimate_normals(span, src, NormalParams{}, make_mutable_point_span(n1), c1,
                                          Span<PointStatus>(s1), Execution::serial());
  REQUIRE(r1.status == Status::ok);
  REQUIRE(r1.valid > n / 2);
  CHECK(r1.threads == 1);
  for (const int threads : {2, 3, 0}) {
    INFO("threads " << threads);
    Execution e = Execution::parallel(threads);
    e.min_points_per_thread = 64;  // threads even on the smaller clouds
    const BatchResult r2 =
        estimate_normals(span, src, NormalParams{}, make_mutable_point_span(n2), c2, Span<PointStatus>(s2), e);
    CHECK(r2.status == Status::ok);
    // It did run on threads (a serial run would pass every comparison below).
    CHECK(r2.threads == expected_threads(threads));
    CHECK(r2.valid == r1.valid);
    CHECK(differing(n1, n2) == 0);
    CHECK(differing(c1, c2) == 0);
    CHECK(s1 == s2);
  }

  const PointSpan<S> nspan = make_point_span(n1);
  for (const RsdMethod m : {RsdMethod::exact, RsdMethod::pcl}) {
    INFO("RSD " << (m == RsdMethod::exact ? "exact" : "pcl"));
    RsdParams rp;
    rp.method = m;
    rp.radius = radius;
    VectorX<S> lo1(n), hi1(n), lo2(n), hi2(n);
    const BatchResult a = estimate_rsd(span, nspan, src, rp, lo1, hi1, Span<PointStatus>(s1));
    CHECK(a.threads == 1);
    CHECK(a.valid > n / 2);
    for (const int threads : thread_counts) {
      INFO("threads " << threads);
      Execution e = Execution::parallel(threads);
      e.min_points_per_thread = 64;
      lo2.setZero();
      hi2.setZero();
      const BatchResult b = estimate_rsd(span, nspan, src, rp, lo2, hi2, Span<PointStatus>(s2), e);
      CHECK(b.threads == expected_threads(threads));
      CHECK(a.valid == b.valid);
      CHECK(differing(lo1, lo2) == 0);
      CHECK(differing(hi1, hi2) == 0);
      CHECK(s1 == s2);
    }
  }

  const PrincipalCurvatures<S> p1 = estimate_principal_curvatures(span, nspan, src);
  for (const int threads : thread_counts) {
    INFO("curvatures, threads " << threads);
    PrincipalCurvatures<S> p2 = p1;
    p2.pc1.setZero();
    p2.pc2.setZero();
    p2.k1.setZero();
    p2.k2.setZero();
    p2.direction.setZero();
    std::fill(p2.point_status.begin(), p2.point_status.end(), PointStatus::ok);
    Execution e = Execution::parallel(threads);
    e.min_points_per_thread = 64;
    const BatchResult b = estimate_principal_curvatures(
        span, nspan, src,
        PrincipalCurvatureOut<S>{p2.pc1, p2.pc2, make_mutable_point_span(p2.direction), p2.k1, p2.k2,
                                 Span<PointStatus>(p2.point_status)},
        e);
    CHECK(b.threads == expected_threads(threads));
    CHECK(b.valid == p1.valid);
    CHECK(differing(p1.pc1, p2.pc1) == 0);
    CHECK(differing(p1.pc2, p2.pc2) == 0);
    CHECK(differing(p1.k1, p2.k1) == 0);
    CHECK(differing(p1.k2, p2.k2) == 0);
    CHECK(differing(p1.direction, p2.direction) == 0);
    CHECK(p1.status == p2.status);
  }
}

}  // namespace

TEST_CASE("parallel: the runs are on as many distinct threads as asked, and cover every point once", "[parallel][threads]") {
  for (const int threads : {1, 2, 3, 8}) {
    INFO("threads " << threads);
    std::mutex m;
    std::set<std::thread::id> ids;
    std::vector<int> seen(1000, 0);
    const int ran = detail::parallel_runs(threads, Index(1000), [&](int, Index begin, Index end) {
      const std::lock_guard<std::mutex> lock(m);
      ids.insert(std::this_thread::get_id());
      for (Index i = begin; i < end; ++i) ++seen[static_cast<std::size_t>(i)];
    });
    CHECK(ran == threads);
    CHECK(static_cast<int>(ids.size()) == threads);
    CHECK(ids.count(std::this_thread::get_id()) == 1);  // run 0 is the caller's
    CHECK(std::count(seen.begin(), seen.end(), 1) == 1000);
  }
}

TEMPLATE_TEST_CASE("parallel: threads give the serial results, bit for bit (sphere with holes)", "[parallel][threads]",
                   SURFGRASP_SCALARS) {
  using S = TestType;
  Matrix3X<S> pts = test::sample<S>(sim::Shape::sphere(0.05), 6000, 0.0003, 11).points;
  for (Index i = 0; i < pts.cols(); i += 37) pts.col(i).setConstant(std::numeric_limits<S>::quiet_NaN());
  for (const NeighborBackend b : {NeighborBackend::native, kDefaultNeighborBackend}) check_all_stages<S>(pts, S(0.02), b);
}

TEST_CASE("parallel: threads give the serial results, bit for bit (PCL's mug scene)", "[parallel][threads][data]") {
  io::Cloud c;
  if (!test::load_shared("table_scene_mug_stereo_textured.pcd", c)) return;
  const Matrix3Xf all = c.xyz<float>();
  REQUIRE(c.width == 640);
  // Image rows 200-259 (38k pixels, the mug's among them, the sensor's holes as NaN): the whole
  // frame would take too long under the sanitizers.
  const Matrix3Xf pts = all.middleCols(200 * 640, 60 * 640);
  // Two threads for RSD and curvatures here (the sphere's case runs 2, 3 and all): the sanitizer
  // build takes a minute a pass over this band.
  check_all_stages<float>(pts, 0.02f, kDefaultNeighborBackend, {2});
}

TEST_CASE("parallel: a bad policy is invalid_argument, and nothing is written", "[parallel]") {
  const Matrix3Xf pts = test::sample<float>(sim::Shape::sphere(0.05), 500, 0.0, 3).points;
  const PointSpan<float> span = make_point_span(pts);
  NeighborIndex<float> tree;
  REQUIRE(tree.build(span) == Status::ok);
  Matrix3Xf nrm = Matrix3Xf::Constant(3, 500, 7.0f);
  VectorX<float> curv = VectorX<float>::Constant(500, 7.0f);
  std::vector<PointStatus> st(500, PointStatus::ok);
  const BatchResult r = estimate_normals(span, RadiusSearch<float>{tree, 0.02f}, NormalParams{},
                                         make_mutable_point_span(nrm), curv, Span<PointStatus>(st),
                                         Execution::parallel(-1));
  CHECK(r.status == Status::invalid_argument);
  CHECK((nrm.array() == 7.0f).all());
  SceneParams sp;
  sp.execution.threads = -2;
  sim::TableScene scene;
  REQUIRE(sim::make_table_scene(5, {}, scene) == Status::ok);
  const Matrix3Xf frame = scene.frame.points.cast<float>();
  CHECK(analyze_table_top(make_point_span(frame), scene.frame.width, scene.frame.height, sp).status ==
        Status::invalid_argument);
}

TEST_CASE("parallel: the scene's features on two threads, the same scene", "[parallel][threads]") {
  sim::TableScene scene;
  REQUIRE(sim::make_table_scene(5, {}, scene) == Status::ok);
  const Matrix3Xf frame = scene.frame.points.cast<float>();
  const PointSpan<float> span = make_point_span(frame);
  SceneParams serial, two;
  two.execution = Execution::parallel(2);
  const SceneResult a = analyze_table_top(span, scene.frame.width, scene.frame.height, serial);
  const SceneResult b = analyze_table_top(span, scene.frame.width, scene.frame.height, two);
  REQUIRE(a.status == Status::ok);
  REQUIRE(a.objects.size() == b.objects.size());
  REQUIRE_FALSE(a.objects.empty());
  for (std::size_t k = 0; k < a.objects.size(); ++k) {
    CHECK(a.objects[k].indices == b.objects[k].indices);
    CHECK(a.objects[k].cls == b.objects[k].cls);
    CHECK(a.objects[k].classification.scores == b.objects[k].classification.scores);
    CHECK(a.objects[k].pose.center == b.objects[k].pose.center);
    CHECK(a.objects[k].inliers == b.objects[k].inliers);
  }
}
