// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/grasp/planner.hpp"

#include <chrono>
#include <cmath>

namespace surfgrasp {

std::vector<Eigen::Isometry3d> GraspPlan::goals(Span<const GraspTarget> targets,
                                                std::vector<std::pair<int, int>>* owner) const {
  std::vector<Eigen::Isometry3d> out;
  if (owner) owner->clear();
  for (std::size_t k = 0; k < ranked.size() && k < targets.size(); ++k) {
    if (!targets[k].selectable) continue;
    for (std::size_t g = 0; g < ranked[k].size(); ++g) {
      if (!ranked[k][g].collision_free) continue;
      out.push_back(grasp_frame(ranked[k][g].grasp));
      if (owner) owner->emplace_back(static_cast<int>(k), static_cast<int>(g));
    }
  }
  return out;
}

void reset(GraspPlan& plan, std::size_t objects, std::vector<std::vector<RankedGrasp>>& spare, Status status) {
  detail::resize_recycling(plan.ranked, objects, spare);
  for (auto& r : plan.ranked) r.clear();
  plan.T_base_camera = Eigen::Isometry3d::Identity();
  plan.selected_object = plan.selected_grasp = -1;
  plan.ms = 0.0;
  plan.status = status;
}

namespace {

// The default mounting looks at the selectable targets' middle, weighted by their points.
Eigen::Vector3d targets_middle(Span<const GraspTarget> targets) {
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();
  double weight = 0.0;
  for (const GraspTarget& t : targets)
    if (t.selectable) {
      middle += double(t.points) * t.centroid;
      weight += double(t.points);
    }
  return weight > 0.0 ? Eigen::Vector3d(middle / weight) : Eigen::Vector3d::Constant(std::nan(""));
}

// The collision test's tree over the obstacles: built for a few hundred box queries, not millions
// of point queries: big leaves, no Morton reordering, 3 cm cells (not the per-point searches' 8 mm
// or so: the queries' spheres are several centimetres across, and fewer rows build quicker; any
// edge, the same answers).
template <class Scalar>
Status build_obstacle_tree(PointSpan<Scalar> obstacles, NeighborBackend backend, NeighborIndex<Scalar>& tree) {
  if (obstacles.cols() == 0) {
    (void)tree.build(obstacles);  // empty: every query finds nothing
    return Status::ok;
  }
  NeighborIndexParams tp;
  tp.leaf_size = 64;
  tp.spatial_order = false;
  tp.cell_size = 0.03;
  tp.backend = backend;
  return tree.build(obstacles, tp);
}

}  // namespace

template <class Scalar>
void plan_grasps(Span<const GraspTarget> targets, const Plane& support, PointSpan<Scalar> obstacles,
                 const SerialChain& arm, const GraspPlanParams& prm, GraspWorkspace<Scalar>& ws, GraspPlan& plan) {
  const auto t0 = std::chrono::steady_clock::now();
  reset(plan, targets.size(), ws.spare);
  plan.T_base_camera = prm.camera_pose ? *prm.camera_pose : default_camera_pose(support, targets_middle(targets));
  const Status ts = build_obstacle_tree(obstacles, prm.tree, ws.tree);
  if (ts != Status::ok) {  // never rank without the collision test
    plan.status = ts;
    return;
  }
  double best = -1.0;
  std::vector<Grasp>& cand = ws.candidates;
  for (std::size_t k = 0; k < targets.size(); ++k) {
    cand.clear();
    if (targets[k].primitive)
      grasp_candidates(*targets[k].primitive, targets[k].id, support.normal, prm.viewpoint, prm.candidates, cand);
    rank_grasps(cand, arm, plan.T_base_camera, support, obstacles, ws.tree, prm.candidates.gripper, prm.rank, ws.near,
                plan.ranked[k]);
    const std::vector<RankedGrasp>& r = plan.ranked[k];
    if (!r.empty() && r[0].collision_free && r[0].kappa > best && targets[k].selectable) {
      best = r[0].kappa;
      plan.selected_object = static_cast<int>(k);
      plan.selected_grasp = 0;
    }
  }
  plan.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

template <class Scalar>
GraspPlan plan_grasps(Span<const GraspTarget> targets, const Plane& support, PointSpan<Scalar> obstacles,
                      const SerialChain& arm, const GraspPlanParams& prm) {
  GraspWorkspace<Scalar> ws;
  GraspPlan plan;
  plan_grasps(targets, support, obstacles, arm, prm, ws, plan);
  return plan;
}

#define SURFGRASP_INSTANTIATE_PLAN(S)                                                                         \
  template GraspPlan plan_grasps<S>(Span<const GraspTarget>, const Plane&, PointSpan<S>, const SerialChain&,   \
                                    const GraspPlanParams&);                                                  \
  template void plan_grasps<S>(Span<const GraspTarget>, const Plane&, PointSpan<S>, const SerialChain&,        \
                               const GraspPlanParams&, GraspWorkspace<S>&, GraspPlan&);
SURFGRASP_INSTANTIATE_PLAN(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_INSTANTIATE_PLAN(double)
#endif
#undef SURFGRASP_INSTANTIATE_PLAN

}  // namespace surfgrasp
