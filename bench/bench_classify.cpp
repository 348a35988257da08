// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Descriptor + classification per object cluster (1k, 5k, 20k points; normals given), and the
// MLP alone. Single-threaded. The same stage beside PCL's GRSD: bench/peers/grsd_vs_pcl.

#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "bench_common.hpp"
#include "surfgrasp/classify/model_io.hpp"
#include "surfgrasp/sim/shapes.hpp"

using namespace surfgrasp;

namespace {

struct Fixture {
  Matrix3Xf pts, normals;
  explicit Fixture(Index n) {
    // A carton-sized box, sampled with its true normals and 1 mm of noise.
    sim::Rng rng(7);
    const auto s = sim::sample_surface(sim::Shape::box(0.09, 0.07, 0.22, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1.1))),
                                       n, 0.001, rng);
    pts = s.points.cast<float>();
    normals = s.normals.cast<float>();
  }
};

Fixture& fixture(Index n) { return bench::cached_fixture<Fixture>(n); }

void describe_and_classify(benchmark::State& st, DescriptorKind kind, RsdMethod method) {
  auto& f = fixture(static_cast<Index>(st.range(0)));
  VoxelLabeler<float> labeler;
  VoxelLabelParams p;
  p.rsd_method = method;
  const MlpModel& model = builtin_model(kind);
  for (auto _ : st) {
    Descriptor d;
    benchmark::DoNotOptimize(describe(labeler, make_point_span(f.pts), make_point_span(f.normals), kind, p, d));
    benchmark::DoNotOptimize(classify(model, d));
  }
  st.counters["voxels"] = labeler.size();
  st.SetItemsProcessed(st.iterations() * st.range(0));
}

void BM_grsd_pcl_classify(benchmark::State& st) { describe_and_classify(st, DescriptorKind::grsd, RsdMethod::pcl); }
void BM_grsd_exact_classify(benchmark::State& st) { describe_and_classify(st, DescriptorKind::grsd, RsdMethod::exact); }
void BM_gpcsd_classify(benchmark::State& st) { describe_and_classify(st, DescriptorKind::gpcsd, RsdMethod::exact); }

void BM_mlp(benchmark::State& st) {
  const MlpModel& model = builtin_model(DescriptorKind::gpcsd);
  Descriptor d;
  d.kind = DescriptorKind::gpcsd;
  for (int b = 0; b < kGpcsdBins; ++b) d.bins[static_cast<std::size_t>(b)] = float(b % 7);
  d.voxels = 50;
  for (auto _ : st) benchmark::DoNotOptimize(classify(model, d));
}

#define SURFGRASP_CLUSTERS ->Arg(1000)->Arg(5000)->Arg(20000)->Unit(benchmark::kMicrosecond)
BENCHMARK(BM_grsd_pcl_classify) SURFGRASP_CLUSTERS;
BENCHMARK(BM_grsd_exact_classify) SURFGRASP_CLUSTERS;
BENCHMARK(BM_gpcsd_classify) SURFGRASP_CLUSTERS;
BENCHMARK(BM_mlp)->Unit(benchmark::kNanosecond);
}  // namespace

BENCHMARK_MAIN();
