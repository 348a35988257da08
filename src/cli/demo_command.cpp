// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// `surfgrasp demo`: the whole chain on a built-in simulated table top. The simulated Kinect
// renders the scene in-process; one Pipeline finds the table, the objects, their classes,
// primitives and poses, ranks the grasps for the arm and picks one. Prints a
// readable summary (with the simulator's truth beside each object) and writes the picture.

#include <cmath>
#include <cstdio>
#include <string>

#include "commands.hpp"
#include "scene_picture.hpp"
#include "surfgrasp/pipeline.hpp"
#include "surfgrasp/scene_ply.hpp"
#include "surfgrasp/sim/scenes.hpp"
#include "util.hpp"

namespace surfgrasp::cli {
namespace {

std::string primitive_text(const SceneObject& o) {
  char buf[160];
  switch (o.cls) {
    case PrimitiveClass::sphere:
      std::snprintf(buf, sizeof buf, "sphere r %.1f mm", 1000 * o.sphere.radius);
      break;
    case PrimitiveClass::cylinder:
      std::snprintf(buf, sizeof buf, "cylinder r %.1f mm, h %.1f cm", 1000 * o.cylinder.radius, 100 * o.cylinder.height);
      break;
    case PrimitiveClass::box:
      std::snprintf(buf, sizeof buf, "box %.1f x %.1f x %.1f cm", 100 * o.box.extents.x(), 100 * o.box.extents.y(),
                    100 * o.box.extents.z());
      break;
  }
  return buf;
}

}  // namespace

int run_demo(const DemoOptions& o) {
  SerialChain arm;
  if (!arm_by_name(o.arm.c_str(), arm)) throw CommandError{"--arm: unknown arm '" + o.arm + "'"};
  const auto t_render = Clock::now();
  sim::TableScene sim_scene;
  check(sim::make_table_scene(o.seed, {}, sim_scene), "the built-in scene (seed " + std::to_string(o.seed) + ")");
  const double render_ms = ms_since(t_render);
  const Matrix3Xf pts = sim_scene.frame.points.cast<float>();
  PipelineParams params;
  params.scene.execution = Execution::parallel(o.threads);
  Pipeline<float> pipeline(arm, params);
  const Status ps = pipeline.process(make_point_span(pts), sim_scene.frame.width, sim_scene.frame.height);
  const SceneResult& scene = pipeline.scene();
  const GraspPlan& plan = pipeline.plan();
  if (scene.status != Status::ok) throw CommandError{"the built-in scene: no supporting plane (" + std::string(to_string(scene.status)) + ")"};
  check(ps, "the built-in scene: grasps");

  const Eigen::Isometry3d T_cw = sim_scene.T_world_camera.inverse();
  std::printf("surfgrasp demo: a simulated Kinect v1 frame (%ldx%ld, seed %llu) of a table with %zu objects\n",
              static_cast<long>(sim_scene.frame.width), static_cast<long>(sim_scene.frame.height),
              static_cast<unsigned long long>(o.seed), sim_scene.objects.size());
  const Plane& pl = scene.support.plane;
  std::printf("table: n (%.3f, %.3f, %.3f), d %.3f m, %zu points; %zu points stand on it\n", pl.normal.x(), pl.normal.y(),
              pl.normal.z(), pl.d, scene.support.inliers.size(), scene.support.above.size());
  std::printf("objects (largest first; truth from the simulator):\n");
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const SceneObject& ob = scene.objects[k];
    const int t = static_cast<int>(sim::match_truth(sim_scene, ob.indices).object);
    std::printf("  #%ld %6zu points  %-8s (MLP %.2f)  %-34s", static_cast<long>(ob.id), ob.indices.size(), to_string(ob.cls),
                ob.classification.status == Status::ok
                    ? ob.classification.scores[static_cast<std::size_t>(ob.classification.cls)]
                    : 0.0f,
                primitive_text(ob).c_str());
    if (t >= 0) {
      const sim::ObjectTruth& tr = sim_scene.objects[static_cast<std::size_t>(t)];
      std::printf("  truth: %s %s, centre off by %.1f mm",
                  sim::object_families()[static_cast<std::size_t>(tr.family)].name, to_string(tr.cls),
                  1000 * ((T_cw * tr.center) - ob.pose.center).norm());
    }
    if (!ob.plausible) std::printf("  (implausible)");
    int free = 0;
    for (const RankedGrasp& g : plan.ranked[k]) free += g.collision_free;
    std::printf("\n      grasps: %zu candidates, %d collision-free", plan.ranked[k].size(), free);
    if (free > 0) std::printf(", best %s (kappa %.3f)", to_string(plan.ranked[k][0].grasp.type), plan.ranked[k][0].kappa);
    std::printf("\n");
  }
  if (const RankedGrasp* g = plan.selected()) {
    std::printf("selected for the %s: object #%ld, %s grasp, opening %.1f cm, kappa %.3f; in the arm's base frame at "
                "(%.3f, %.3f, %.3f) m\n",
                arm.name, static_cast<long>(scene.objects[static_cast<std::size_t>(plan.selected_object)].id),
                to_string(g->grasp.type), 100 * g->grasp.width, g->kappa, g->base_position.x(), g->base_position.y(),
                g->base_position.z());
  } else {
    std::printf("selected: none (no object can be grasped from the default mounting)\n");
  }
  const PipelineTiming& tm = pipeline.timing();
  const std::string threads =
      o.threads == 1 ? std::string("single-threaded")
                     : "each object's normals on " +
                           std::to_string(detail::thread_count(params.scene.execution, Index(1) << 30)) + " threads";
  std::printf("time (ms, %s): render %.1f | support plane %.1f, clusters %.1f, features %.1f, classify %.2f, "
              "fit %.1f, grasps %.1f | the pipeline %.1f\n",
              threads.c_str(), render_ms, tm.scene.support_plane, tm.scene.clusters, tm.scene.features, tm.scene.classify, tm.scene.fit,
              tm.grasps, tm.total);
  if (!o.png.empty()) {
    write_scene_png(o.png, pts, {}, scene, plan.ranked, plan.selected_object, "surfgrasp demo (seed " + std::to_string(o.seed) + ")");
    std::printf("picture: %s\n", o.png.c_str());
  }
  if (!o.ply.empty()) {
    if (const io::IoResult w = write_ply_mesh(o.ply, scene_mesh(make_point_span(pts), scene, plan)); !w)
      throw CommandError{w.message};
    std::printf("3-D scene: %s\n", o.ply.c_str());
  }
  return 0;
}

}  // namespace surfgrasp::cli
