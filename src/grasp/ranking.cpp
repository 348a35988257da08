// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/grasp/ranking.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace surfgrasp {
namespace {

double plane_height(const Plane& p, const Eigen::Vector3d& x) { return p.normal.dot(x) + p.d; }

}  // namespace

double gripper_tool_length(const GripperModel& m) { return m.palm_depth + m.finger_length - m.tip_past_grasp; }

Eigen::Isometry3d default_camera_pose(const Plane& table, const Eigen::Vector3d& objects, double distance) {
  const Eigen::Vector3d z = table.normal.normalized();
  const double d = table.d / table.normal.norm();
  const Eigen::Vector3d foot = -d * z;  // the table right below the sensor
  Eigen::Vector3d x = Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(z) * z;  // the optical axis on the table
  Eigen::Vector3d base = foot;
  if (objects.allFinite()) {
    const Eigen::Vector3d target = objects - (z.dot(objects) + d) * z;  // the objects' middle, on the table
    const Eigen::Vector3d to = target - foot;
    const double len = to.norm();
    if (len > 1e-9) {
      x = to / len;
      if (len > distance) base = target - distance * x;
    }
  }
  x = x.norm() > 1e-9 ? Eigen::Vector3d(x.normalized()) : Eigen::Vector3d(z.unitOrthogonal());
  Eigen::Isometry3d T_camera_base = Eigen::Isometry3d::Identity();
  T_camera_base.linear().col(0) = x;
  T_camera_base.linear().col(1) = z.cross(x);
  T_camera_base.linear().col(2) = z;
  T_camera_base.translation() = base;
  return T_camera_base.inverse();
}

namespace {

// gripper_free with the caller's buffer for the neighbours (rank_grasps reuses one).
template <class Scalar>
bool gripper_free_with(const Grasp& g, const GripperModel& gripper, PointSpan<Scalar> points, const NeighborIndex<Scalar>& tree,
                       const Plane& table, const RankParams& prm, std::vector<Neighbor<Scalar>>& near) {
  const Eigen::Isometry3d T = grasp_frame(g);
  const auto boxes = gripper_boxes(gripper, g.width);
  for (const auto& b : boxes)
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d s((k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0);
      if (plane_height(table, T * (b.center + s.cwiseProduct(b.half))) < prm.table_margin) return false;
    }
  if (tree.size() == 0) return true;
  // Each box on its own: the points within its circumscribed sphere (grown by the margin), then
  // the exact test in the gripper's frame.
  const Eigen::Matrix3d Rt = T.linear().transpose();
  for (const auto& b : boxes) {
    const Eigen::Vector3d half = b.half + Eigen::Vector3d::Constant(prm.point_margin);
    tree.radius_unbounded((T * b.center).cast<Scalar>(), static_cast<Scalar>(half.norm()), near);
    for (const auto& nb : near) {
      const Eigen::Vector3d q = Rt * (points.col(nb.index).template cast<double>() - T.translation());
      if (((q - b.center).cwiseAbs() - half).maxCoeff() < 0.0) return false;
    }
  }
  return true;
}

}  // namespace

template <class Scalar>
bool gripper_free(const Grasp& g, const GripperModel& gripper, PointSpan<Scalar> points, const NeighborIndex<Scalar>& tree,
                  const Plane& table, const RankParams& prm) {
  std::vector<Neighbor<Scalar>> near;
  return gripper_free_with(g, gripper, points, tree, table, prm, near);
}

