// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/grasp/planner.hpp"

#include <chrono>
#include <cmath>

namespace surfgrasp {

std::vector<Eigen::Isometry3d> GraspPlan::goals(const SceneResult& scene, std::vector<std::pair<int, int>>* owner) const {
  std::vector<Eigen::Isometry3d> out;
  if (owner) owner->clear();
  for (std::size_t k = 0; k < ranked.size() && k < scene.objects.size(); ++k) {
    if (!scene.objects[k].plausible) continue;
    for (std::size_t g = 0; g < ranked[k].size(); ++g) {
      if (!ranked[k][g].collision_free) continue;
      out.push_back(grasp_frame(ranked[k][g].grasp));
      if (owner) owner->emplace_back(static_cast<int>(k), static_cast<int>(g));
    }
  }
  return out;
}

template <class Scalar>
GraspPlan plan_grasps(const SceneResult& scene, PointSpan<Scalar> points, const SerialChain& arm,
                      const GraspPlanParams& prm) {
  const auto t0 = std::chrono::steady_clock::now();
  GraspPlan plan;
  plan.ranked.resize(scene.objects.size());
  if (scene.status != Status::ok) {
    plan.status = scene.status;
    return plan;
  }
  // The default mounting looks at the plausible objects' middle, weighted by their points.
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();
  double weight = 0.0;
  for (const SceneObject& ob : scene.objects)
    if (ob.plausible) {
      middle += double(ob.indices.size()) * ob.centroid;
      weight += double(ob.indices.size());
    }
  middle = weight > 0.0 ? Eigen::Vector3d(middle / weight) : Eigen::Vector3d::Constant(std::nan(""));
  plan.T_base_camera = prm.camera_pose ? *prm.camera_pose : default_camera_pose(scene.support.plane, middle);

  const std::vector<Index>& above_idx = scene.support.above;
  Matrix3X<Scalar> above(3, static_cast<Index>(above_idx.size()));
  for (std::size_t k = 0; k < above_idx.size(); ++k) above.col(static_cast<Index>(k)) = points.col(above_idx[k]);
  KdTree<Scalar> tree;
  if (above.cols() > 0) {
    // Built for a few hundred box queries, not millions of point queries: big leaves, no
    // Morton reordering (a quicker build; the searches hardly slower).
    KdTreeParams tp;
    tp.leaf_size = 64;
    tp.spatial_order = false;
    const Status ts = tree.build(make_point_span(above), tp);
    if (ts != Status::ok) {  // never rank without the collision test
      plan.status = ts;
      return plan;
    }
  }

  double best = -1.0;
  std::vector<Grasp> cand;
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    cand.clear();
    grasp_candidates(scene.objects[k], scene.support.plane.normal, prm.viewpoint, prm.candidates, cand);
    plan.ranked[k] = rank_grasps(cand, arm, plan.T_base_camera, scene.support.plane, make_point_span(above), tree,
                                 prm.candidates.gripper, prm.rank);
    const std::vector<RankedGrasp>& r = plan.ranked[k];
    if (!r.empty() && r[0].collision_free && r[0].kappa > best && scene.objects[k].plausible) {
      best = r[0].kappa;
      plan.selected_object = static_cast<int>(k);
      plan.selected_grasp = 0;
    }
  }
  plan.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return plan;
}

template GraspPlan plan_grasps<float>(const SceneResult&, PointSpan<float>, const SerialChain&, const GraspPlanParams&);
#if SURFGRASP_WITH_DOUBLE
template GraspPlan plan_grasps<double>(const SceneResult&, PointSpan<double>, const SerialChain&, const GraspPlanParams&);
#endif

}  // namespace surfgrasp
