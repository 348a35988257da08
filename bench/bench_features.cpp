// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Per-stage benches: kd-tree build, kNN and radius queries, normals, both RSDs and principal
// curvatures at 10k to 300k points (single-threaded), and the normals and exact RSD on 1 and 2
// threads. Each stage's time excludes the others'.

#include <benchmark/benchmark.h>

#include "bench_common.hpp"
#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/features/principal_curvature.hpp"
#include "surfgrasp/features/rsd.hpp"

using namespace surfgrasp;

namespace {
constexpr float kRadius = 0.02f;  // RSD / PC search radius (m)
constexpr Index kNormalK = 30;

struct Fixture {
  Matrix3Xf pts;
  NeighborIndex<float> tree;
  NeighborIndex<float> native;  // the same points in surfgrasp's own tree
  NeighborIndex<float> cells;   // and in the cell grid (automatic edge)
  Neighborhoods<float> knn, ball;
  Normals<float> normals;
  explicit Fixture(Index n) : pts(bench::bench_cloud(n)) {
    NeighborIndexParams p;
    p.backend = NeighborBackend::nanoflann;  // named: the default index is the cell grid
    (void)tree.build(make_point_span(pts), p);
    p.backend = NeighborBackend::native;
    (void)native.build(make_point_span(pts), p);
    p.backend = NeighborBackend::cells;
    (void)cells.build(make_point_span(pts), p);
    (void)tree.knn_all(make_point_span(pts), kNormalK, knn);
    (void)tree.radius_all(make_point_span(pts), kRadius, 4096, ball, false);
    normals = estimate_normals(make_point_span(pts), knn);
  }
};

Fixture& fixture(Index n) { return bench::cached_fixture<Fixture>(n); }

const NeighborIndex<float>& tree_of(Fixture& f, NeighborBackend b) {
  return b == NeighborBackend::native ? f.native : b == NeighborBackend::cells ? f.cells : f.tree;
}

void BM_kdtree_build(benchmark::State& st, NeighborBackend b) {
  auto& f = fixture(static_cast<Index>(st.range(0)));
  NeighborIndexParams p;
  p.backend = b;
  for (auto _ : st) {
    NeighborIndex<float> t;
    benchmark::DoNotOptimize(t.build(make_point_span(f.pts), p));
  }
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

void BM_knn_all(benchmark::State& st, NeighborBackend b) {
  auto& f = fixture(static_cast<Index>(st.range(0)));
  Neighborhoods<float> nb;
  for (auto _ : st) benchmark::DoNotOptimize(tree_of(f, b).knn_all(make_point_span(f.pts), kNormalK, nb));
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

void BM_radius_all(benchmark::State& st, NeighborBackend b) {
  auto& f = fixture(static_cast<Index>(st.range(0)));
  Neighborhoods<float> nb;
  for (auto _ : st)
    benchmark::DoNotOptimize(tree_of(f, b).radius_all(make_point_span(f.pts), kRadius, 4096, nb, false));
  st.counters["neighbours/pt"] = static_cast<double>(nb.total()) / static_cast<double>(st.range(0));
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

// Every point's lists through for_each_neighborhood (storage order; the per-point estimators'
// way), counted, not stored.
void BM_each_knn(benchmark::State& st, NeighborBackend b) {
  auto& f = fixture(static_cast<Index>(st.range(0)));
  std::size_t total = 0;
  for (auto _ : st)
    benchmark::DoNotOptimize(for_each_neighborhood(make_point_span(f.pts), KnnSearch<float>{tree_of(f, b), kNormalK},
                                                   [&](Index, Span<const Neighbor<float>> l) { total += l.size(); }));
  benchmark::DoNotOptimize(total);
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

void BM_each_radius(benchmark::State& st, NeighborBackend b) {
  auto& f = fixture(static_cast<Index>(st.range(0)));
  std::size_t total = 0;
  for (auto _ : st)
    benchmark::DoNotOptimize(
        for_each_neighborhood(make_point_span(f.pts), RadiusSearch<float>{tree_of(f, b), kRadius, 4096},
                              [&](Index, Span<const Neighbor<float>> l) { total += l.size(); }));
  benchmark::DoNotOptimize(total);
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

// Clouds a cell grid finds hard: bench_cloud(100000) with outliers. Arg 0: 1000 points (1 %)
// scattered through a box 0.5 m wider than the cloud on every side, whose k nearest lie far off
// (flying pixels); arg 1: one point 10 km away, which stretches the box. Every point's k = 30
// nearest through for_each_neighborhood, counted.
const Matrix3Xf& outlier_cloud(int which) {
  static const Matrix3Xf clouds[2] = {[] {
                                        const Matrix3Xf base = bench::bench_cloud(100000);
                                        Matrix3Xf m(3, base.cols() + 1000);
                                        m.leftCols(base.cols()) = base;
                                        const Eigen::Vector3f lo = base.rowwise().minCoeff().array() - 0.5f;
                                        const Eigen::Vector3f hi = base.rowwise().maxCoeff().array() + 0.5f;
                                        sim::Rng rng(11);
                                        for (Index i = base.cols(); i < m.cols(); ++i)
                                          for (int a = 0; a < 3; ++a)
                                            m(a, i) = static_cast<float>(rng.uniform(lo[a], hi[a]));
                                        return m;
                                      }(),
                                      [] {
                                        const Matrix3Xf base = bench::bench_cloud(100000);
                                        Matrix3Xf m(3, base.cols() + 1);
                                        m.leftCols(base.cols()) = base;
                                        m.col(base.cols()) = Eigen::Vector3f(1e4f, -1e4f, 1e4f);
                                        return m;
                                      }()};
  return clouds[which];
}

void BM_knn_outliers(benchmark::State& st, NeighborBackend b) {
  const Matrix3Xf& pts = outlier_cloud(static_cast<int>(st.range(0)));
  NeighborIndex<float> tree;
  NeighborIndexParams p;
  p.backend = b;
  (void)tree.build(make_point_span(pts), p);
  std::size_t total = 0;
  for (auto _ : st)
    benchmark::DoNotOptimize(for_each_neighborhood(make_point_span(pts), KnnSearch<float>{tree, kNormalK},
                                                   [&](Index, Span<const Neighbor<float>> l) { total += l.size(); }));
  benchmark::DoNotOptimize(total);
  st.counters["cell_edge_mm"] = 1000.0 * static_cast<double>(tree.cell_edge());
  st.SetItemsProcessed(st.iterations() * pts.cols());
}

void BM_normals(benchmark::State& st) {
  auto& f = fixture(static_cast<Index>(st.range(0)));
  Matrix3Xf n(3, f.pts.cols());
  VectorX<float> c(f.pts.cols());
  std::vector<PointStatus> s(static_cast<std::size_t>(f.pts.cols()));
  for (auto _ : st)
    benchmark::DoNotOptimize(estimate_normals(make_point_span(f.pts), f.knn, NormalParams{},
                                              make_mutable_point_span(n), c, Span<PointStatus>(s)));
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

void rsd_bench(benchmark::State& st, RsdMethod m) {
  auto& f = fixture(static_cast<Index>(st.range(0)));
  VectorX<float> lo(f.pts.cols()), hi(f.pts.cols());
  std::vector<PointStatus> s(static_cast<std::size_t>(f.pts.cols()));
  RsdParams p;
  p.method = m;
  p.radius = kRadius;
  for (auto _ : st)
    benchmark::DoNotOptimize(estimate_rsd(make_point_span(f.pts), make_point_span(f.normals.normals),
                                          f.ball, p, lo, hi, Span<PointStatus>(s)));
  st.SetItemsProcessed(st.iterations() * st.range(0));
}
void BM_rsd_exact(benchmark::State& st) { rsd_bench(st, RsdMethod::exact); }
void BM_rsd_pcl(benchmark::State& st) { rsd_bench(st, RsdMethod::pcl); }

void BM_principal_curvatures(benchmark::State& st) {
  auto& f = fixture(static_cast<Index>(st.range(0)));
  const Index n = f.pts.cols();
  VectorX<float> pc1(n), pc2(n), k1(n), k2(n);
  Matrix3Xf dir(3, n);
  std::vector<PointStatus> s(static_cast<std::size_t>(n));
  for (auto _ : st)
    benchmark::DoNotOptimize(estimate_principal_curvatures(
        make_point_span(f.pts), make_point_span(f.normals.normals), f.knn,
        PrincipalCurvatureOut<float>{pc1, pc2, make_mutable_point_span(dir), k1, k2,
                                     Span<PointStatus>(s)}));
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

// The opt-in parallelism (core/parallel.hpp): wall time on 100k points with 1 and 2 threads, the
// normals from on-demand 2 cm searches (as the scene computes them) and the exact RSD.
void BM_normals_radius_threads(benchmark::State& st) {
  auto& f = fixture(100000);
  const Index n = f.pts.cols();
  Matrix3Xf nrm(3, n);
  VectorX<float> c(n);
  std::vector<PointStatus> s(static_cast<std::size_t>(n));
  const Execution e = Execution::parallel(static_cast<int>(st.range(0)));
  for (auto _ : st)
    benchmark::DoNotOptimize(estimate_normals(make_point_span(f.pts), RadiusSearch<float>{f.tree, kRadius},
                                              NormalParams{}, make_mutable_point_span(nrm), c,
                                              Span<PointStatus>(s), e));
  st.SetItemsProcessed(st.iterations() * n);
}
void BM_rsd_exact_threads(benchmark::State& st) {
  auto& f = fixture(100000);
  const Index n = f.pts.cols();
  VectorX<float> lo(n), hi(n);
  std::vector<PointStatus> s(static_cast<std::size_t>(n));
  RsdParams p;
  p.radius = kRadius;
  const Execution e = Execution::parallel(static_cast<int>(st.range(0)));
  for (auto _ : st)
    benchmark::DoNotOptimize(estimate_rsd(make_point_span(f.pts), make_point_span(f.normals.normals), f.ball, p, lo,
                                          hi, Span<PointStatus>(s), e));
  st.SetItemsProcessed(st.iterations() * n);
}

#define SURFGRASP_SIZES ->Arg(10000)->Arg(30000)->Arg(100000)->Arg(300000)->Unit(benchmark::kMillisecond)
BENCHMARK_CAPTURE(BM_kdtree_build, nanoflann, NeighborBackend::nanoflann) SURFGRASP_SIZES;
BENCHMARK_CAPTURE(BM_kdtree_build, native, NeighborBackend::native) SURFGRASP_SIZES;
BENCHMARK_CAPTURE(BM_kdtree_build, cells, NeighborBackend::cells) SURFGRASP_SIZES;
BENCHMARK_CAPTURE(BM_knn_all, nanoflann, NeighborBackend::nanoflann) SURFGRASP_SIZES;
BENCHMARK_CAPTURE(BM_knn_all, native, NeighborBackend::native) SURFGRASP_SIZES;
BENCHMARK_CAPTURE(BM_knn_all, cells, NeighborBackend::cells) SURFGRASP_SIZES;
BENCHMARK_CAPTURE(BM_radius_all, nanoflann, NeighborBackend::nanoflann) SURFGRASP_SIZES;
BENCHMARK_CAPTURE(BM_radius_all, native, NeighborBackend::native) SURFGRASP_SIZES;
BENCHMARK_CAPTURE(BM_radius_all, cells, NeighborBackend::cells) SURFGRASP_SIZES;
BENCHMARK_CAPTURE(BM_each_knn, nanoflann, NeighborBackend::nanoflann) SURFGRASP_SIZES;
BENCHMARK_CAPTURE(BM_each_knn, cells, NeighborBackend::cells) SURFGRASP_SIZES;
BENCHMARK_CAPTURE(BM_each_radius, nanoflann, NeighborBackend::nanoflann) SURFGRASP_SIZES;
BENCHMARK_CAPTURE(BM_each_radius, cells, NeighborBackend::cells) SURFGRASP_SIZES;
BENCHMARK_CAPTURE(BM_knn_outliers, nanoflann, NeighborBackend::nanoflann)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_knn_outliers, cells, NeighborBackend::cells)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_normals) SURFGRASP_SIZES;
BENCHMARK(BM_rsd_exact) SURFGRASP_SIZES;
BENCHMARK(BM_rsd_pcl) SURFGRASP_SIZES;
BENCHMARK(BM_principal_curvatures) SURFGRASP_SIZES;
BENCHMARK(BM_normals_radius_threads)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_rsd_exact_threads)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
