// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// How often the grasp stage finds a grasp: over N simulated table tops (and the real frames of
// ../shared/data given on the command line), for each arm at its default mounting, the objects
// that have at least one collision-free reachable grasp, the candidates per object, how many are
// collision-free, whether the selected grasp's IK solution really reaches it, and the stage's
// time per scene. Prints Markdown rows (docs/grasps.md quotes them).
//
//   build/release/examples/grasp_survey [scenes (default 40)] [seed (default 1)] [all] [meshes=DIR] [cloud.pcd ...]
// (all: scenes of every family; meshes=DIR: half the objects from the scanned catalogue DIR,
// ../shared/meshes/gso: Google Scanned Objects, CC BY 4.0)

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <surfgrasp/scene_grasps.hpp>
#include <surfgrasp/io/cloud.hpp>
#include <surfgrasp/scene/table_top.hpp>
#include <surfgrasp/sim/scenes.hpp>

using namespace surfgrasp;

namespace {

struct Tally {
  int scenes = 0, objects = 0, graspable = 0, selected = 0, selected_reaches = 0;
  // Why an object has none: too wide (no candidate: wider than the gripper every way; or a
  // standing cylinder wider than it opens, whose only candidate is a rim pinch), every gripper
  // collides, no gripper-free grasp is reachable, every reachable one puts a link on the table.
  int too_wide = 0, gripper_collides = 0, out_of_reach = 0, links_hit_table = 0;
  long candidates = 0, free = 0;
  std::vector<double> ms;
};

// Whether the gripper cannot close across the object any way: no candidate, or only rim pinches
// (which need a hollow object) on a cylinder wider than the gripper opens.
bool too_wide(const SceneObject& o, const std::vector<RankedGrasp>& ranked) {
  const GripperModel gripper;
  bool pinches_only = true;
  for (const RankedGrasp& g : ranked) pinches_only = pinches_only && g.grasp.type == GraspType::pinch;
  return ranked.empty() ||
         (pinches_only && o.cls == PrimitiveClass::cylinder && 2.0 * o.cylinder.radius + gripper.clearance > gripper.max_width);
}

// Whether the gripper at g clears the table (the scene's points aside).
bool gripper_free_of_table(const Grasp& g, const SceneResult& scene) {
  const NeighborIndex<float> no_points;
  const Eigen::Matrix3Xf none(3, 0);
  return gripper_free(g, GripperModel{}, make_point_span(none), no_points, scene.support.plane);
}

void add(Tally& t, const SceneResult& scene, const Eigen::Matrix3Xf& pts, const SerialChain& arm) {
  const GraspPlan plan = plan_grasps(scene, make_point_span(pts), arm);
  ++t.scenes;
  t.ms.push_back(plan.ms);
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    if (!scene.objects[k].plausible) continue;
    ++t.objects;
    bool any = false, gripper_free = false, reachable = false;
    for (const RankedGrasp& g : plan.ranked[k]) {
      ++t.candidates;
      t.free += g.collision_free;
      any = any || (g.collision_free && g.reachable);
      gripper_free = gripper_free || g.gripper_free;
      reachable = reachable || (g.gripper_free && g.reachable);
    }
    t.graspable += any;
    if (!any && std::getenv("GRASP_SURVEY_WHY")) {
      const SceneObject& o = scene.objects[k];
      std::fprintf(stderr, "%s: %s %s, %zu candidates: %s\n", arm.name, to_string(o.cls),
                   o.cls == PrimitiveClass::box ? (std::to_string(o.box.extents(0)) + " x " + std::to_string(o.box.extents(1)) + " x " + std::to_string(o.box.extents(2))).c_str()
                   : o.cls == PrimitiveClass::cylinder ? ("r " + std::to_string(o.cylinder.radius) + " h " + std::to_string(o.cylinder.height)).c_str()
                   : ("r " + std::to_string(o.sphere.radius)).c_str(),
                   plan.ranked[k].size(), too_wide(scene.objects[k], plan.ranked[k]) ? "too wide for the gripper" : !gripper_free ? "gripper collides" : !reachable ? "out of reach" : "links on the table");
      // Each candidate: its type, and what its gripper meets (the table, or the scene's points).
      for (const RankedGrasp& g : plan.ranked[k])
        std::fprintf(stderr, "  %s width %.3f at (%.3f %.3f %.3f): %s%s\n", to_string(g.grasp.type), g.grasp.width,
                     g.grasp.position.x(), g.grasp.position.y(), g.grasp.position.z(),
                     g.gripper_free ? "gripper free" : gripper_free_of_table(g.grasp, scene) ? "meets points" : "meets the table",
                     g.gripper_free && !g.reachable ? (", out of reach, " + std::to_string(g.base_position.norm()) + " m from the base").c_str() : "");
    }
    if (!any) {
      if (too_wide(scene.objects[k], plan.ranked[k])) ++t.too_wide;
      else if (!gripper_free) ++t.gripper_collides;
      else if (!reachable) ++t.out_of_reach;
      else ++t.links_hit_table;
    }
  }
  if (const RankedGrasp* g = plan.selected()) {
    ++t.selected;
    // The chosen joint angles put the gripper on the grasp (base frame), to IK's tolerance.
    SerialChain with_gripper = arm;
    with_gripper.tool = arm.tool * Eigen::Translation3d(0.0, 0.0, gripper_tool_length(GripperModel{}));
    const Eigen::Isometry3d T = forward_kinematics(with_gripper, g->q);
    t.selected_reaches += (T.translation() - g->base_position).norm() < 1e-3;
  }
}

