// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Autonomous pick selection, the library's way: one frame in, one grasp out.
//
//   build/release/examples/autonomous_pick [cloud.pcd|cloud.ply] [--arm jaco2|ur5]
//
// Without a file it renders a simulated table top (sim/scenes.hpp, seed 1). The frame goes
// through analyze_table_top() (support plane, clusters, GRSD, MLP class, primitive fit, pose) and
// plan_grasps() (top / side / pinch candidates, gripper and arm collision checks, IK, kappa
// ranking); the example prints every object with its best grasp and then the autonomous choice
// g* = argmax kappa, in the sensor's frame and in the arm's base frame, with its joint angles.

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include <surfgrasp/scene_grasps.hpp>
#include <surfgrasp/io/cloud.hpp>
#include <surfgrasp/scene/table_top.hpp>
#include <surfgrasp/sim/scenes.hpp>

using namespace surfgrasp;

int main(int argc, char** argv) {
  std::string file, arm_name = "jaco2";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--arm") == 0 && i + 1 < argc) arm_name = argv[++i];
    else if (argv[i][0] != '-') file = argv[i];
    else {
      std::fprintf(stderr, "usage: %s [cloud.pcd|cloud.ply] [--arm jaco2|ur5]\n", argv[0]);
      return 2;
    }
  }
  SerialChain arm;
  if (!arm_by_name(arm_name.c_str(), arm)) {
    std::fprintf(stderr, "--arm: unknown arm '%s' (jaco2 or ur5)\n", arm_name.c_str());
    return 2;
  }

  // The frame: a file, or a simulated table top.
  Eigen::Matrix3Xf points;
  Index width = 0, height = 0;
  if (!file.empty()) {
    io::Cloud cloud;
    if (const io::IoResult r = io::read_cloud(file, cloud); !r) {
      std::fprintf(stderr, "%s\n", r.message.c_str());
      return 1;
    }
    points = cloud.xyz<float>();
    width = cloud.width;
    height = cloud.height;
  } else {
    sim::TableScene scene;
    if (sim::make_table_scene(1, {}, scene) != Status::ok) return 1;
    points = scene.frame.points.cast<float>();
    width = scene.frame.width;
    height = scene.frame.height;
    file = "simulated table top (seed 1)";
  }

  const SceneResult scene = analyze_table_top(make_point_span(points), width, height);
  if (scene.status != Status::ok) {
    std::fprintf(stderr, "%s: no supporting plane (%s)\n", file.c_str(), to_string(scene.status));
    return 1;
  }
  const GraspPlan plan = plan_grasps(scene, make_point_span(points), arm);
  if (plan.status != Status::ok) {
    std::fprintf(stderr, "%s: grasps: %s\n", file.c_str(), to_string(plan.status));
    return 1;
  }

  std::printf("%s: %zu objects on the plane (%.3f, %.3f, %.3f, %.3f); arm %s\n", file.c_str(), scene.objects.size(),
              scene.support.plane.normal.x(), scene.support.plane.normal.y(), scene.support.plane.normal.z(),
              scene.support.plane.d, arm.name);
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const SceneObject& o = scene.objects[k];
    const ObjectPose& p = o.pose;
    int free = 0;
    for (const RankedGrasp& g : plan.ranked[k]) free += g.collision_free;
    std::printf("  object %ld: %-8s %6zu points at (%.3f, %.3f, %.3f), %.1f x %.1f x %.1f cm%s; %zu grasps, %d collision-free",
                static_cast<long>(o.id), to_string(o.cls), o.indices.size(), p.center.x(), p.center.y(), p.center.z(),
                100 * p.dimensions.x(), 100 * p.dimensions.y(), 100 * p.dimensions.z(),
                o.plausible ? "" : " (implausible)", plan.ranked[k].size(), free);
    if (free > 0) std::printf(", best %s kappa %.3f", to_string(plan.ranked[k][0].grasp.type), plan.ranked[k][0].kappa);
    std::printf("\n");
  }
  const RankedGrasp* g = plan.selected();
  if (!g) {
    std::printf("no object can be grasped from this mounting\n");
    return 0;
  }
  const Grasp& gr = g->grasp;
  std::printf("selected: object %ld, %s grasp, opening %.1f cm, kappa %.3f over %d IK solutions\n",
              static_cast<long>(scene.objects[static_cast<std::size_t>(plan.selected_object)].id), to_string(gr.type),
              100 * gr.width, g->kappa, g->solutions);
  std::printf("  sensor frame: at (%.3f, %.3f, %.3f), approach (%.2f, %.2f, %.2f), closing (%.2f, %.2f, %.2f)\n",
              gr.position.x(), gr.position.y(), gr.position.z(), gr.approach.x(), gr.approach.y(), gr.approach.z(),
              gr.closing.x(), gr.closing.y(), gr.closing.z());
  std::printf("  pre-grasp:    (%.3f, %.3f, %.3f)\n", gr.pregrasp.x(), gr.pregrasp.y(), gr.pregrasp.z());
  std::printf("  base frame:   at (%.3f, %.3f, %.3f), orientation (w x y z) (%.3f, %.3f, %.3f, %.3f)\n",
              g->base_position.x(), g->base_position.y(), g->base_position.z(), g->base_orientation.w(),
              g->base_orientation.x(), g->base_orientation.y(), g->base_orientation.z());
  std::printf("  joints (rad):");
  for (int j = 0; j < arm.dof; ++j) std::printf(" %.3f", g->q[j]);
  std::printf("\n  timing: scene %.1f ms, grasps %.1f ms\n", scene.timing.total, plan.ms);
  return 0;
}