template <class Scalar>
void rank_grasps(const std::vector<Grasp>& grasps, const SerialChain& arm_flange, const Eigen::Isometry3d& T_base_camera,
                 const Plane& table, PointSpan<Scalar> points, const NeighborIndex<Scalar>& tree, const GripperModel& gripper,
                 const RankParams& prm, std::vector<Neighbor<Scalar>>& near, std::vector<RankedGrasp>& out) {
  // The gripper hangs off the flange: its grasp point is the palm and the fingers (less the
  // fingertips' 1 cm past it) further along the flange's z.
  SerialChain arm = arm_flange;
  arm.tool = arm_flange.tool * Eigen::Translation3d(0.0, 0.0, gripper_tool_length(gripper));
  out.clear();
  out.reserve(grasps.size());
  // The table in the base frame, for the links.
  Plane table_base;
  table_base.normal = T_base_camera.linear() * table.normal;
  table_base.d = table.d - table_base.normal.dot(T_base_camera.translation());
  // An upper bound of the arm's reach from its first joint: no IK beyond it.
  double reach = (arm.tool.translation()).norm();
  for (int i = 0; i < arm.dof; ++i) reach += std::hypot(arm.joints[static_cast<std::size_t>(i)].a, arm.joints[static_cast<std::size_t>(i)].d);
  std::array<IkResult, 8> sols;
  std::array<Eigen::Vector3d, kMaxJoints + 2> links;
  const int keep = std::clamp(prm.max_solutions, 1, 8);
  for (const Grasp& g : grasps) {
    RankedGrasp r;
    r.grasp = g;
    const Eigen::Isometry3d target = T_base_camera * grasp_frame(g);
    r.base_position = target.translation();
    r.base_orientation = Eigen::Quaterniond(target.linear()).normalized();
    r.gripper_free = gripper_free_with(g, gripper, points, tree, table, prm, near);
    const bool try_ik = (r.gripper_free || prm.ik_when_gripper_collides) &&
                        (target.translation() - arm.base.translation()).norm() <= reach;
    const int n = try_ik ? inverse_kinematics_all(arm, target, prm.ik_seeds, sols.data(), keep, prm.ik) : 0;
    r.reachable = n > 0;
    double sum = 0.0, best = -1.0;
    for (int k = 0; k < n; ++k) {
      link_points(arm, sols[static_cast<std::size_t>(k)].q, links.data());
      bool above = true;
      for (int i = 1; i <= arm.dof && above; ++i)  // the joints' origins up to the flange
        above = plane_height(table_base, links[static_cast<std::size_t>(i)]) >= prm.link_radius + prm.table_margin;
      if (!above) continue;
      const double kappa = manipulability(geometric_jacobian(arm, sols[static_cast<std::size_t>(k)].q), arm.reach);
      sum += kappa;
      ++r.solutions;
      if (kappa > best) {
        best = kappa;
        r.q = sols[static_cast<std::size_t>(k)].q;
      }
    }
    r.collision_free = r.gripper_free && r.solutions > 0;
    r.kappa = r.solutions > 0 ? sum / r.solutions : 0.0;
    out.push_back(r);
  }
  // Best first: collision-free and reachable before the rest, then by kappa; stable (equal ones
  // keep the candidates' order). An insertion sort: a few dozen grasps, and no buffer to allocate
  // (std::stable_sort takes one).
  const auto before = [](const RankedGrasp& a, const RankedGrasp& b) {
    if (a.collision_free != b.collision_free) return a.collision_free;
    return a.kappa > b.kappa;
  };
  for (std::size_t i = 1; i < out.size(); ++i) {
    if (!before(out[i], out[i - 1])) continue;
    RankedGrasp r = out[i];
    std::size_t j = i;
    for (; j > 0 && before(r, out[j - 1]); --j) out[j] = out[j - 1];
    out[j] = r;
  }
}

template <class Scalar>
std::vector<RankedGrasp> rank_grasps(const std::vector<Grasp>& grasps, const SerialChain& arm,
                                     const Eigen::Isometry3d& T_base_camera, const Plane& table, PointSpan<Scalar> points,
                                     const NeighborIndex<Scalar>& tree, const GripperModel& gripper, const RankParams& prm) {
  std::vector<Neighbor<Scalar>> near;
  std::vector<RankedGrasp> out;
  rank_grasps(grasps, arm, T_base_camera, table, points, tree, gripper, prm, near, out);
  return out;
}

#define SURFGRASP_INSTANTIATE_RANK(S)                                                                             \
  template bool gripper_free<S>(const Grasp&, const GripperModel&, PointSpan<S>, const NeighborIndex<S>&, const Plane&, \
                                const RankParams&);                                                             \
  template std::vector<RankedGrasp> rank_grasps<S>(const std::vector<Grasp>&, const SerialChain&,                \
                                                   const Eigen::Isometry3d&, const Plane&, PointSpan<S>,          \
                                                   const NeighborIndex<S>&, const GripperModel&, const RankParams&);      \
  template void rank_grasps<S>(const std::vector<Grasp>&, const SerialChain&, const Eigen::Isometry3d&, const Plane&, \
                               PointSpan<S>, const NeighborIndex<S>&, const GripperModel&, const RankParams&,             \
                               std::vector<Neighbor<S>>&, std::vector<RankedGrasp>&);
SURFGRASP_INSTANTIATE_RANK(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_INSTANTIATE_RANK(double)
#endif
#undef SURFGRASP_INSTANTIATE_RANK

}  // namespace surfgrasp
