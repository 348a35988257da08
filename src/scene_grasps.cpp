// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/scene_grasps.hpp"

namespace surfgrasp {

std::optional<Primitive> primitive_of(const SceneObject& o) {
  if (o.fit_status != Status::ok) return std::nullopt;
  switch (o.cls) {
    case PrimitiveClass::box: return Primitive(o.box);
    case PrimitiveClass::cylinder: return Primitive(o.cylinder);
    case PrimitiveClass::sphere: return Primitive(o.sphere);
  }
  return std::nullopt;
}

void grasp_targets(const SceneResult& scene, std::vector<GraspTarget>& out) {
  out.resize(scene.objects.size());
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const SceneObject& o = scene.objects[k];
    GraspTarget& t = out[k];
    t.id = o.id;
    t.primitive = primitive_of(o);
    t.centroid = o.centroid;
    t.points = static_cast<Index>(o.indices.size());
    t.selectable = o.plausible;
  }
}

std::vector<GraspTarget> grasp_targets(const SceneResult& scene) {
  std::vector<GraspTarget> out;
  grasp_targets(scene, out);
  return out;
}

template <class Scalar>
void plan_grasps(const SceneResult& scene, PointSpan<Scalar> points, const SerialChain& arm,
                 const GraspPlanParams& params, GraspWorkspace<Scalar>& ws, GraspPlan& plan) {
  if (scene.status != Status::ok) {
    reset(plan, scene.objects.size(), ws.spare, scene.status);
    return;
  }
  grasp_targets(scene, ws.targets);
  const std::vector<Index>& above = scene.support.above;
  ws.above.resize(above.size());
  for (std::size_t k = 0; k < above.size(); ++k) ws.above[k] = points.col(above[k]);
  plan_grasps(Span<const GraspTarget>(ws.targets), scene.support.plane, make_point_span(ws.above), arm, params, ws,
              plan);
}

template <class Scalar>
GraspPlan plan_grasps(const SceneResult& scene, PointSpan<Scalar> points, const SerialChain& arm,
                      const GraspPlanParams& params) {
  GraspWorkspace<Scalar> ws;
  GraspPlan plan;
  plan_grasps(scene, points, arm, params, ws, plan);
  return plan;
}

std::vector<Eigen::Isometry3d> grasp_goals(const GraspPlan& plan, const SceneResult& scene,
                                           std::vector<std::pair<int, int>>* owner) {
  std::vector<GraspTarget> targets;
  grasp_targets(scene, targets);
  return plan.goals(Span<const GraspTarget>(targets), owner);
}

#define SURFGRASP_INSTANTIATE_SCENE_PLAN(S)                                                                       \
  template GraspPlan plan_grasps<S>(const SceneResult&, PointSpan<S>, const SerialChain&, const GraspPlanParams&); \
  template void plan_grasps<S>(const SceneResult&, PointSpan<S>, const SerialChain&, const GraspPlanParams&,       \
                               GraspWorkspace<S>&, GraspPlan&);
SURFGRASP_INSTANTIATE_SCENE_PLAN(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_INSTANTIATE_SCENE_PLAN(double)
#endif
#undef SURFGRASP_INSTANTIATE_SCENE_PLAN

}  // namespace surfgrasp
