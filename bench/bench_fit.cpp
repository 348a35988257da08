// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The primitive fits alone, single-threaded, on the clouds of bench/peers/fit_vs_pcl: the plane
// of PCL's mug scene (140k points, when ../shared/data is there), a simulated ball capture
// (sphere) and a simulated can with normals (cylinder). The PCL side of the same fits is
// fit_vs_pcl; this bench is for profiling and for builds without PCL.

#include <benchmark/benchmark.h>

#include <fstream>
#include <string>

#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/fit/primitives.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/sim/objects.hpp"

using namespace surfgrasp;

namespace {

const sim::ObjectCapture& capture(const char* family, std::uint64_t seed) {
  static sim::ObjectCapture ball, can;
  sim::ObjectCapture& c = std::string(family) == "ball" ? ball : can;
  if (c.cluster.cols() == 0) (void)sim::capture_object(sim::find_object_family(family), sim::View{}, seed, sim::CaptureParams{}, c);
  return c;
}

void BM_fit_sphere_ball(benchmark::State& st) {
  const sim::ObjectCapture& ball = capture("ball", 3);
  RansacParams rp;
  rp.threshold = 0.005;
  std::size_t inliers = 0;
  for (auto _ : st) {
    const SphereFit f = fit_sphere(make_point_span(ball.cluster), rp, RadiusLimits{0.02, 0.2});
    inliers = f.inliers.size();
    benchmark::DoNotOptimize(f.model.radius);
  }
  st.counters["points"] = static_cast<double>(ball.cluster.cols());
  st.counters["inliers"] = static_cast<double>(inliers);
}

void BM_fit_cylinder_can(benchmark::State& st) {
  const sim::ObjectCapture& can = capture("can", 4);
  NeighborIndex<float> tree;
  (void)tree.build(make_point_span(can.cluster));
  const Normals<float> n = estimate_normals(make_point_span(can.cluster), RadiusSearch<float>{tree, 0.02f});
  RansacParams rp;
  rp.threshold = 0.005;
  for (auto _ : st) {
    const CylinderFit f = fit_cylinder(make_point_span(can.cluster), make_point_span(n.normals), rp, RadiusLimits{0.005, 0.1});
    benchmark::DoNotOptimize(f.model.radius);
  }
  st.counters["points"] = static_cast<double>(can.cluster.cols());
}

void BM_fit_plane_mug(benchmark::State& st) {
  static Matrix3Xf pts;
  if (pts.cols() == 0) {
    io::Cloud c;
    const std::string path = std::string(SURFGRASP_SHARED_DATA_DIR) + "/table_scene_mug_stereo_textured.pcd";
    if (std::ifstream(path) && io::read_cloud(path, c)) pts = c.xyz<float>();
  }
  if (pts.cols() == 0) {
    st.SkipWithError("../shared/data absent");
    return;
  }
  RansacParams rp;
  rp.threshold = 0.01;
  for (auto _ : st) {
    const PlaneFit f = fit_plane(make_point_span(pts), rp);
    benchmark::DoNotOptimize(f.model.d);
  }
  st.counters["points"] = static_cast<double>(pts.cols());
}

}  // namespace

BENCHMARK(BM_fit_sphere_ball)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fit_cylinder_can)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fit_plane_mug)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
