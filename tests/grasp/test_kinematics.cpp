// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Arm kinematics: the UR5's known flange pose and manipulability, Jacobians of both shipped arms
// against finite differences of the forward kinematics, IK round trips from several seeds inside
// the joint limits, singularities, bad input.

#include <array>
#include <cmath>

#include "support/catch.hpp"
#include "surfgrasp/grasp/kinematics.hpp"
#include "surfgrasp/sim/random.hpp"

using namespace surfgrasp;

namespace {


JointVector random_q(const SerialChain& c, sim::Rng& rng) {
  JointVector q(c.dof);
  for (int i = 0; i < c.dof; ++i) {
    const DhJoint& j = c.joints[static_cast<std::size_t>(i)];
    const double lo = j.continuous ? -constants::pi<double> : std::max(j.lower, -constants::pi<double>), hi = j.continuous ? constants::pi<double> : std::min(j.upper, constants::pi<double>);
    q(i) = rng.uniform(lo, hi);
  }
  // The JACO2's limited joints live in [47, 313] and [19, 341] degrees.
  for (int i = 0; i < c.dof; ++i) {
    const DhJoint& j = c.joints[static_cast<std::size_t>(i)];
    if (!j.continuous) q(i) = rng.uniform(j.lower, j.upper);
  }
  return q;
}

}  // namespace

TEST_CASE("UR5: the flange at zero and the manipulability of the reference pose", "[grasp][kinematics]") {
  const SerialChain ur5 = ur5_arm();
  JointVector q = JointVector::Zero(6);
  const Eigen::Vector3d p = forward_kinematics(ur5, q).translation();
  // x = a2 + a3, y = -(d4 + d6), z = d1 - d5.
  CHECK(p.x() == Approx(-0.81725).margin(1e-9));
  CHECK(p.y() == Approx(-0.19145).margin(1e-9));
  CHECK(p.z() == Approx(-0.005491).margin(1e-9));
  q << 0, -constants::pi<double> / 2, constants::pi<double> / 2, -constants::pi<double> / 2, -constants::pi<double> / 2, 0;
  CHECK(manipulability(geometric_jacobian(ur5, q), 1.0) == Approx(0.122).margin(0.001));  // REFERENCE.md
  // The wrist singularity (joints 4 and 6 aligned when q5 = 0).
  q << 0.3, -1.0, 1.2, -0.4, 0.0, 0.7;
  CHECK(manipulability(geometric_jacobian(ur5, q), 1.0) < 1e-6);
}

// The JACO2's table (REFERENCE.md, Kinova's DH) pinned by poses worked out by hand, so that a
// wrong number in jaco2_arm() fails here (the KDL test builds its chain from the same table).
// With sa / s2a = 1 / sqrt(3) the wrist's offsets are d4 = -(D3 + D4 / sqrt(3)), d5 = -(D4 + D5) /
// sqrt(3), d6 = -(D5 / sqrt(3) + D6); the two 60-degree wrist twists about x cancel when theta5 =
// -pi (q5 = 0), and then the d5 segment alone is tilted by 60 degrees.
TEST_CASE("JACO2: the flange where Kinova's table puts it, worked out by hand", "[grasp][kinematics]") {
  const SerialChain jaco = jaco2_arm();
  const double D1 = 0.2755, D2 = 0.41, D3 = 0.2073, D4 = 0.0741, D5 = 0.0741, D6 = 0.16, e2 = 0.0098;
  // The straight wrist along z: D3 + D6 + |d5| cos 60 + the d4, d6 shares = D3 + D6 + (D4 + D5) sqrt(3) / 2;
  // sideways |d5| sin 60 = (D4 + D5) / 2, less e2.
  const double wrist = D3 + D6 + (D4 + D5) * std::sqrt(3.0) / 2.0, side = (D4 + D5) / 2.0 - e2;
  JointVector q = JointVector::Zero(6);
  q << 0, constants::pi<double>, constants::pi<double>, 0, 0, 0;  // the candle: upper arm and forearm straight up
  Eigen::Isometry3d T = forward_kinematics(jaco, q);
  CHECK(T.translation().x() == Approx(0.0).margin(1e-9));
  CHECK(T.translation().y() == Approx(side).margin(1e-9));   // 0.0643
  CHECK(T.translation().z() == Approx(D1 + D2 + wrist).margin(1e-9));  // 1.181145
  CHECK(T.linear().col(2).z() == Approx(1.0).margin(1e-9));  // the flange looks up
  q.setZero();  // the upper arm down, the forearm folded back up beside it
  T = forward_kinematics(jaco, q);
  CHECK(T.translation().x() == Approx(0.0).margin(1e-9));
  CHECK(T.translation().y() == Approx(side).margin(1e-9));
  CHECK(T.translation().z() == Approx(D1 - D2 + wrist).margin(1e-9));  // 0.361145
  // Kinova's home position (275, 167.5, 57.5, 240, 82.5, 75) deg. NVIDIA's Isaac SDK (its Kinova
  // JACO sample controller, 2019) gives the home pose as (0.2116, -0.2648, 0.5054) m with the
  // quaternion (w, x, y, z) = (0.5511, 0.6452, 0.3175, 0.4234): the table's pose is 9.4 mm and
  // 1.1 deg from it, about what 1 deg of difference in the real home angles makes at 0.5 m.
  for (int i = 0; i < 6; ++i) q(i) = std::array<double, 6>{275, 167.5, 57.5, 240, 82.5, 75}[std::size_t(i)] * constants::pi<double> / 180.0;
  T = forward_kinematics(jaco, q);
  CHECK((T.translation() - Eigen::Vector3d(0.2116, -0.2648, 0.5054)).norm() < 0.012);
  const Eigen::Quaterniond published(0.5511, 0.6452, 0.3175, 0.4234);
  CHECK(Eigen::Quaterniond(T.linear()).angularDistance(published.normalized()) < 2.0 * constants::pi<double> / 180.0);
}

