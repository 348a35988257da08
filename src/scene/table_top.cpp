// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/scene/table_top.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "surfgrasp/classify/model_io.hpp"

namespace surfgrasp {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Eigen::Quaterniond frame_quaternion(const Eigen::Vector3d& x, const Eigen::Vector3d& y, const Eigen::Vector3d& z) {
  Eigen::Matrix3d R;
  R << x, y, z;
  return Eigen::Quaterniond(R).normalized();
}

// One fitted model of a cluster, whatever its class.
struct Candidate {
  PrimitiveClass cls = PrimitiveClass::box;
  Status status = Status::degenerate;
  bool plausible = true;
  Sphere sphere{};
  Cylinder cylinder{};
  Box box{};
  Index inliers = 0;
  double rms = 0.0;
};

// What the fits are checked against: the cluster's size and how it stands on the support.
struct ClusterShape {
  double extent = 0.0;  ///< the diagonal of the bounding box of the finite points (m)
  double lowest = 0.0;  ///< the height above the support of its lowest points (1 % quantile; m)
};

template <class Scalar>
ClusterShape shape_of(PointSpan<Scalar> pts, const Plane& support, std::vector<double>& h) {
  ClusterShape c;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  h.clear();
  h.reserve(static_cast<std::size_t>(pts.cols()));
  for (Index i = 0; i < pts.cols(); ++i) {
    if (!is_valid_point(pts.col(i))) continue;
    const Eigen::Vector3d p = pts.col(i).template cast<double>();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    h.push_back(support.normal.dot(p) + support.d);
  }
  c.extent = (hi - lo).allFinite() ? (hi - lo).norm() : 0.0;
  if (!h.empty()) {
    const auto k = static_cast<std::size_t>(0.01 * double(h.size() - 1));
    std::nth_element(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(k), h.end());
    c.lowest = h[k];
  }
  return c;
}

// An object standing on the support shows points down to near it: a cluster whose lowest points
// are more than half the primitive's height (and 3 cm) above the table is not resting there (a
// streak of mixed pixels beside an object, an object seen only over another's top).
bool rests_on_support(const ClusterShape& shape, double height) {
  return !(shape.lowest > 0.03 && shape.lowest > 0.5 * height);
}

// The points within `threshold` of the standing cylinder's side (between its foot and its top)
// or of its top disc, and their rms distance.
template <class Scalar>
Index cylinder_inliers(PointSpan<Scalar> pts, const Cylinder& cy, double threshold, double& rms) {
  Index count = 0;
  double sum = 0.0;
  const double half = 0.5 * cy.height;
  for (Index i = 0; i < pts.cols(); ++i) {
    if (!is_valid_point(pts.col(i))) continue;
    const Eigen::Vector3d d = pts.col(i).template cast<double>() - cy.center;
    const double h = d.dot(cy.axis);
    const double rho = (d - h * cy.axis).norm();
    const double side = h >= -half && h <= half ? std::abs(rho - cy.radius) : 1e300;
    const double top = rho <= cy.radius ? std::abs(h - half) : 1e300;
    const double e = std::min(side, top);
    if (e < threshold) {
      ++count;
      sum += e * e;
    }
  }
  rms = count ? std::sqrt(sum / double(count)) : 0.0;
  return count;
}

// A flat cylinder (a disc, a tuna can) shows its top and a side band too short for the side fit:
// the cylinder standing on its footprint's circle, when that footprint is round.
template <class Scalar>
bool footprint_cylinder(PointSpan<Scalar> pts, const SupportPlane& sp, const SceneParams& prm,
                        SceneWorkspace<Scalar>& ws, Cylinder& cy, Index& inliers, double& rms) {
  Footprint& fp = ws.footprint;
  footprint(pts, sp.plane, ws.footprint_ws, fp);
  if (fp.status != Status::ok || fp.circularity < prm.round_footprint || fp.radius < prm.radius_limits.min ||
      fp.radius > prm.radius_limits.max || !(fp.top > 0.0))
    return false;
  cy.axis = sp.plane.normal;
  cy.radius = fp.radius;
  cy.height = fp.top;
  cy.center = fp.center + 0.5 * fp.top * cy.axis;
  cy.point = cy.center;
  inliers = cylinder_inliers(pts, cy, prm.fit_threshold, rms);
  return true;
}

// The footprint's standing cylinder replaces the side fit's candidate when it explains more.
template <class Scalar>
void try_footprint_cylinder(PointSpan<Scalar> pts, const SupportPlane& sp, const ClusterShape& shape,
                            const SceneParams& prm, SceneWorkspace<Scalar>& ws, Candidate& c) {
  Cylinder cy;
  Index inliers = 0;
  double rms = 0.0;
  if (!footprint_cylinder(pts, sp, prm, ws, cy, inliers, rms)) return;
  if (c.status == Status::ok && c.plausible && inliers <= c.inliers) return;
  c.status = Status::ok;
  c.cylinder = cy;
  c.inliers = inliers;
  c.rms = rms;
  c.plausible = rests_on_support(shape, cy.height) && cy.radius <= shape.extent;
}

// A flat box with a round footprint is a disc or a flat can seen from above, whatever the
// descriptor said: `best` becomes the cylinder standing on the footprint when it explains as much.
template <class Scalar>
bool prefer_round_footprint(PointSpan<Scalar> pts, const SupportPlane& sp, const ClusterShape& shape,
                            const SceneParams& prm, SceneWorkspace<Scalar>& ws, Candidate& best) {
  if (best.status != Status::ok || best.cls != PrimitiveClass::box ||
      best.box.extents(2) > 0.5 * std::min(best.box.extents(0), best.box.extents(1)))
    return false;
  Candidate round = best;
  round.cls = PrimitiveClass::cylinder;
  round.status = Status::degenerate;
  try_footprint_cylinder(pts, sp, shape, prm, ws, round);
  if (round.status != Status::ok || !round.plausible || round.inliers < best.inliers) return false;
  best = round;
  return true;
}

template <class Scalar>
Candidate sphere_candidate(PointSpan<Scalar> pts, const ClusterShape& shape, const SupportPlane& sp,
                           const SceneParams& prm, const RansacParams& rp, SceneWorkspace<Scalar>& ws) {
  Candidate c;
  c.cls = PrimitiveClass::sphere;
  SphereFit& f = ws.sphere;
  fit_sphere(pts, rp, prm.radius_limits, ws.fit, f);
  c.status = f.status;
  c.sphere = f.model;
  c.inliers = static_cast<Index>(f.inliers.size());
  c.rms = f.rms;
  // A ball rests on the table: its centre one radius above it (within 1 cm + 20 %).
  if (f.status == Status::ok)
    c.plausible = std::abs(sp.plane.normal.dot(f.model.center) + sp.plane.d - f.model.radius) <
                      0.01 + 0.2 * f.model.radius &&
                  f.model.radius <= shape.extent;
  return c;
}

template <class Scalar>
Candidate box_candidate(PointSpan<Scalar> pts, PointSpan<Scalar> normals, const ClusterShape& shape,
                        const SupportPlane& sp, const SceneParams& prm, SceneWorkspace<Scalar>& ws) {
  Candidate c;
  c.cls = PrimitiveClass::box;
  BoxFitParams bp;
  bp.threshold = prm.fit_threshold;
  BoxFit& f = ws.box_fit;
  fit_box(pts, normals, sp.plane, bp, ws.box, f);
  c.status = f.status;
  c.box = f.model;
  c.inliers = static_cast<Index>(f.inliers.size());
  c.rms = f.rms;
  if (f.status == Status::ok) c.plausible = rests_on_support(shape, f.model.extents(2));
  return c;
}

// The cylinder's axis: standing (the table's normal) or lying. A cylinder stands on its flat end,
// so its axis is the table's normal; a free fit's few degrees off it come from a bottle's shoulder
// or a cup's taper (and on such a shape, from the last bits of the arithmetic: RANSAC's path
// differs between x86-64 and aarch64). A free fit whose rounds come out standing is straightened
// from there (fit_cylinder_on_support), without sampling anew. A free fit that cannot rest on the
// table (a tapered cup's side looks like a tilted cylinder's), or one that stands after its
// polish, is fitted again standing, sampled. Leaves the fit in ws.cylinder; `tilt` is its axis's
// angle from the normal (0 standing), `plausible` whether it can rest on the table.
template <class Scalar>
void fit_cylinder_axis(PointSpan<Scalar> pts, PointSpan<Scalar> normals, const SupportPlane& sp, const SceneParams& prm,
                       const RansacParams& rp, SceneWorkspace<Scalar>& ws, double& tilt, bool& plausible) {
  const Eigen::Vector3d& n = sp.plane.normal;
  CylinderFit& f = ws.cylinder;
  bool stands = false;
  fit_cylinder_on_support(pts, normals, n, prm.upright_max_angle, rp, prm.radius_limits, 0.5, ws.fit, f, stands);
  tilt = 0.0;
  plausible = false;
  if (f.status == Status::ok && !stands) {
    if (f.model.axis.dot(n) < 0.0) f.model.axis = -f.model.axis;
    tilt = std::acos(std::min(1.0, f.model.axis.dot(n)));
    // Standing, or lying with its axis one radius above the table (within 1 cm + 20 %).
    const bool lying = tilt > 0.5 * constants::pi<double> - prm.upright_max_angle;
    plausible = tilt < prm.upright_max_angle ||
                (lying && std::abs(n.dot(f.model.center) + sp.plane.d - f.model.radius) < 0.01 + 0.2 * f.model.radius);
  }
  if (!stands && (f.status != Status::ok || !plausible || tilt < prm.upright_max_angle)) {
    fit_cylinder_with_axis(pts, normals, n, rp, prm.radius_limits, 0.5, ws.fit, ws.standing);
    if (ws.standing.status == Status::ok) {
      f = ws.standing;  // f is ws.cylinder: a copy, each keeps its capacity
      stands = true;
    }
  }
  if (stands) {
    tilt = 0.0;
    plausible = true;
  }
}

// Points on the end discs of the finite cylinder (within `threshold` of a cap, inside the rim).
template <class Scalar>
Index cap_inliers(PointSpan<Scalar> pts, const Cylinder& cy, double threshold) {
  const double half = 0.5 * cy.height;
  Index caps = 0;
  for (Index i = 0; i < pts.cols(); ++i) {
    if (!is_valid_point(pts.col(i))) continue;
    const Eigen::Vector3d d = pts.col(i).template cast<double>() - cy.center;
    const double h = d.dot(cy.axis);
    const double rho = (d - h * cy.axis).norm();
    if (rho < cy.radius - threshold && std::abs(std::abs(h) - half) < threshold) ++caps;
  }
  return caps;
}

// The cylinder: its axis, its extent on the support when it stands, its side's and caps'
// inliers; the footprint's cylinder where the fit fails, is implausible or explains too little.
template <class Scalar>
Candidate cylinder_candidate(PointSpan<Scalar> pts, PointSpan<Scalar> normals, const ClusterShape& shape,
                             const SupportPlane& sp, const SceneParams& prm, const RansacParams& rp,
                             SceneWorkspace<Scalar>& ws) {
  Candidate c;
  c.cls = PrimitiveClass::cylinder;
  double tilt = 0.0;
  fit_cylinder_axis(pts, normals, sp, prm, rp, ws, tilt, c.plausible);
  const CylinderFit& f = ws.cylinder;
  c.status = f.status;
  c.cylinder = f.model;
  c.inliers = static_cast<Index>(f.inliers.size());
  c.rms = f.rms;
  if (f.status != Status::ok) {
    try_footprint_cylinder(pts, sp, shape, prm, ws, c);
    return c;
  }
  c.plausible = c.plausible && f.model.radius <= shape.extent;
  if (tilt < prm.upright_max_angle) {
    const Status stood = stand_on_support(pts, sp.plane, ws.heights, c.cylinder);
    c.plausible = c.plausible && stood == Status::ok && rests_on_support(shape, c.cylinder.height);
  }
  c.inliers += cap_inliers(pts, c.cylinder, prm.fit_threshold);
  if (!c.plausible || double(c.inliers) < prm.veto_min_inlier_fraction * double(pts.cols()))
    try_footprint_cylinder(pts, sp, shape, prm, ws, c);
  return c;
}

template <class Scalar>
Candidate fit_class(PrimitiveClass cls, PointSpan<Scalar> pts, PointSpan<Scalar> normals, const ClusterShape& shape,
                    const SupportPlane& sp, const SceneParams& prm, std::uint64_t seed, SceneWorkspace<Scalar>& ws) {
  RansacParams rp;
  rp.threshold = prm.fit_threshold;
  rp.seed = seed;
  switch (cls) {
    case PrimitiveClass::sphere: return sphere_candidate(pts, shape, sp, prm, rp, ws);
    case PrimitiveClass::cylinder: return cylinder_candidate(pts, normals, shape, sp, prm, rp, ws);
    case PrimitiveClass::box: break;
  }
  return box_candidate(pts, normals, shape, sp, prm, ws);
}

void set_pose(SceneObject& o, const SupportPlane& sp, const Eigen::Vector3d& viewpoint) {
  const Eigen::Vector3d& n = sp.plane.normal;
  switch (o.cls) {
    case PrimitiveClass::sphere: {
      const Eigen::Vector3d x = n.unitOrthogonal();
      o.pose.center = o.sphere.center;
      o.pose.orientation = frame_quaternion(x, n.cross(x), n);
      o.pose.dimensions = Eigen::Vector3d::Constant(2.0 * o.sphere.radius);
      break;
    }
    case PrimitiveClass::cylinder: {
      const Eigen::Vector3d& z = o.cylinder.axis;
      Eigen::Vector3d away = o.cylinder.center - viewpoint;
      away -= away.dot(z) * z;
      const Eigen::Vector3d x = away.norm() > 1e-9 ? Eigen::Vector3d(away.normalized()) : Eigen::Vector3d(z.unitOrthogonal());
      o.pose.center = o.cylinder.center;
      o.pose.orientation = frame_quaternion(x, z.cross(x), z);
      o.pose.dimensions = Eigen::Vector3d(2.0 * o.cylinder.radius, 2.0 * o.cylinder.radius, o.cylinder.height);
      break;
    }
    case PrimitiveClass::box:
      o.pose.center = o.box.center;
      o.pose.orientation = frame_quaternion(o.box.axes.col(0), o.box.axes.col(1), o.box.axes.col(2));
      o.pose.dimensions = o.box.extents;
      break;
  }
}

// A recycled object made new, keeping its index list's capacity.
void reset_object(SceneObject& o) {
  std::vector<Index> indices;
  indices.swap(o.indices);
  o = SceneObject{};
  indices.clear();
  o.indices.swap(indices);
}

}  // namespace

