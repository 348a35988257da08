// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The grasp stage, single-threaded: candidates + gripper collision test + IK + kappa ranking for a
// whole scene (plan_grasps) and per object (BM_rank_object), on simulated table tops (seeds 1-3, JACO2 and UR5)
// and on PCL's mug scene when ../shared/data is there; the pieces alone (IK of one pose, the
// Jacobian's kappa); and one intent-filter update per end-effector pose over a scene's goals.
// Targets (issue 5): a scene's grasps in < 10 ms, an intent update in < 50 us.

#include <benchmark/benchmark.h>

#include <fstream>
#include <memory>
#include <string>

#include "surfgrasp/grasp/intent.hpp"
#include "surfgrasp/scene_grasps.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/scene/table_top.hpp"
#include "surfgrasp/sim/random.hpp"
#include "surfgrasp/sim/scenes.hpp"

using namespace surfgrasp;

namespace {

// An analysed frame, kept for the process.
struct Frame {
  Matrix3Xf points;
  SceneResult scene;
  bool ok = false;
};

Frame make_sim(std::uint64_t seed) {
  Frame f;
  sim::TableScene s;
  if (sim::make_table_scene(seed, {}, s) != Status::ok) return f;
  f.points = s.frame.points.cast<float>();
  f.scene = analyze_table_top(make_point_span(f.points), s.frame.width, s.frame.height);
  f.ok = f.scene.status == Status::ok;
  return f;
}

Frame make_mug() {
  Frame f;
  const std::string path = std::string(SURFGRASP_SHARED_DATA_DIR) + "/table_scene_mug_stereo_textured.pcd";
  io::Cloud c;
  if (!std::ifstream(path) || !io::read_cloud(path, c)) return f;
  f.points = c.xyz<float>();
  f.scene = analyze_table_top(make_point_span(f.points), c.width, c.height);
  f.ok = f.scene.status == Status::ok;
  return f;
}

const Frame& frame(int which) {  // 0: the mug scene; 1..3: simulated seeds
  static std::unique_ptr<Frame> cache[4];
  auto& f = cache[which];
  if (!f) f = std::make_unique<Frame>(which == 0 ? make_mug() : make_sim(static_cast<std::uint64_t>(which)));
  return *f;
}

void plan(benchmark::State& st, const SerialChain& arm) {
  const Frame& f = frame(static_cast<int>(st.range(0)));
  if (!f.ok) {
    st.SkipWithError("no frame (../shared/data absent?)");
    return;
  }
  std::size_t grasps = 0, free = 0;
  for (auto _ : st) {
    const GraspPlan p = plan_grasps(f.scene, make_point_span(f.points), arm);
    benchmark::DoNotOptimize(p.selected_object);
    grasps = free = 0;
    for (const auto& r : p.ranked)
      for (const RankedGrasp& g : r) {
        ++grasps;
        free += g.collision_free;
      }
  }
  st.counters["objects"] = static_cast<double>(f.scene.objects.size());
  st.counters["grasps"] = static_cast<double>(grasps);
  st.counters["free"] = static_cast<double>(free);
  st.counters["above_pts"] = static_cast<double>(f.scene.support.above.size());
}

void BM_plan_grasps_jaco2(benchmark::State& st) { plan(st, jaco2_arm()); }
void BM_plan_grasps_ur5(benchmark::State& st) { plan(st, ur5_arm()); }

// One object's share: candidates, gripper tests, IK and ranking (the scene's tree and mounting
// made once, outside the timing). Simulated scene 2, object st.range(0).
void BM_rank_object_jaco2(benchmark::State& st) {
  const Frame& f = frame(2);
  const auto k = static_cast<std::size_t>(st.range(0));
  if (!f.ok || k >= f.scene.objects.size()) {
    st.SkipWithError("no such object");
    return;
  }
  const SceneResult& sc = f.scene;
  const SerialChain arm = jaco2_arm();
  const GraspPlan whole = plan_grasps(sc, make_point_span(f.points), arm);  // for T_base_camera
  Matrix3Xf above(3, static_cast<Index>(sc.support.above.size()));
  for (std::size_t i = 0; i < sc.support.above.size(); ++i) above.col(static_cast<Index>(i)) = f.points.col(sc.support.above[i]);
  NeighborIndex<float> tree;
  NeighborIndexParams tp;
  tp.leaf_size = 64;
  tp.spatial_order = false;
  (void)tree.build(make_point_span(above), tp);
  const GraspParams gp;
  std::vector<Grasp> cand;
  std::size_t n = 0;
  for (auto _ : st) {
    cand.clear();
    if (const auto prim = primitive_of(sc.objects[k]))
      grasp_candidates(*prim, sc.objects[k].id, sc.support.plane.normal, Eigen::Vector3d::Zero(), gp, cand);
    const std::vector<RankedGrasp> r =
        rank_grasps(cand, arm, whole.T_base_camera, sc.support.plane, make_point_span(above), tree, gp.gripper);
    n = r.size();
    benchmark::DoNotOptimize(r.data());
  }
  st.counters["candidates"] = static_cast<double>(n);
  st.SetLabel(to_string(sc.objects[k].cls));
}

void BM_ik_jaco2(benchmark::State& st) {
  const SerialChain arm = jaco2_arm();
  JointVector q(arm.dof);
  q << 0.3, 2.9, 1.3, -2.1, 1.4, 0.2;
  const Eigen::Isometry3d target = forward_kinematics(arm, q);
  JointVector seed(arm.dof);
  seed << 0.0, 2.6, 1.6, -1.6, 1.6, 0.0;
  int iterations = 0;
  for (auto _ : st) {
    const IkResult r = inverse_kinematics(arm, target, seed);
    iterations = r.iterations;
    benchmark::DoNotOptimize(r.q.data());
  }
  st.counters["ik_iterations"] = iterations;
}

void BM_kappa_jaco2(benchmark::State& st) {
  const SerialChain arm = jaco2_arm();
  JointVector q(arm.dof);
  q << 0.3, 2.9, 1.3, -2.1, 1.4, 0.2;
  for (auto _ : st) benchmark::DoNotOptimize(manipulability(geometric_jacobian(arm, q), arm.reach));
}

void BM_intent_update(benchmark::State& st) {
  const Frame& f = frame(1);
  if (!f.ok) {
    st.SkipWithError("no scene");
    return;
  }
  const GraspPlan p = plan_grasps(f.scene, make_point_span(f.points), jaco2_arm());
  const std::vector<Eigen::Isometry3d> goals = grasp_goals(p, f.scene);
  IntentFilter filter(goals);
  // A wandering end effector 20 cm above the first goal.
  sim::Rng rng(5);
  std::vector<Eigen::Isometry3d> poses(256, goals.empty() ? Eigen::Isometry3d::Identity() : goals.front());
  for (auto& T : poses) T.translation() += Eigen::Vector3d(0.0, -0.2, 0.0) + 0.05 * Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian());
  std::size_t k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(filter.update(poses[k]).goal);
    k = (k + 1) & 255u;
  }
  st.counters["goals"] = static_cast<double>(goals.size());
}

}  // namespace

BENCHMARK(BM_plan_grasps_jaco2)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_plan_grasps_ur5)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_rank_object_jaco2)->DenseRange(0, 5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ik_jaco2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_kappa_jaco2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_intent_update)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