TEST_CASE("link_points: the base, each joint frame's origin, the flange and the tool point", "[grasp][kinematics]") {
  sim::Rng rng(9);
  for (SerialChain arm : {ur5_arm(), jaco2_arm()}) {
    CAPTURE(arm.name);
    arm.base = Eigen::Translation3d(0.1, -0.2, 0.05) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
    arm.tool = Eigen::Translation3d(0.0, 0.01, 0.12) * Eigen::Isometry3d::Identity();
    const JointVector q = random_q(arm, rng);
    std::array<Eigen::Vector3d, kMaxJoints + 2> links;
    link_points(arm, q, links.data());
    CHECK((links[0] - arm.base.translation()).norm() < 1e-12);
    // Joint frame i's origin is the flange of the chain cut after joint i.
    for (int i = 1; i <= arm.dof; ++i) {
      SerialChain first = arm;
      first.dof = i;
      first.tool = Eigen::Isometry3d::Identity();
      CHECK((links[std::size_t(i)] - forward_kinematics(first, q.head(i)).translation()).norm() < 1e-12);
    }
    CHECK((links[std::size_t(arm.dof + 1)] - forward_kinematics(arm, q).translation()).norm() < 1e-12);
  }
}

TEST_CASE("Jacobians of the shipped arms agree with finite differences", "[grasp][kinematics]") {
  sim::Rng rng(4);
  for (const SerialChain& arm : {ur5_arm(), jaco2_arm()}) {
    CAPTURE(arm.name);
    for (int trial = 0; trial < 20; ++trial) {
      const JointVector q = random_q(arm, rng);
      const ArmJacobian J = geometric_jacobian(arm, q);
      const Eigen::Isometry3d T = forward_kinematics(arm, q);
      for (int i = 0; i < arm.dof; ++i) {
        const double h = 1e-6;
        JointVector qp = q, qm = q;
        qp(i) += h;
        qm(i) -= h;
        const Eigen::Isometry3d Tp = forward_kinematics(arm, qp), Tm = forward_kinematics(arm, qm);
        const Eigen::Vector3d v = (Tp.translation() - Tm.translation()) / (2 * h);
        const Eigen::AngleAxisd w(Tp.linear() * Tm.linear().transpose());
        const Eigen::Vector3d omega = w.angle() * w.axis() / (2 * h);
        CHECK((v - J.block<3, 1>(0, i)).norm() < 1e-6);
        CHECK((omega - J.block<3, 1>(3, i)).norm() < 1e-6);
      }
      const double k = manipulability(J, arm.reach);
      CHECK(k >= 0.0);
      CHECK(k <= 1.0);
      (void)T;
    }
  }
}

TEST_CASE("IK reaches poses of the arm's own workspace from several seeds, inside the limits", "[grasp][kinematics]") {
  sim::Rng rng(9);
  for (const SerialChain& arm : {ur5_arm(), jaco2_arm()}) {
    CAPTURE(arm.name);
    int solved = 0, several = 0;
    const int trials = 20;
    for (int trial = 0; trial < trials; ++trial) {
      const JointVector q_true = random_q(arm, rng);
      const Eigen::Isometry3d target = forward_kinematics(arm, q_true);
      IkResult sols[8];
      const int n = inverse_kinematics_all(arm, target, 24, sols, 8);
      solved += n > 0;
      several += n > 1;
      for (int k = 0; k < n; ++k) {
        const Eigen::Isometry3d T = forward_kinematics(arm, sols[k].q);
        CHECK((T.translation() - target.translation()).norm() < 2e-4);
        CHECK(Eigen::AngleAxisd(T.linear() * target.linear().transpose()).angle() < 2e-3);
        for (int i = 0; i < arm.dof; ++i) {
          const DhJoint& j = arm.joints[static_cast<std::size_t>(i)];
          if (!j.continuous) {
            CHECK(sols[k].q(i) >= j.lower - 1e-12);
            CHECK(sols[k].q(i) <= j.upper + 1e-12);
          }
        }
      }
    }
    CHECK(solved >= trials - 1);   // numerical IK from 24 seeds: at most one miss in 20
    CHECK(several >= trials / 2);  // 6-DOF arms have several branches for most poses
  }
}

TEST_CASE("kinematics: out of reach and bad input", "[grasp][kinematics]") {
  const SerialChain ur5 = ur5_arm();
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(3.0, 0.0, 0.5);
  IkResult sols[4];
  CHECK(inverse_kinematics_all(ur5, far, 8, sols, 4) == 0);
  CHECK(inverse_kinematics(ur5, far, JointVector::Zero(6)).status == Status::not_converged);
  CHECK(inverse_kinematics(ur5, far, JointVector::Zero(5)).status == Status::invalid_argument);
  SerialChain none;
  CHECK(inverse_kinematics(none, far, JointVector::Zero(0)).status == Status::invalid_argument);
  SerialChain arm;
  CHECK(arm_by_name("ur5", arm));
  CHECK(std::string(arm.name) == "ur5");
  CHECK(arm_by_name("jaco2", arm));
  CHECK_FALSE(arm_by_name("puma", arm));
  CHECK(manipulability(geometric_jacobian(ur5, JointVector::Zero(6)), 0.0) == 0.0);
}
