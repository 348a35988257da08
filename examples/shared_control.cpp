// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Shared-control replay: an operator steers the gripper towards one object, changes their mind
// half-way and goes for another; the intent filter says, pose by pose, which grasp it believes
// the operator wants, beside the paper's nearest-and-aligned rule.
//
//   build/release/examples/shared_control [seed (default 3)] [--csv trajectory.csv]
//
// The scene is a simulated table top (sim/scenes.hpp); its grasps come from analyze_table_top()
// and plan_grasps(). The operator's path is synthetic: from a pose 25 cm above the objects'
// middle, pointing down, towards the first object's best grasp, then (after 40 % of the way)
// towards another object's, with 2 mm of hand tremor per step and the orientation turning
// gradually. `--csv` writes the path as `surfgrasp intent` reads it (t,x,y,z,qw,qx,qy,qz, sensor
// frame) so the command can replay it on the same scene saved by `surfgrasp render --scene`.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <surfgrasp/grasp/intent.hpp>
#include <surfgrasp/scene_grasps.hpp>
#include <surfgrasp/scene/table_top.hpp>
#include <surfgrasp/sim/random.hpp>
#include <surfgrasp/sim/scenes.hpp>

using namespace surfgrasp;

int main(int argc, char** argv) {
  std::uint64_t seed = 3;
  const char* csv = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--csv") == 0 && i + 1 < argc) csv = argv[++i];
    else seed = std::strtoull(argv[i], nullptr, 10);
  }
  sim::TableScene sim_scene;
  if (sim::make_table_scene(seed, {}, sim_scene) != Status::ok) return 1;
  const Eigen::Matrix3Xf points = sim_scene.frame.points.cast<float>();
  const SceneResult scene = analyze_table_top(make_point_span(points), sim_scene.frame.width, sim_scene.frame.height);
  const GraspPlan plan = plan_grasps(scene, make_point_span(points), jaco2_arm());
  std::vector<std::pair<int, int>> owner;
  const std::vector<Eigen::Isometry3d> goals = grasp_goals(plan, scene, &owner);
  // The two targets: the best grasps of the two objects with the most collision-free grasps.
  int first = -1, second = -1;
  for (std::size_t k = 0; k < plan.ranked.size(); ++k) {
    if (!scene.objects[k].plausible || plan.ranked[k].empty() || !plan.ranked[k][0].collision_free) continue;
    if (first < 0) first = static_cast<int>(k);
    else if (second < 0) second = static_cast<int>(k);
  }
  if (second < 0) {
    std::fprintf(stderr, "scene %llu: fewer than two graspable objects\n", static_cast<unsigned long long>(seed));
    return 1;
  }
  const auto goal_of = [&](int object) {  // the index in `goals` of an object's best grasp
    for (std::size_t g = 0; g < owner.size(); ++g)
      if (owner[g].first == object && owner[g].second == 0) return static_cast<Index>(g);
    return Index{-1};
  };
  const Index ga = goal_of(first), gb = goal_of(second);
  const Eigen::Vector3d up = scene.support.plane.normal;
  const Eigen::Vector3d middle = 0.5 * (goals[static_cast<std::size_t>(ga)].translation() +
                                        goals[static_cast<std::size_t>(gb)].translation());
  // Start: 25 cm above the middle, approach pointing down at the table.
  Eigen::Isometry3d start = Eigen::Isometry3d::Identity();
  {
    const Eigen::Vector3d z = -up;
    const Eigen::Vector3d x = z.unitOrthogonal();
    start.linear().col(0) = x;
    start.linear().col(1) = z.cross(x);
    start.linear().col(2) = z;
    start.translation() = middle + 0.25 * up;
  }
  std::printf("scene %llu: %zu objects, %zu goals (collision-free grasps); the operator goes for object %d, then %d\n",
              static_cast<unsigned long long>(seed), scene.objects.size(), goals.size(), first, second);

  // The path: 5 mm steps (30 Hz: 15 cm/s), tremor 2 mm, switching after 40 % of the first leg.
  sim::Rng rng(seed);
  IntentFilter filter(goals);
  std::vector<Eigen::Isometry3d> path;
  Eigen::Isometry3d ee = start;
  const double step = 0.005;
  const Eigen::Isometry3d& A = goals[static_cast<std::size_t>(ga)];
  const Eigen::Isometry3d& B = goals[static_cast<std::size_t>(gb)];
  const double leg_a = (A.translation() - start.translation()).norm();
  int switch_step = -1;
  for (int s = 0; s < 400; ++s) {
    const bool to_b = (start.translation() - ee.translation()).norm() > 0.4 * leg_a || switch_step >= 0;
    if (to_b && switch_step < 0) switch_step = s;
    const Eigen::Isometry3d& target = to_b ? B : A;
    const Eigen::Vector3d d = target.translation() - ee.translation();
    if (d.norm() < step) break;
    ee.translation() += step * d.normalized() +
                        0.002 * Eigen::Vector3d(rng.gaussian(), rng.gaussian(), rng.gaussian());
    // Turn a tenth of the remaining rotation per step.
    const Eigen::Quaterniond q0(ee.linear()), q1(target.linear());
    ee.linear() = q0.slerp(0.1, q1).normalized().toRotationMatrix();
    path.push_back(ee);
  }

  std::printf("%5s %9s %11s %10s %11s\n", "step", "filter", "confidence", "nearest", "(object)");
  int filter_on_b = -1, nearest_on_b = -1, filter_changes = 0, nearest_changes = 0;
  Index last_goal = -1, last_nearest = -1;
  for (std::size_t s = 0; s < path.size(); ++s) {
    const IntentFilter::Estimate e = filter.update(path[s]);
    const int fo = e.goal >= 0 ? owner[static_cast<std::size_t>(e.goal)].first : -1;
    const int no = e.nearest >= 0 ? owner[static_cast<std::size_t>(e.nearest)].first : -1;
    if (last_goal >= 0 && fo != owner[static_cast<std::size_t>(last_goal)].first) ++filter_changes;
    if (last_nearest >= 0 && no != owner[static_cast<std::size_t>(last_nearest)].first) ++nearest_changes;
    last_goal = e.goal;
    last_nearest = e.nearest;
    if (static_cast<int>(s) >= switch_step && fo == second && filter_on_b < 0) filter_on_b = static_cast<int>(s);
    if (static_cast<int>(s) >= switch_step && no == second && nearest_on_b < 0) nearest_on_b = static_cast<int>(s);
    if (s % 10 == 0 || s + 1 == path.size() || static_cast<int>(s) == switch_step)
      std::printf("%5zu %9d %11.2f %10d %s\n", s, fo, e.confidence, no,
                  static_cast<int>(s) == switch_step ? "  <- the operator turns to the second object" : "");
  }
  std::printf("steps %zu; the operator turned at step %d; the filter followed after %d steps, the nearest rule after %d;\n"
              "object changes: filter %d, nearest rule %d\n",
              path.size(), switch_step, filter_on_b < 0 ? -1 : filter_on_b - switch_step,
              nearest_on_b < 0 ? -1 : nearest_on_b - switch_step, filter_changes, nearest_changes);

  if (csv) {
    std::FILE* f = std::fopen(csv, "w");
    if (!f) {
      std::fprintf(stderr, "%s: cannot write\n", csv);
      return 1;
    }
    std::fprintf(f, "t,x,y,z,qw,qx,qy,qz\n");
    for (std::size_t s = 0; s < path.size(); ++s) {
      const Eigen::Quaterniond q(path[s].linear());
      const Eigen::Vector3d p = path[s].translation();
      std::fprintf(f, "%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n", double(s) / 30.0, p.x(), p.y(), p.z(), q.w(), q.x(),
                   q.y(), q.z());
    }
    std::fclose(f);
  }
  return 0;
}