void print(const char* what, const char* arm, const Tally& t) {
  std::vector<double> ms = t.ms;
  std::sort(ms.begin(), ms.end());
  const double med = ms.empty() ? 0.0 : ms[ms.size() / 2], mx = ms.empty() ? 0.0 : ms.back();
  const int fit = t.objects - t.too_wide;
  std::printf("| %s | %s | %d | %d | %d (%.0f %%; %.0f %% of the %d that fit the gripper) | %d / %d / %d / %d | %.1f | %.1f | %d / %d | %.1f / %.1f |\n", what, arm,
              t.scenes, t.objects, t.graspable, t.objects ? 100.0 * t.graspable / t.objects : 0.0,
              fit ? 100.0 * t.graspable / fit : 0.0, fit, t.too_wide,
              t.gripper_collides, t.out_of_reach, t.links_hit_table, t.objects ? double(t.candidates) / t.objects : 0.0,
              t.objects ? double(t.free) / t.objects : 0.0, t.selected_reaches, t.selected, med, mx);
}

}  // namespace

int main(int argc, char** argv) {
  const int scenes = argc > 1 ? std::atoi(argv[1]) : 40;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  const SerialChain arms[2] = {jaco2_arm(), ur5_arm()};
  Tally sim_t[2], real_t[2];
  sim::TableSceneParams sp;
  std::vector<const char*> files;
  for (int i = 3; i < argc; ++i) {
    if (std::strcmp(argv[i], "all") == 0) {
      for (const auto& f : sim::object_families()) sp.families.emplace_back(f.name);
    } else if (std::strncmp(argv[i], "meshes=", 7) == 0) {
      if (const io::IoResult r = sim::load_scene_meshes(argv[i] + 7, /*with_other=*/true, sp.meshes); !r) {
        std::fprintf(stderr, "%s\n", r.message.c_str());
        return 1;
      }
    } else {
      files.push_back(argv[i]);
    }
  }
  for (int s = 0; s < scenes; ++s) {
    sim::TableScene scene;
    if (sim::make_table_scene(seed + static_cast<std::uint64_t>(s), sp, scene) != Status::ok) continue;
    const Eigen::Matrix3Xf pts = scene.frame.points.cast<float>();
    const SceneResult r = analyze_table_top(make_point_span(pts), scene.frame.width, scene.frame.height);
    if (r.status != Status::ok) continue;
    for (int a = 0; a < 2; ++a) add(sim_t[a], r, pts, arms[a]);
  }
  for (const char* file : files) {
    io::Cloud c;
    if (const io::IoResult res = io::read_cloud(file, c); !res) {
      std::fprintf(stderr, "%s\n", res.message.c_str());
      return 1;
    }
    const Eigen::Matrix3Xf pts = c.xyz<float>();
    const SceneResult r = analyze_table_top(make_point_span(pts), c.width, c.height);
    if (r.status != Status::ok) continue;
    for (int a = 0; a < 2; ++a) add(real_t[a], r, pts, arms[a]);
  }
  std::printf("| frames | arm | scenes | objects | with a collision-free reachable grasp | without: too wide for the gripper / gripper "
              "collides / out of reach / links on the table | candidates / object | collision-free / object | "
              "selected that reach / selected | ms per scene (median / max) |\n");
  std::printf("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
  for (int a = 0; a < 2; ++a) print("simulated", arms[a].name, sim_t[a]);
  if (!files.empty())
    for (int a = 0; a < 2; ++a) print("real (files given)", arms[a].name, real_t[a]);
  return 0;
}
