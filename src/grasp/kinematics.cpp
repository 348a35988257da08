// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/grasp/kinematics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include <Eigen/Dense>

namespace surfgrasp {
namespace {


// The twists' cosines and sines, once per chain walk or per IK solve rather than per joint
// transform (the same values: std::cos and std::sin of the same twist).
struct Twists {
  std::array<double, kMaxJoints> ca{}, sa{};
  explicit Twists(const SerialChain& c) {
    for (int i = 0; i < c.dof && i < kMaxJoints; ++i) {
      ca[static_cast<std::size_t>(i)] = std::cos(c.joints[static_cast<std::size_t>(i)].alpha);
      sa[static_cast<std::size_t>(i)] = std::sin(c.joints[static_cast<std::size_t>(i)].alpha);
    }
  }
};

Eigen::Isometry3d dh_transform(const DhJoint& j, double q, double ca, double sa) {
  const double th = j.sign * q + j.offset;
  const double ct = std::cos(th), st = std::sin(th);
  Eigen::Matrix4d A;
  A << ct, -st * ca, st * sa, j.a * ct,  //
      st, ct * ca, -ct * sa, j.a * st,   //
      0.0, sa, ca, j.d,                  //
      0.0, 0.0, 0.0, 1.0;
  return Eigen::Isometry3d(A);
}

double wrap(double x) {
  x = std::fmod(x + constants::pi<double>, 2.0 * constants::pi<double>);
  if (x < 0.0) x += 2.0 * constants::pi<double>;
  return x - constants::pi<double>;
}

// Orientation error: the rotation vector taking R to Rt, in the parent frame.
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R, const Eigen::Matrix3d& Rt) {
  const Eigen::AngleAxisd aa(Rt * R.transpose());
  return aa.angle() * aa.axis();
}

bool valid(const SerialChain& c) { return c.dof >= 1 && c.dof <= kMaxJoints; }

double halton(int index, int base) {
  double f = 1.0, r = 0.0;
  for (int i = index; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

// The tool pose and the geometric Jacobian (rows: the tool point's velocity, then the angular
// velocity, both in the base's parent frame) from one pass along the chain.
Eigen::Isometry3d pose_and_jacobian(const SerialChain& chain, const Twists& tw, const JointVector& q, ArmJacobian& J) {
  const int n = std::min<int>(chain.dof, static_cast<int>(q.size()));
  J.resize(6, n);
  std::array<Eigen::Vector3d, kMaxJoints> z, o;
  Eigen::Isometry3d T = chain.base;
  for (int i = 0; i < n; ++i) {
    z[static_cast<std::size_t>(i)] = T.linear().col(2);  // joint i turns about the previous frame's z
    o[static_cast<std::size_t>(i)] = T.translation();
    T = T * dh_transform(chain.joints[static_cast<std::size_t>(i)], q(i), tw.ca[static_cast<std::size_t>(i)],
                         tw.sa[static_cast<std::size_t>(i)]);
  }
  T = T * chain.tool;
  const Eigen::Vector3d p = T.translation();
  for (int i = 0; i < n; ++i) {
    const double s = chain.joints[static_cast<std::size_t>(i)].sign;
    const Eigen::Vector3d& zi = z[static_cast<std::size_t>(i)];
    J.block<3, 1>(0, i) = s * zi.cross(p - o[static_cast<std::size_t>(i)]);
    J.block<3, 1>(3, i) = s * zi;
  }
  return T;
}

}  // namespace

SerialChain jaco2_arm() {
  SerialChain c;
  c.name = "jaco2";
  c.dof = 6;
  const double D1 = 0.2755, D2 = 0.41, D3 = 0.2073, D4 = 0.0741, D5 = 0.0741, D6 = 0.16, e2 = 0.0098;
  const double aa = 30.0 * constants::pi<double> / 180.0, sa = std::sin(aa), s2a = std::sin(2.0 * aa);
  const double a[6] = {0, D2, 0, 0, 0, 0};
  const double alpha[6] = {constants::pi<double> / 2, constants::pi<double>, constants::pi<double> / 2, 2 * aa, 2 * aa, constants::pi<double>};
  const double d[6] = {D1, 0, -e2, -(D3 + sa / s2a * D4), -(sa / s2a * D4 + sa / s2a * D5), -(sa / s2a * D5 + D6)};
  const double sign[6] = {-1, 1, 1, 1, 1, 1};
  const double offset[6] = {0, -constants::pi<double> / 2, constants::pi<double> / 2, 0, -constants::pi<double>, constants::pi<double> / 2};
  for (int i = 0; i < 6; ++i) {
    DhJoint& j = c.joints[static_cast<std::size_t>(i)];
    j.a = a[i];
    j.alpha = alpha[i];
    j.d = d[i];
    j.sign = sign[i];
    j.offset = offset[i];
    j.continuous = true;
  }
  c.joints[1].continuous = c.joints[2].continuous = false;
  c.joints[1].lower = 47.0 * constants::pi<double> / 180.0;
  c.joints[1].upper = 313.0 * constants::pi<double> / 180.0;
  c.joints[2].lower = 19.0 * constants::pi<double> / 180.0;
  c.joints[2].upper = 341.0 * constants::pi<double> / 180.0;
  c.reach = 0.9;
  return c;
}

SerialChain ur5_arm() {
  SerialChain c;
  c.name = "ur5";
  c.dof = 6;
  const double d[6] = {0.089159, 0, 0, 0.10915, 0.09465, 0.0823};
  const double a[6] = {0, -0.425, -0.39225, 0, 0, 0};
  const double alpha[6] = {constants::pi<double> / 2, 0, 0, constants::pi<double> / 2, -constants::pi<double> / 2, 0};
  for (int i = 0; i < 6; ++i) {
    DhJoint& j = c.joints[static_cast<std::size_t>(i)];
    j.a = a[i];
    j.alpha = alpha[i];
    j.d = d[i];
    j.lower = -2.0 * constants::pi<double>;
    j.upper = 2.0 * constants::pi<double>;
  }
  c.joints[2].lower = -constants::pi<double>;  // the elbow, for planning
  c.joints[2].upper = constants::pi<double>;
  c.reach = 0.85;
  return c;
}

bool arm_by_name(const char* name, SerialChain& out) {
  if (!name) return false;
  if (!std::strcmp(name, "jaco2")) {
    out = jaco2_arm();
    return true;
  }
  if (!std::strcmp(name, "ur5")) {
    out = ur5_arm();
    return true;
  }
  return false;
}

Eigen::Isometry3d forward_kinematics(const SerialChain& chain, const JointVector& q) {
  Eigen::Isometry3d T = chain.base;
  const int n = std::min<int>(chain.dof, static_cast<int>(q.size()));
  const Twists tw(chain);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    T = T * dh_transform(chain.joints[k], q(i), tw.ca[k], tw.sa[k]);
  }
  return T * chain.tool;
}

void link_points(const SerialChain& chain, const JointVector& q, Eigen::Vector3d* out) {
  const int n = std::min<int>(chain.dof, static_cast<int>(q.size()));
  Eigen::Isometry3d T = chain.base;
  out[0] = T.translation();
  const Twists tw(chain);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    T = T * dh_transform(chain.joints[k], q(i), tw.ca[k], tw.sa[k]);
    out[i + 1] = T.translation();
  }
  out[n + 1] = (T * chain.tool).translation();
}