void reset(SceneResult& out, std::vector<SceneObject>& spare, Status status) {
  detail::resize_recycling(out.objects, 0, spare);
  reset(out.support);
  out.timing = SceneTiming{};
  out.normals_on_grid = false;
  out.organized = false;
  out.layout = Status::ok;
  out.status = status;
}

namespace {

// Whether a frame given as width x height is analysed as organized (out.organized, out.layout):
// only when its points sit on a pinhole grid of that width x height, since the grid's clusters
// and normals need pixel neighbours to be neighbours in space. The fit (ws.projection) carries
// from frame to frame for a fixed sensor, re-measured on the points above the support (those the
// grid's clusters and windows use: they need their slack, no other); see carry_grid_projection.
// ws.projection.holds: the fit holds within grid_max_slack (the normals may use the grid).
template <class Scalar>
bool organized_layout(PointSpan<Scalar> points, Index width, Index height, const SceneParams& prm,
                      SceneWorkspace<Scalar>& ws, SceneResult& out) {
  const std::vector<Index>& above = out.support.above;
  bool organized = width > 0 && height > 1;  // a single row is a list of points
  if (organized && (prm.use_grid || prm.grid_normals) && !above.empty()) {
    carry_grid_projection(points, width, height, Span<const Index>(above), prm.grid_max_slack, ws.projection);
    const GridProjection& fit = ws.projection.fit;
    if (!(fit.status == Status::ok && fit.slack <= prm.layout_max_slack)) {
      organized = false;  // a transposed frame, a wrong width: analysed as unorganized
      out.layout = Status::invalid_argument;
    }
  }
  out.organized = organized;
  return organized;
}

}  // namespace

