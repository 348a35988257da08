// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Grasps for an analysed table top: the bridge from scene/ (SceneResult) to grasp/ (GraspTarget).
/// grasp/ plans from primitives and knows nothing of scenes; this header hands a scene's objects
/// over, one target per object, in order, so that GraspPlan::ranked[k] is objects[k]'s.

#include <optional>
#include <utility>
#include <vector>

#include "surfgrasp/grasp/planner.hpp"
#include "surfgrasp/scene/table_top.hpp"

namespace surfgrasp {

/// The primitive the scene fitted for `object` (its class's), or none when its fit failed.
std::optional<Primitive> primitive_of(const SceneObject& object);

/// One target per object of `scene`, in order: its primitive, centroid and point count, selectable
/// when its fit is plausible. `out` keeps its capacity.
void grasp_targets(const SceneResult& scene, std::vector<GraspTarget>& out);
std::vector<GraspTarget> grasp_targets(const SceneResult& scene);

/// Candidates, checks and ranking for every object of `scene`, analysed from `points` (the same
/// frame analyze_table_top saw): the targets of grasp_targets, on the scene's support, among the
/// points standing on it. A scene without a support gives its status and no grasps.
template <class Scalar>
GraspPlan plan_grasps(const SceneResult& scene, PointSpan<Scalar> points, const SerialChain& arm,
                      const GraspPlanParams& params = {});

/// The same plan into `plan`, with the memory (the targets and the obstacles too) in `ws`.
template <class Scalar>
void plan_grasps(const SceneResult& scene, PointSpan<Scalar> points, const SerialChain& arm,
                 const GraspPlanParams& params, GraspWorkspace<Scalar>& ws, GraspPlan& plan);

/// GraspPlan::goals for the plan of `scene`: every collision-free grasp of every plausible object.
std::vector<Eigen::Isometry3d> grasp_goals(const GraspPlan& plan, const SceneResult& scene,
                                           std::vector<std::pair<int, int>>* owner = nullptr);

}  // namespace surfgrasp
