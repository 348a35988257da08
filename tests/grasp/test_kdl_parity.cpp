// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Parity with Orocos KDL (liborocos-kdl-dev; built only where it is installed): the same DH
// tables as KDL chains give the same flange poses and geometric Jacobians, at random joint
// angles of the shipped arms and of an arm with a tool offset; and our IK's answers are poses KDL
// agrees with.

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>

#include "support/catch.hpp"
#include "surfgrasp/grasp/kinematics.hpp"
#include "surfgrasp/sim/random.hpp"

using namespace surfgrasp;

namespace {

// One KDL segment per DH row: the joint turns about z by sign * q (KDL's joint scale), then
// Frame::DH(a, alpha, d, offset) = Rz(offset) Tz(d) Tx(a) Rx(alpha), classic DH as ours; the
// tool is a fixed segment at the end. (The chain's base is applied outside.)
KDL::Chain to_kdl(const SerialChain& arm) {
  KDL::Chain c;
  for (int i = 0; i < arm.dof; ++i) {
    const DhJoint& j = arm.joints[static_cast<std::size_t>(i)];
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ, j.sign), KDL::Frame::DH(j.a, j.alpha, j.d, j.offset)));
  }
  KDL::Frame tool;
  for (int r = 0; r < 3; ++r) {
    tool.p(r) = arm.tool.translation()(r);
    for (int k = 0; k < 3; ++k) tool.M(r, k) = arm.tool.linear()(r, k);
  }
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::Fixed), tool));
  return c;
}

Eigen::Isometry3d from_kdl(const KDL::Frame& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    T.translation()(r) = f.p(r);
    for (int k = 0; k < 3; ++k) T.linear()(r, k) = f.M(r, k);
  }
  return T;
}

SerialChain with_tool(SerialChain arm) {
  arm.tool = Eigen::Translation3d(0.01, -0.02, 0.15) * Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized());
  return arm;
}

}  // namespace

TEST_CASE("KDL parity: forward kinematics and geometric Jacobians of the same DH tables", "[grasp][kinematics][kdl]") {
  const SerialChain arms[] = {jaco2_arm(), ur5_arm(), with_tool(jaco2_arm()), with_tool(ur5_arm())};
  sim::Rng rng(11);
  for (const SerialChain& arm : arms) {
    const KDL::Chain chain = to_kdl(arm);
    REQUIRE(static_cast<int>(chain.getNrOfJoints()) == arm.dof);
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::ChainJntToJacSolver jac(chain);
    for (int trial = 0; trial < 50; ++trial) {
      JointVector q(arm.dof);
      KDL::JntArray qk(static_cast<unsigned>(arm.dof));
      for (int i = 0; i < arm.dof; ++i) qk(static_cast<unsigned>(i)) = q(i) = rng.uniform(-3.0, 3.0);
      KDL::Frame f;
      REQUIRE(fk.JntToCart(qk, f) >= 0);
      const Eigen::Isometry3d ours = forward_kinematics(arm, q);
      const Eigen::Isometry3d theirs = from_kdl(f);
      INFO(arm.name << " trial " << trial);
      CHECK((ours.translation() - theirs.translation()).norm() < 1e-12);
      CHECK((ours.linear() - theirs.linear()).norm() < 1e-12);
      // KDL's Jacobian: the tool point's velocity (rows 0-2) and the angular velocity (3-5), in
      // the base frame; ours has the same layout.
      KDL::Jacobian J(static_cast<unsigned>(arm.dof));
      REQUIRE(jac.JntToJac(qk, J) >= 0);
      const ArmJacobian Jo = geometric_jacobian(arm, q);
      double diff = 0.0;
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < arm.dof; ++c) diff = std::max(diff, std::abs(Jo(r, c) - J(static_cast<unsigned>(r), static_cast<unsigned>(c))));
      CHECK(diff < 1e-12);
    }
  }
}

TEST_CASE("KDL parity: our IK's solutions put KDL's flange on the target", "[grasp][kinematics][kdl]") {
  for (const SerialChain& arm : {jaco2_arm(), ur5_arm()}) {
    const KDL::Chain chain = to_kdl(arm);
    KDL::ChainFkSolverPos_recursive fk(chain);
    // Targets in front of the arm, gripper pointing down.
    for (const double x : {0.35, 0.5}) {
      Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
      target.linear() = Eigen::AngleAxisd(constants::pi<double>, Eigen::Vector3d::UnitX()).toRotationMatrix();
      target.translation() = Eigen::Vector3d(x, 0.15, 0.2);
      IkResult sols[4];
      const int n = inverse_kinematics_all(arm, target, 8, sols, 4);
      INFO(arm.name << " x " << x);
      REQUIRE(n > 0);
      for (int k = 0; k < n; ++k) {
        KDL::JntArray qk(static_cast<unsigned>(arm.dof));
        for (int i = 0; i < arm.dof; ++i) qk(static_cast<unsigned>(i)) = sols[k].q(i);
        KDL::Frame f;
        REQUIRE(fk.JntToCart(qk, f) >= 0);
        const Eigen::Isometry3d T = from_kdl(f);
        CHECK((T.translation() - target.translation()).norm() < 2e-4);
        CHECK(Eigen::AngleAxisd(T.linear().transpose() * target.linear()).angle() < 2e-3);
      }
    }
  }
}