namespace {

bool valid_scene_params(const SceneParams& prm) {
  return prm.cluster_tolerance > 0.0 && prm.min_cluster >= 1 && prm.max_cluster >= prm.min_cluster &&
         prm.fit_threshold > 0.0 && prm.grid_window >= 1 && prm.veto_min_inlier_fraction >= 0.0 &&
         prm.viewpoint.allFinite() && detail::thread_count(prm.execution, 1) != 0 && prm.grid_max_slack >= 0.0 &&
         prm.layout_max_slack >= 0.0 && prm.round_footprint > 0.0 && prm.confident_min_inliers >= 0.0 &&
         prm.confident_min_score >= 0.0 && prm.grid_normal_stride >= 1;
}

// A frame's shape: both 0 (an unorganized cloud), or a width x height holding every point.
bool valid_frame_shape(Index points, Index width, Index height) {
  if (width == 0 && height == 0) return true;
  return width > 0 && height > 0 && width * height == points;
}

// The objects standing on the support: clusters of its `above` points, on the image grid when
// the frame is organized (out.organized, out.layout), else through a kd-tree over those points.
template <class Scalar>
void cluster_objects(PointSpan<Scalar> points, Index width, Index height, const SceneParams& prm,
                     const NeighborIndexParams& tree_params, SceneWorkspace<Scalar>& ws, SceneResult& out) {
  ClusterParams cp;
  cp.tolerance = static_cast<Scalar>(prm.cluster_tolerance);
  cp.min_size = prm.min_cluster;
  cp.max_size = prm.max_cluster;
  Clusters& clusters = ws.clusters;
  const std::vector<Index>& above = out.support.above;
  const bool organized = organized_layout(points, width, height, prm, ws, out);
  if (above.empty()) {
    detail::resize_clusters(clusters.clusters, 0, ws.cluster.spare);
    clusters.status = Status::empty_input;
    return;
  }
  if (organized && prm.use_grid) {
    grid_clusters(points, width, height, Span<const Index>(above), cp, prm.grid_window, ws.cluster, clusters);
    return;
  }
  ws.above.resize(above.size());
  for (std::size_t k = 0; k < above.size(); ++k) ws.above[k] = points.col(above[k]);
  const Status built = ws.tree.build(make_point_span(ws.above), tree_params);
  if (built != Status::ok) {
    detail::resize_clusters(clusters.clusters, 0, ws.cluster.spare);
    clusters.status = built;
    return;
  }
  euclidean_clusters(make_point_span(ws.above), ws.tree, cp, ws.cluster, clusters);
  for (auto& c : clusters.clusters)
    for (Index& i : c.indices) i = above[static_cast<std::size_t>(i)];
}

// The object's descriptor, its normals on the image grid when out.normals_on_grid.
template <class Scalar>
Status describe_object(PointSpan<Scalar> points, Index width, Index height, const SceneObject& o,
                       PointSpan<Scalar> pts, const MlpModel& model, const SceneParams& prm, bool on_grid,
                       SceneWorkspace<Scalar>& ws, Descriptor& d) {
  const Vector3<Scalar> viewpoint = prm.viewpoint.cast<Scalar>();
  if (!on_grid) return ws.describer.describe(pts, model.settings, model.descriptor, d, viewpoint);
  const Status built = ws.grid.build(points, width, height, Span<const Index>(o.indices), ws.projection.fit);
  if (built != Status::ok) return built;
  return ws.describer.describe(pts, model.settings, model.descriptor, d, viewpoint, ws.grid);
}

// The primitive of the MLP's class, or, when its fit fails, explains too little or cannot stand
// on the support (the veto), the best plausible fit of the other classes: the one with the most
// inliers, and with more than the vetoed one when that one only explained too little.
template <class Scalar>
Candidate fit_with_veto(PrimitiveClass cls, PointSpan<Scalar> pts, PointSpan<Scalar> nrm, const ClusterShape& shape,
                        const SupportPlane& support, const SceneParams& prm, std::uint64_t seed,
                        SceneWorkspace<Scalar>& ws, Veto& veto_out) {
  const double min_inliers = prm.veto_min_inlier_fraction * double(pts.cols());
  Candidate best = fit_class(cls, pts, nrm, shape, support, prm, seed, ws);
  const Veto veto = best.status != Status::ok         ? Veto::fit_failed
                    : double(best.inliers) < min_inliers ? Veto::few_inliers
                    : !best.plausible                   ? Veto::implausible_pose
                                                        : Veto::none;
  if (veto == Veto::none) return best;
  Candidate alt_best;
  bool any = false;
  for (const PrimitiveClass c : {PrimitiveClass::box, PrimitiveClass::cylinder, PrimitiveClass::sphere}) {
    if (c == cls) continue;
    const Candidate alt = fit_class(c, pts, nrm, shape, support, prm, seed, ws);
    if (alt.status == Status::ok && alt.plausible && double(alt.inliers) >= min_inliers &&
        (!any || alt.inliers > alt_best.inliers)) {
      alt_best = alt;
      any = true;
    }
  }
  if (any && (veto != Veto::few_inliers || alt_best.inliers > best.inliers)) {
    veto_out = veto;
    return alt_best;
  }
  return best;
}

// The chosen primitive into the scene object: its class, fit, plausibility, confidence and pose.
void adopt(const Candidate& best, const SupportPlane& support, const SceneParams& prm, SceneObject& o) {
  const double count = double(o.indices.size());
  o.cls = best.cls;
  o.fit_status = best.status;
  o.plausible = best.status == Status::ok && best.plausible && double(best.inliers) >= prm.veto_min_inlier_fraction * count;
  o.confident = o.plausible && double(best.inliers) >= prm.confident_min_inliers * count &&
                o.classification.scores[static_cast<std::size_t>(best.cls)] >= prm.confident_min_score;
  o.sphere = best.sphere;
  o.cylinder = best.cylinder;
  o.box = best.box;
  o.inliers = best.inliers;
  o.rms = best.rms;
  if (o.fit_status == Status::ok) set_pose(o, support, prm.viewpoint);
}

// One cluster: its descriptor, class, primitive and pose.
template <class Scalar>
void analyze_object(PointSpan<Scalar> points, Index width, Index height, std::size_t ci, const MlpModel& model,
                    const SceneParams& prm, SceneWorkspace<Scalar>& ws, SceneResult& out) {
  SceneObject& o = out.objects[ci];
  reset_object(o);
  o.id = static_cast<Index>(ci);
  const std::vector<Index>& members = ws.clusters.clusters[ci].indices;
  o.indices.assign(members.begin(), members.end());
  ws.local.resize(o.indices.size());
  for (std::size_t k = 0; k < o.indices.size(); ++k) ws.local[k] = points.col(o.indices[k]);
  const PointSpan<Scalar> pts = make_point_span(ws.local);
  o.centroid = pts.template cast<double>().rowwise().mean();

  auto t0 = Clock::now();
  Descriptor d;
  const Status ds = describe_object(points, width, height, o, pts, model, prm, out.normals_on_grid, ws, d);
  out.timing.features += ms_since(t0);
  t0 = Clock::now();
  if (ds == Status::ok) o.classification = classify(model, d);
  else o.classification.status = ds;
  out.timing.classify += ms_since(t0);
  if (o.classification.status != Status::ok) {
    o.fit_status = o.classification.status;
    return;
  }

  t0 = Clock::now();
  const PointSpan<Scalar> nrm = ws.describer.last_normals();
  const std::uint64_t seed = prm.seed + 7919u * static_cast<std::uint64_t>(ci);
  const ClusterShape shape = shape_of(pts, out.support.plane, ws.heights);
  Candidate best = fit_with_veto(o.classification.cls, pts, nrm, shape, out.support, prm, seed, ws, o.veto);
  if (prefer_round_footprint(pts, out.support, shape, prm, ws, best)) o.veto = Veto::round_footprint;
  out.timing.fit += ms_since(t0);
  adopt(best, out.support, prm, o);
}

}  // namespace

