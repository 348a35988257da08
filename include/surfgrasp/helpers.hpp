// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// One-call forms for downstream code: a 3xN matrix or a span in, a value out. Each builds
/// what it needs (a kd-tree, a describer, the fits' scratch) and throws it away. They are for
/// scripts, tools and tests; a frame loop should keep the workspace forms (or `Pipeline`), which
/// allocate nothing after their first frame.
///
///     Matrix3Xf cloud = ...;                                  // one object's points, metres
///     const auto normals = estimate_normals(cloud, Knn{30});  // or Within{0.02}
///     const Classification c = classify_cluster(make_point_span(cloud));
///     const PrimitiveFit fit = fit_primitive(make_point_span(cloud), c.cls, table);
///     const GraspPlan plan = plan_grasps(fit.primitive(), table, jaco2_arm(), T_base_camera);

#include "surfgrasp/classify/mlp.hpp"
#include "surfgrasp/classify/model_io.hpp"
#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/descriptors/cluster_describer.hpp"
#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/features/principal_curvature.hpp"
#include "surfgrasp/features/rsd.hpp"
#include "surfgrasp/fit/box.hpp"
#include "surfgrasp/fit/primitives.hpp"
#include "surfgrasp/grasp/planner.hpp"

namespace surfgrasp {

/// Neighbourhoods of the k nearest points (the point itself included).
struct Knn {
  Index k = 30;
};
/// Neighbourhoods of every point within a radius (m).
struct Within {
  double radius = 0.02;
};

namespace detail {
// The value form's result when the kd-tree could not be built: every point NaN with `status`.
template <class Scalar>
Normals<Scalar> normals_failed(Index n, Status status) {
  Normals<Scalar> out;
  out.normals.setConstant(3, n, constants::nan<Scalar>);
  out.curvature.setConstant(n, constants::nan<Scalar>);
  out.point_status.assign(static_cast<std::size_t>(n), PointStatus::invalid_point);
  out.status = status;
  return out;
}
}  // namespace detail

/// Normals (facing `viewpoint`, the sensor) and curvature of every point, from its k nearest
/// neighbours. status: invalid_argument for k < 1; the kd-tree's status when it cannot be built
/// (empty_input for no finite point): every point is then NaN.
template <class Scalar>
Normals<Scalar> estimate_normals(PointSpan<Scalar> points, Knn n, const Vector3<Scalar>& viewpoint = Vector3<Scalar>::Zero()) {
  const Index count = static_cast<Index>(points.cols());
  if (n.k < 1) return detail::normals_failed<Scalar>(count, Status::invalid_argument);
  NeighborIndex<Scalar> tree;
  if (const Status built = tree.build(points); built != Status::ok) return detail::normals_failed<Scalar>(count, built);
  NormalParams params;
  params.viewpoint = viewpoint.template cast<double>();
  return estimate_normals(points, KnnSearch<Scalar>{tree, n.k}, params);
}

/// The same from every neighbour within a radius (invalid_argument unless it is finite and > 0).
template <class Scalar>
Normals<Scalar> estimate_normals(PointSpan<Scalar> points, Within r,
                                 const Vector3<Scalar>& viewpoint = Vector3<Scalar>::Zero()) {
  const Index count = static_cast<Index>(points.cols());
  if (!(r.radius > 0.0 && std::isfinite(r.radius))) return detail::normals_failed<Scalar>(count, Status::invalid_argument);
  NeighborIndex<Scalar> tree;
  if (const Status built = tree.build(points); built != Status::ok) return detail::normals_failed<Scalar>(count, built);
  NormalParams params;
  params.viewpoint = viewpoint.template cast<double>();
  return estimate_normals(points, RadiusSearch<Scalar>{tree, static_cast<Scalar>(r.radius)}, params);
}

/// The span forms above on a 3xN matrix.
template <class Scalar>
Normals<Scalar> estimate_normals(const Matrix3X<Scalar>& points, Knn n,
                                 const Vector3<Scalar>& viewpoint = Vector3<Scalar>::Zero()) {
  return estimate_normals(make_point_span(points), n, viewpoint);
}
template <class Scalar>
Normals<Scalar> estimate_normals(const Matrix3X<Scalar>& points, Within r,
                                 const Vector3<Scalar>& viewpoint = Vector3<Scalar>::Zero()) {
  return estimate_normals(make_point_span(points), r, viewpoint);
}

/// RSD radii [r_min, r_max] of every point from its neighbours within `r` (docs/features.md),
/// with `normals` one per point (estimate_normals' above). status: invalid_argument for a bad
/// radius or normals of another count; the kd-tree's status when it cannot be built.
template <class Scalar>
Rsd<Scalar> estimate_rsd(PointSpan<Scalar> points, PointSpan<Scalar> normals, Within r = {},
                         RsdMethod method = RsdMethod::exact) {
  const Index count = static_cast<Index>(points.cols());
  const auto failed = [count](Status s) {
    Rsd<Scalar> out;
    out.r_min.setConstant(count, constants::nan<Scalar>);
    out.r_max.setConstant(count, constants::nan<Scalar>);
    out.point_status.assign(static_cast<std::size_t>(count), PointStatus::invalid_point);
    out.status = s;
    return out;
  };
  if (!(r.radius > 0.0 && std::isfinite(r.radius)) || normals.cols() != points.cols())
    return failed(Status::invalid_argument);
  NeighborIndex<Scalar> tree;
  if (const Status built = tree.build(points); built != Status::ok) return failed(built);
  RsdParams params;
  params.method = method;
  params.radius = r.radius;
  return estimate_rsd(points, normals, RadiusSearch<Scalar>{tree, static_cast<Scalar>(r.radius)}, params);
}

/// The span form above on 3xN matrices.
template <class Scalar>
Rsd<Scalar> estimate_rsd(const Matrix3X<Scalar>& points, const Matrix3X<Scalar>& normals, Within r = {},
                         RsdMethod method = RsdMethod::exact) {
  return estimate_rsd(make_point_span(points), make_point_span(normals), r, method);
}

/// Principal curvatures (PCL's pc1 >= pc2, the principal direction, and k1, k2 in 1/m) of every
/// point from its neighbours within `r`, with `normals` one per point. status as estimate_rsd's.
template <class Scalar>
PrincipalCurvatures<Scalar> estimate_principal_curvatures(PointSpan<Scalar> points, PointSpan<Scalar> normals,
                                                          Within r = {}) {
  const Index count = static_cast<Index>(points.cols());
  const auto failed = [count](Status s) {
    PrincipalCurvatures<Scalar> out;
    for (VectorX<Scalar>* v : {&out.pc1, &out.pc2, &out.k1, &out.k2}) v->setConstant(count, constants::nan<Scalar>);
    out.direction.setConstant(3, count, constants::nan<Scalar>);
    out.point_status.assign(static_cast<std::size_t>(count), PointStatus::invalid_point);
    out.status = s;
    return out;
  };
  if (!(r.radius > 0.0 && std::isfinite(r.radius)) || normals.cols() != points.cols())
    return failed(Status::invalid_argument);
  NeighborIndex<Scalar> tree;
  if (const Status built = tree.build(points); built != Status::ok) return failed(built);
  return estimate_principal_curvatures(points, normals, RadiusSearch<Scalar>{tree, static_cast<Scalar>(r.radius)});
}

/// Box, cylinder or sphere of one object's points (the segmented cluster, seen from
/// `viewpoint`), with the built-in model of `kind`. status: the describer's when the cluster
/// cannot be described (too few points, no normals, not in metres: docs/classifier.md); the
/// scores are NaN then.
template <class Scalar>
Classification classify_cluster(PointSpan<Scalar> cluster, DescriptorKind kind = DescriptorKind::grsd,
                                const Vector3<Scalar>& viewpoint = Vector3<Scalar>::Zero()) {
  const MlpModel& model = builtin_model(kind);
  ClusterDescriber<Scalar> describer;
  Descriptor d;
  if (const Status s = describer.describe(cluster, model.settings, model.descriptor, d, viewpoint); s != Status::ok) {
    Classification out;
    out.status = s;
    out.scores.fill(constants::nan<float>);
    return out;
  }
  return classify(model, d);
}

/// The fitted primitive of one class: the sphere, the cylinder or the box.
struct PrimitiveFit {
  PrimitiveClass cls = PrimitiveClass::box;
  Status status = Status::ok;  ///< the fit's (ok, too_few_points, degenerate, invalid_argument, ...)
  Sphere sphere{};             ///< when cls is sphere
  Cylinder cylinder{};         ///< when cls is cylinder: standing, it spans from the support to its top
  Box box{};                   ///< when cls is box: standing on the support
  Index inliers = 0;
  double rms = 0.0;            ///< of the inliers (m)
  /// The fitted primitive, of class `cls`.
  Primitive primitive() const {
    switch (cls) {
      case PrimitiveClass::sphere: return sphere;
      case PrimitiveClass::cylinder: return cylinder;
      case PrimitiveClass::box: break;
    }
    return box;
  }
};

/// Fit the primitive of class `cls` to one object's points standing on `support` (normal up,
/// towards the object): RANSAC + Levenberg-Marquardt for the sphere, the cylinder (straightened
/// when it stands within `max_tilt` of the support's normal) and the box on the support
/// (docs/fitting.md). The normals come from the neighbours within 2 cm, facing `viewpoint`.
template <class Scalar>
PrimitiveFit fit_primitive(PointSpan<Scalar> cluster, PrimitiveClass cls, const Plane& support,
                           const Vector3<Scalar>& viewpoint = Vector3<Scalar>::Zero(), double max_tilt = 0.35) {
  PrimitiveFit out;
  out.cls = cls;
  if (cls == PrimitiveClass::sphere) {
    const SphereFit f = fit_sphere(cluster);
    out.status = f.status;
    out.sphere = f.model;
    out.inliers = static_cast<Index>(f.inliers.size());
    out.rms = f.rms;
    return out;
  }
  const Matrix3X<Scalar> points = cluster.eval();
  const Normals<Scalar> n = estimate_normals(points, Within{0.02}, viewpoint);
  const PointSpan<Scalar> normals = make_point_span(n.normals);
  if (cls == PrimitiveClass::cylinder) {
    FitWorkspace ws;
    CylinderFit f;
    bool stands = false;
    fit_cylinder_on_support(cluster, normals, support.normal, max_tilt, RansacParams{}, RadiusLimits{}, 0.5, ws, f, stands);
    if (f.status == Status::ok && stands) {
      std::vector<double> heights;
      if (f.model.axis.dot(support.normal) < 0.0) f.model.axis = -f.model.axis;  // away from the table
      stand_on_support(cluster, support, heights, f.model);
    }
    out.status = f.status;
    out.cylinder = f.model;
    out.inliers = static_cast<Index>(f.inliers.size());
    out.rms = f.rms;
    return out;
  }
  const BoxFit f = fit_box(cluster, normals, support);
  out.status = f.status;
  out.box = f.model;
  out.inliers = static_cast<Index>(f.inliers.size());
  out.rms = f.rms;
  return out;
}

/// Grasps around one fitted primitive standing on `support` (normal up, towards it): the top,
/// side and pinch candidates (docs/grasps.md), each checked for collisions with the table and with
/// `obstacles` (the points around it, its own included) and ranked by the manipulability of `arm`
/// with the sensor at `camera_pose` (T_base_camera). The plan has one target: ranked[0], best
/// first; selected() is the best collision-free reachable grasp, or nullptr. The sensor is at the
/// origin of the cloud's frame.
template <class Scalar>
GraspPlan plan_grasps(const Primitive& primitive, const Plane& support, const SerialChain& arm,
                      const Eigen::Isometry3d& camera_pose, PointSpan<Scalar> obstacles) {
  GraspTarget target;
  target.primitive = primitive;
  GraspPlanParams params;
  params.camera_pose = camera_pose;
  return plan_grasps(Span<const GraspTarget>(&target, 1), support, obstacles, arm, params);
}

/// The same with the table as the only obstacle.
inline GraspPlan plan_grasps(const Primitive& primitive, const Plane& support, const SerialChain& arm,
                             const Eigen::Isometry3d& camera_pose) {
  const Matrix3Xf none(3, 0);
  return plan_grasps(primitive, support, arm, camera_pose, make_point_span(none));
}

}  // namespace surfgrasp
