// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Serial arms from Denavit-Hartenberg tables (classic convention): forward kinematics, the
/// geometric Jacobian, numerical inverse kinematics (damped least squares with joint limits, from
/// several seeds), and the manipulability ratio kappa = sigma_min / sigma_max used to rank grasps
/// (docs/grasps.md).
///
/// Joint i turns by theta_i = sign_i * q_i + offset_i; its link transform is
///   A_i = Rot_z(theta_i) * Trans_z(d_i) * Trans_x(a_i) * Rot_x(alpha_i),
/// and the flange pose is T = base * A_1 * ... * A_n * tool. Everything is sized for at most
/// kMaxJoints joints on the stack: nothing here allocates.

#include <array>
#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "surfgrasp/core/types.hpp"

namespace surfgrasp {

inline constexpr int kMaxJoints = 8;

using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxJoints, 1>;
using ArmJacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxJoints>;

/// One revolute joint of a classic DH table.
struct DhJoint {
  double a = 0.0;       ///< link length (m)
  double alpha = 0.0;   ///< link twist (rad)
  double d = 0.0;       ///< link offset (m)
  double offset = 0.0;  ///< theta = sign * q + offset (rad)
  double sign = 1.0;    ///< +1 or -1
  double lower = -6.283185307179586;  ///< joint limits on q (rad)
  double upper = 6.283185307179586;
  bool continuous = false;            ///< no limits: q wraps freely
};

/// A serial arm: its joints, where its base sits and its tool (flange to gripper) transform.
struct SerialChain {
  const char* name = "custom";
  std::array<DhJoint, kMaxJoints> joints{};
  int dof = 0;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
  double reach = 1.0;  ///< a characteristic length (m): the length scale of kappa (see manipulability)
};

/// Kinova JACO2 6-DOF (j2n6s300), Kinova's DH (REFERENCE.md); tool = identity (the flange).
SerialChain jaco2_arm();
/// Universal Robots UR5, classic DH; tool = identity (the flange).
SerialChain ur5_arm();
/// `jaco2` or `ur5`; false for another name.
bool arm_by_name(const char* name, SerialChain& out);

/// Flange (tool) pose in the base's parent frame for joint angles q (q.size() == chain.dof).
Eigen::Isometry3d forward_kinematics(const SerialChain& chain, const JointVector& q);

/// The origins of the joint frames o_0 (the base) ... o_n (the flange) and the tool point, in the
/// base's parent frame: `out` gets dof + 2 points. The arm's links are the segments between them.
void link_points(const SerialChain& chain, const JointVector& q, Eigen::Vector3d* out);

/// Geometric Jacobian at q, rows (v; w): linear velocity of the tool point and angular velocity,
/// in the base's parent frame.
ArmJacobian geometric_jacobian(const SerialChain& chain, const JointVector& q);

/// kappa = sigma_min / sigma_max of the Jacobian with its linear rows divided by `length` (m), so
/// that metres and radians are compared on the scale of `length` (length = 1: the raw 6 x n
/// Jacobian in metres and radians). In [0, 1]; 0 at a singularity.
double manipulability(const ArmJacobian& J, double length);

struct IkParams {
  int max_iterations = 200;
  double damping = 0.05;            ///< lambda of the damped least squares (m, rad)
  double position_tolerance = 1e-4; ///< m
  double angle_tolerance = 1e-3;    ///< rad
  double max_step = 0.3;            ///< rad per iteration on any joint
  /// Give a start up when its error (position / reach + angle) has not fallen by 10 % for this
  /// many iterations: it is stuck at a limit or a singularity, another start will do better.
  int stall_iterations = 20;
};

struct IkResult {
  Status status = Status::not_converged;  ///< ok; not_converged; invalid_argument
  JointVector q;
  double position_error = 0.0;  ///< m
  double angle_error = 0.0;     ///< rad
  int iterations = 0;
};

/// Damped least-squares IK from `seed` to the tool pose `target`, q kept inside the limits.
IkResult inverse_kinematics(const SerialChain& chain, const Eigen::Isometry3d& target, const JointVector& seed,
                            const IkParams& params = {});

/// IK from `count` seeds (the first is `first_seed` when given, the rest spread over the joint
/// ranges by a fixed low-discrepancy sequence): up to `max_solutions` converged solutions that
/// differ by more than `distinct` (rad, on some joint, continuous joints compared modulo 2 pi).
/// @return the number written to `out`
int inverse_kinematics_all(const SerialChain& chain, const Eigen::Isometry3d& target, int count,
                           IkResult* out, int max_solutions, const IkParams& params = {},
                           const JointVector* first_seed = nullptr, double distinct = 0.1);

}  // namespace surfgrasp
