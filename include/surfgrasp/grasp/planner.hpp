// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// The grasp stage of a whole scene (Jain & Argall, Sec. V-B and V-C; docs/grasps.md): for every
/// object of an analysed table top, its candidates (grasp_candidates), checked and ranked for the
/// arm (rank_grasps), and the autonomous choice g* = the collision-free, reachable grasp of highest
/// kappa over all plausible objects.
///
/// The points the gripper must avoid are the frame's points standing on the support plane
/// (SupportPlane::above). The arm's base sees the sensor at `camera_pose` when it is given, else
/// at the arm's default mounting (default_camera_pose: on the table, 0.5 m short of the objects).

#include <optional>
#include <vector>

#include "surfgrasp/grasp/candidates.hpp"
#include "surfgrasp/grasp/kinematics.hpp"
#include "surfgrasp/grasp/ranking.hpp"

namespace surfgrasp {

/// One object to plan grasps for: its fitted primitive (none: it gets no grasps), where it is, and
/// whether the autonomous choice and the shared-control goals may take it.
struct GraspTarget {
  Index id = 0;                          ///< copied into its grasps (Grasp::object)
  std::optional<Primitive> primitive{};  ///< a standing cylinder spans from the table to its top
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< the default camera pose aims at the targets' middle
  Index points = 0;                      ///< ... weighted by these
  bool selectable = true;                ///< false: ranked, but never chosen (an implausible fit)
};

struct GraspPlanParams {
  GraspParams candidates{};
  RankParams rank{};
  /// The sensor's pose in the arm's base frame (T_base_camera); empty: the default mounting.
  std::optional<Eigen::Isometry3d> camera_pose{};
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();  ///< the sensor in the cloud's frame
  /// The collision test's kd-tree (over the points standing on the table). Every backend gives the
  /// same answers here; the native one is rebuilt and searched without allocating.
  NeighborBackend tree = kDefaultNeighborBackend;
};

struct GraspPlan {
  Status status = Status::ok;  ///< the scene's status when it had no support plane
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();
  /// Per target (per SceneResult::objects entry for a scene): its grasps ranked best first (empty
  /// when it has no primitive).
  std::vector<std::vector<RankedGrasp>> ranked;
  int selected_object = -1;  ///< index into the targets; -1: no object can be grasped
  int selected_grasp = -1;   ///< index into ranked[selected_object]
  double ms = 0.0;           ///< wall time of the stage

  /// The autonomous choice, or nullptr.
  const RankedGrasp* selected() const {
    return selected_object < 0 ? nullptr
                               : &ranked[static_cast<std::size_t>(selected_object)][static_cast<std::size_t>(selected_grasp)];
  }
  /// Every collision-free grasp of every selectable target as a gripper frame (cloud frame): the
  /// goals of shared control (IntentFilter). `owner` (optional) receives (target, grasp) per goal.
  std::vector<Eigen::Isometry3d> goals(Span<const GraspTarget> targets,
                                       std::vector<std::pair<int, int>>* owner = nullptr) const;
};

/// Candidates, checks and ranking for every target, standing on `support` (normal up) among
/// `obstacles` (the points standing on the support, the targets' own included: the collision
/// test's cloud), for `arm` (tool transform ending at the flange). The scene's form, from a
/// SceneResult, is in <surfgrasp/scene_grasps.hpp>.
template <class Scalar>
GraspPlan plan_grasps(Span<const GraspTarget> targets, const Plane& support, PointSpan<Scalar> obstacles,
                      const SerialChain& arm, const GraspPlanParams& params = {});

/// Working memory of plan_grasps (see SceneWorkspace): passed frame after frame with the same
/// GraspPlan, planning allocates nothing once it has grown to the largest frame.
template <class Scalar>
struct GraspWorkspace {
  std::vector<GraspTarget> targets;    ///< a scene's targets (scene_grasps.hpp)
  std::vector<Vector3<Scalar>> above;  ///< ... and the points standing on its table
  NeighborIndex<Scalar> tree;                 ///< the obstacles' tree (native: rebuilt without allocating)
  std::vector<Grasp> candidates;
  std::vector<Neighbor<Scalar>> near;
  std::vector<std::vector<RankedGrasp>> spare;
};

/// Empties `plan` for a frame of `objects` objects: an empty ranked list each, no selection, the
/// identity camera pose, no time, `status`. The lists' memory stays, in the plan or in `spare`.
void reset(GraspPlan& plan, std::size_t objects, std::vector<std::vector<RankedGrasp>>& spare,
           Status status = Status::ok);

/// The same plan into `plan` (its lists keep their capacity), with the memory in `ws`.
template <class Scalar>
void plan_grasps(Span<const GraspTarget> targets, const Plane& support, PointSpan<Scalar> obstacles,
                 const SerialChain& arm, const GraspPlanParams& params, GraspWorkspace<Scalar>& ws, GraspPlan& plan);

}  // namespace surfgrasp