ArmJacobian geometric_jacobian(const SerialChain& chain, const JointVector& q) {
  ArmJacobian J;
  pose_and_jacobian(chain, Twists(chain), q, J);
  return J;
}

double manipulability(const ArmJacobian& J, double length) {
  if (!(length > 0.0) || J.cols() == 0) return 0.0;
  ArmJacobian S = J;
  S.topRows<3>() /= length;
  // Singular values from the 6x6 (or n x n) Gram matrix: no dynamic allocation.
  const Eigen::Matrix<double, 6, 6> G = S * S.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(G, Eigen::EigenvaluesOnly);
  const auto& ev = es.eigenvalues();  // ascending
  const int rank_rows = std::min<int>(6, static_cast<int>(J.cols()));
  const double top = ev(5);
  const double low = ev(6 - rank_rows);  // the smallest of the min(6, n) that can be nonzero
  if (!(top > 0.0)) return 0.0;
  return std::sqrt(std::max(0.0, low) / top);
}

IkResult inverse_kinematics(const SerialChain& chain, const Eigen::Isometry3d& target, const JointVector& seed,
                            const IkParams& prm) {
  IkResult out;
  if (!valid(chain) || seed.size() != chain.dof || !target.matrix().allFinite() || !seed.allFinite() ||
      prm.max_iterations < 1 || prm.stall_iterations < 1 || !(prm.damping >= 0.0) || !(prm.max_step > 0.0)) {
    out.status = Status::invalid_argument;
    return out;
  }
  const int n = chain.dof;
  JointVector q = seed;
  const auto clamp_limits = [&chain, n](JointVector& v) {
    for (int i = 0; i < n; ++i) {
      const DhJoint& j = chain.joints[static_cast<std::size_t>(i)];
      v(i) = j.continuous ? wrap(v(i)) : std::clamp(v(i), j.lower, j.upper);
    }
  };
  clamp_limits(q);
  const double l2 = prm.damping * prm.damping;
  // A start that will not converge (pressed against a limit, circling a singularity) is given up
  // when its error has not fallen by a tenth over `stall_iterations` iterations.
  double best_error = std::numeric_limits<double>::infinity();
  int best_at = 0;
  ArmJacobian J;
  const Twists tw(chain);
  for (int it = 0; it < prm.max_iterations; ++it) {
    const Eigen::Isometry3d T = pose_and_jacobian(chain, tw, q, J);
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = target.translation() - T.translation();
    e.tail<3>() = rotation_error(T.linear(), target.linear());
    out.position_error = e.head<3>().norm();
    out.angle_error = e.tail<3>().norm();
    out.iterations = it;
    if (out.position_error < prm.position_tolerance && out.angle_error < prm.angle_tolerance) {
      out.status = Status::ok;
      out.q = q;
      return out;
    }
    const double err = out.position_error / chain.reach + out.angle_error;
    if (err < 0.9 * best_error) {
      best_error = err;
      best_at = it;
    } else if (it - best_at >= prm.stall_iterations) {
      break;
    }
    Eigen::Matrix<double, 6, 6> A = J * J.transpose();
    A.diagonal().array() += l2;
    const Eigen::Matrix<double, 6, 1> y = A.ldlt().solve(e);
    JointVector dq = JointVector::Zero(n);
    dq.noalias() = J.transpose() * y;
    const double big = dq.cwiseAbs().maxCoeff();
    if (big > prm.max_step) dq *= prm.max_step / big;
    q += dq;
    clamp_limits(q);
  }
  out.q = q;
  out.status = Status::not_converged;
  ++out.iterations;
  return out;
}

