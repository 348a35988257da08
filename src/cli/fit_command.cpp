// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// `surfgrasp fit`: RANSAC + refinement of one primitive on one cluster.
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/fit/box.hpp"
#include "surfgrasp/fit/primitives.hpp"
#include "util.hpp"

namespace surfgrasp::cli {
namespace {

RadiusLimits parse_limits(const std::string& s) {
  std::istringstream in(s);
  double a = 0, b = 0;
  char comma = 0;
  if (!(in >> a >> comma >> b) || comma != ',' || !in.eof() || !(a > 0.0) || !(b >= a))
    throw CommandError{"--radius-limits: expected a,b with 0 < a <= b (m), got '" + s + "'"};
  return RadiusLimits{a, b};
}


template <int N>
nlohmann::json matrix(const Eigen::Matrix<double, N, N>& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < N; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < N; ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

template <class Fit>
void common(nlohmann::json& j, const Fit& f, const char* what) {
  if (f.status != Status::ok) throw CommandError{std::string(what) + ": no fit (" + to_string(f.status) + ")"};
  j["inliers"] = f.inliers.size();
  j["rms"] = f.rms;
  j["iterations"] = f.iterations;
}

// --plane a,b,c,d: the support, its normal made unit.
Plane parse_plane(const std::string& text) {
  std::istringstream in(text);
  double v[4];
  char c1 = 0, c2 = 0, c3 = 0;
  if (!(in >> v[0] >> c1 >> v[1] >> c2 >> v[2] >> c3 >> v[3]) || c1 != ',' || c2 != ',' || c3 != ',' || !in.eof())
    throw CommandError{"--plane: expected a,b,c,d, got '" + text + "'"};
  Plane support;
  support.normal = Eigen::Vector3d(v[0], v[1], v[2]);
  const double len = support.normal.norm();
  if (!(len > 0.0) || !std::isfinite(v[3])) throw CommandError{"--plane: the normal a,b,c must be non-zero"};
  support.normal /= len;
  support.d = v[3] / len;
  return support;
}

// Normals from radius neighbourhoods (the box's and the cylinder's fits need them).
Normals<float> cluster_normals(PointSpan<float> span, const FitOptions& o) {
  NeighborIndex<float> tree;
  check(tree.build(span), o.cluster + ": kd-tree");
  return estimate_normals(span, RadiusSearch<float>{tree, static_cast<float>(o.normals_radius)});
}

void fit_box_json(PointSpan<float> span, const FitOptions& o, const RansacParams& rp, nlohmann::json& j) {
  const Normals<float> n = cluster_normals(span, o);
  BoxFitParams bp;
  bp.threshold = rp.threshold;
  const BoxFit f = o.plane ? fit_box(span, make_point_span(n.normals), parse_plane(*o.plane), bp)
                           : fit_box(span, make_point_span(n.normals), Eigen::Vector3d::Zero(), bp, o.seed);
  common(j, f, o.cluster.c_str());
  const auto& m = f.model;
  j["center"] = vec(m.center);
  j["axes"] = {vec(m.axes.col(0)), vec(m.axes.col(1)), vec(m.axes.col(2))};
  j["extents"] = vec(m.extents);
  const Eigen::Quaterniond q(m.axes);
  j["orientation"] = {q.w(), q.x(), q.y(), q.z()};
  const char* faces[] = {"+x", "-x", "+y", "-y", "top"};
  nlohmann::json seen = nlohmann::json::array();
  for (int b = 0; b < 5; ++b)
    if (f.faces_seen & (1u << b)) seen.push_back(faces[b]);
  j["faces_seen"] = seen;
  nlohmann::json cov = nlohmann::json::array();
  for (int r = 0; r < 6; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 6; ++c) row.push_back(number_or_null(f.covariance(r, c)));
    cov.push_back(row);
  }
  j["covariance"] = {{"parameters", {"yaw", "face_+x", "face_-x", "face_+y", "face_-y", "height"}}, {"matrix", cov}};
}

void fit_cylinder_json(PointSpan<float> span, const FitOptions& o, const RansacParams& rp, const RadiusLimits& limits,
                       nlohmann::json& j) {
  const Normals<float> n = cluster_normals(span, o);
  const CylinderFit f = fit_cylinder(span, make_point_span(n.normals), rp, limits);
  common(j, f, o.cluster.c_str());
  const auto& m = f.model;
  j["coefficients"] = {m.point.x(), m.point.y(), m.point.z(), m.axis.x(), m.axis.y(), m.axis.z(), m.radius};
  j["center"] = vec(m.center);
  j["axis"] = vec(m.axis);
  j["radius"] = m.radius;
  j["height"] = m.height;
  j["covariance"] = {{"parameters", {"shift_e1", "shift_e2", "tilt_e1", "tilt_e2", "r"}},
                     {"matrix", matrix<5>(f.covariance)}};
}

}  // namespace

int run_fit(const FitOptions& o) {
  const io::Cloud cloud = load_cloud(o.cluster);
  const Matrix3Xf pts = points_in_metres(cloud, o.cluster);
  const auto span = make_point_span(pts);
  RansacParams rp;
  rp.seed = o.seed;
  rp.threshold = o.threshold.value_or(o.model == "plane" || o.model == "box" ? 0.01 : 0.005);
  const RadiusLimits limits = o.radius_limits ? parse_limits(*o.radius_limits) : RadiusLimits{};
  nlohmann::json j;
  j["file"] = o.cluster;
  j["model"] = o.model;
  const auto t0 = Clock::now();
  if (o.model == "plane") {
    const PlaneFit f = fit_plane(span, rp);
    common(j, f, o.cluster.c_str());
    const auto& m = f.model;
    j["coefficients"] = {m.normal.x(), m.normal.y(), m.normal.z(), m.d};
    j["normal"] = vec(m.normal);
    j["d"] = m.d;
    j["covariance"] = {{"parameters", {"tilt_e1", "tilt_e2", "offset"}}, {"matrix", matrix<3>(f.covariance)}};
  } else if (o.model == "sphere") {
    const SphereFit f = fit_sphere(span, rp, limits);
    common(j, f, o.cluster.c_str());
    const auto& m = f.model;
    j["coefficients"] = {m.center.x(), m.center.y(), m.center.z(), m.radius};
    j["center"] = vec(m.center);
    j["radius"] = m.radius;
    j["covariance"] = {{"parameters", {"cx", "cy", "cz", "r"}}, {"matrix", matrix<4>(f.covariance)}};
  } else if (o.model == "box") {
    fit_box_json(span, o, rp, j);
  } else {
    fit_cylinder_json(span, o, rp, limits, j);
  }
  j["timing_ms"] = ms_since(t0);
  print_json(j);
  return 0;
}

}  // namespace surfgrasp::cli
