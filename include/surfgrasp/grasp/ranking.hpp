// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Collision checks and kinematic ranking of grasp candidates (Jain & Argall, Sec. V-C;
/// docs/grasps.md).
///
/// A grasp is collision-free when its gripper (a palm box behind the grasp point and two finger
/// boxes either side of the opening, GripperModel) holds none of the scene's points and lies
/// above the table, and when the arm can take it: an IK solution of the tool pose whose links
/// (capsules between consecutive joint origins, from the first joint on) stay above the table.
/// A grasp is reachable when IK converges for it at all. Its score is the manipulability
/// kappa = sigma_min / sigma_max of the arm's Jacobian (linear rows divided by the arm's reach, so
/// metres and radians are compared on the arm's own scale), averaged over its collision-free IK
/// solutions, as the paper does. Grasps are sorted by kappa, best first; the autonomous choice is
/// the first that is reachable and collision-free.

#include <cmath>
#include <vector>

#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/grasp/candidates.hpp"
#include "surfgrasp/grasp/kinematics.hpp"

namespace surfgrasp {

struct RankParams {
  int ik_seeds = 8;          ///< IK starts per grasp
  int max_solutions = 4;     ///< distinct IK solutions kept per grasp
  IkParams ik{};
  double link_radius = 0.04; ///< the arm's links as capsules of this radius (m)
  double table_margin = 0.005;  ///< gripper and links this far above the table at least (m)
  double point_margin = 0.003;  ///< the gripper boxes grow by this for the point test (m)
  /// IK also for grasps whose gripper collides (they are never collision-free; by default they
  /// are not tried and report reachable = false).
  bool ik_when_gripper_collides = false;
};

struct RankedGrasp {
  Grasp grasp{};                 ///< in the cloud's frame
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();  ///< the grasp point in the arm's base frame
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();
  bool gripper_free = false;     ///< no scene point in the gripper, above the table
  bool reachable = false;        ///< some IK solution exists (tried for gripper-free grasps only, by default)
  bool collision_free = false;   ///< gripper_free and some solution keeps the links above the table
  int solutions = 0;             ///< collision-free IK solutions found
  double kappa = 0.0;            ///< mean over them; 0 when none
  JointVector q;                 ///< the best of them (highest kappa)
};

/// Flange to grasp point along the flange's z for this gripper: the palm and the fingers (their
/// tips reach 1 cm past the grasp point). rank_grasps appends it to the arm's tool transform.
double gripper_tool_length(const GripperModel& gripper);

/// The default mounting, for a frame whose arm pose is not given: the arm's base stands on the
/// table plane `distance` (0.5 m) short of the objects' middle `objects` (cloud frame; NaN: none),
/// on the line from the table point below the sensor to them (or below the sensor when that is
/// nearer), z up (the table's normal), x towards the objects. Returns the sensor's pose in that base
/// frame (T_base_camera). `table` is in the cloud's (camera) frame, normal up.
Eigen::Isometry3d default_camera_pose(const Plane& table,
                                      const Eigen::Vector3d& objects = Eigen::Vector3d::Constant(std::nan("")),
                                      double distance = 0.5);

/// Whether the gripper at grasp `g` holds none of `points` (kd-tree over them) and is above `table`.
template <class Scalar>
bool gripper_free(const Grasp& g, const GripperModel& gripper, PointSpan<Scalar> points, const NeighborIndex<Scalar>& tree,
                  const Plane& table, const RankParams& params = {});

/// Check and rank `grasps` (cloud frame) for `arm` (its tool transform ending at the flange; the
/// gripper is added), whose base sees the sensor at T_base_camera.
/// `points` (with `tree` over them) are the scene's points the gripper must avoid (typically the
/// points standing on the table).
template <class Scalar>
std::vector<RankedGrasp> rank_grasps(const std::vector<Grasp>& grasps, const SerialChain& arm,
                                     const Eigen::Isometry3d& T_base_camera, const Plane& table,
                                     PointSpan<Scalar> points, const NeighborIndex<Scalar>& tree,
                                     const GripperModel& gripper, const RankParams& params = {});
/// The same ranking into `out` (cleared first, its capacity kept), with `near` the collision
/// test's neighbour list, kept between calls: nothing is allocated once both are large enough.
template <class Scalar>
void rank_grasps(const std::vector<Grasp>& grasps, const SerialChain& arm, const Eigen::Isometry3d& T_base_camera,
                 const Plane& table, PointSpan<Scalar> points, const NeighborIndex<Scalar>& tree, const GripperModel& gripper,
                 const RankParams& params, std::vector<Neighbor<Scalar>>& near, std::vector<RankedGrasp>& out);

}  // namespace surfgrasp