int inverse_kinematics_all(const SerialChain& chain, const Eigen::Isometry3d& target, int count, IkResult* out,
                           int max_solutions, const IkParams& prm, const JointVector* first_seed, double distinct) {
  if (!valid(chain) || count < 1 || max_solutions < 1 || !out) return 0;
  static constexpr int kPrimes[kMaxJoints] = {2, 3, 5, 7, 11, 13, 17, 19};
  const int n = chain.dof;
  int found = 0;
  for (int s = 0; s < count && found < max_solutions; ++s) {
    JointVector seed(n);
    if (s == 0 && first_seed && first_seed->size() == n) {
      seed = *first_seed;
    } else {
      for (int i = 0; i < n; ++i) {
        const DhJoint& j = chain.joints[static_cast<std::size_t>(i)];
        const double lo = j.continuous ? -constants::pi<double> : j.lower, hi = j.continuous ? constants::pi<double> : j.upper;
        seed(i) = lo + (hi - lo) * halton(s + 1, kPrimes[i]);
      }
    }
    const IkResult r = inverse_kinematics(chain, target, seed, prm);
    if (r.status != Status::ok) continue;
    bool fresh = true;
    for (int k = 0; k < found && fresh; ++k) {
      double far = 0.0;
      for (int i = 0; i < n; ++i) {
        double dq = r.q(i) - out[k].q(i);
        if (chain.joints[static_cast<std::size_t>(i)].continuous) dq = wrap(dq);
        far = std::max(far, std::abs(dq));
      }
      fresh = far > distinct;
    }
    if (fresh) out[found++] = r;
  }
  return found;
}

}  // namespace surfgrasp