template <class Scalar>
void analyze_table_top(PointSpan<Scalar> points, Index width, Index height, const SceneParams& prm,
                       SceneWorkspace<Scalar>& ws, SceneResult& out) {
  const auto t_start = Clock::now();
  out.status = Status::ok;
  out.timing = SceneTiming{};
  out.normals_on_grid = false;
  out.organized = false;
  out.layout = Status::ok;
  if (!valid_scene_params(prm) || !valid_frame_shape(static_cast<Index>(points.cols()), width, height)) {
    reset(out, ws.spare_objects, Status::invalid_argument);  // nothing from the last frame stays
    return;
  }
  const MlpModel& model = prm.model ? *prm.model : builtin_model(prm.descriptor);
  NeighborIndexParams tree_params;
  tree_params.backend = prm.tree;

  auto t0 = Clock::now();
  find_support_plane(points, prm.support, ws.support, out.support);
  out.timing.support_plane = ms_since(t0);
  if (out.support.status != Status::ok) {
    detail::resize_recycling(out.objects, 0, ws.spare_objects);
    out.status = out.support.status;
    out.timing.total = ms_since(t_start);
    return;
  }

  t0 = Clock::now();
  cluster_objects(points, width, height, prm, tree_params, ws, out);
  out.timing.clusters = ms_since(t0);
  // The normals on the image grid when the frame is a pinhole grid within grid_max_slack (the
  // layout's fit). Either way the windows hold every neighbour, so the neighbourhoods do not
  // depend on which search finds them.
  out.normals_on_grid = out.organized && prm.grid_normals && !ws.clusters.clusters.empty() && ws.projection.holds;

  ws.describer.set_tree_params(tree_params);
  ws.describer.set_execution(prm.execution);
  ws.describer.set_grid_stride(prm.grid_normal_stride);
  detail::resize_recycling(out.objects, ws.clusters.clusters.size(), ws.spare_objects);
  for (std::size_t ci = 0; ci < ws.clusters.clusters.size(); ++ci)
    analyze_object(points, width, height, ci, model, prm, ws, out);
  out.timing.total = ms_since(t_start);
}

template <class Scalar>
SceneResult analyze_table_top(PointSpan<Scalar> points, Index width, Index height, const SceneParams& prm) {
  SceneWorkspace<Scalar> ws;
  SceneResult out;
  analyze_table_top(points, width, height, prm, ws, out);
  return out;
}

#define SURFGRASP_INSTANTIATE_SCENE(S)                                                                \
  template SceneResult analyze_table_top<S>(PointSpan<S>, Index, Index, const SceneParams&);         \
  template void analyze_table_top<S>(PointSpan<S>, Index, Index, const SceneParams&, SceneWorkspace<S>&, \
                                     SceneResult&);
SURFGRASP_INSTANTIATE_SCENE(float)
#if SURFGRASP_WITH_DOUBLE
SURFGRASP_INSTANTIATE_SCENE(double)
#endif
#undef SURFGRASP_INSTANTIATE_SCENE

}  // namespace surfgrasp
