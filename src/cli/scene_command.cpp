// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// `surfgrasp scene` (a table-top frame to objects, classes, primitives and poses; --png draws it)
// and `surfgrasp render --scene` (simulated table-top frames with their ground truth).

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "image.hpp"
#include "surfgrasp/classify/model_io.hpp"
#include "surfgrasp/grasp/intent.hpp"
#include "surfgrasp/grasp/ranking.hpp"
#include "surfgrasp/io/pcd.hpp"
#include "surfgrasp/scene/table_top.hpp"
#include "surfgrasp/sim/scenes.hpp"
#include "util.hpp"

namespace surfgrasp::cli {
namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json quat(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

std::vector<double> parse_numbers(const std::string& s, std::size_t count, const std::string& what) {
  std::vector<double> v;
  std::istringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(x))
      throw CommandError{what + ": '" + item + "' is not a number"};
    v.push_back(x);
  }
  if (v.size() != count) throw CommandError{what + ": expected " + std::to_string(count) + " comma-separated numbers, got '" + s + "'"};
  return v;
}

nlohmann::json primitive_json(const SceneObject& o) {
  nlohmann::json p;
  p["type"] = to_string(o.cls);
  switch (o.cls) {
    case PrimitiveClass::sphere:
      p["center"] = vec(o.sphere.center);
      p["radius"] = o.sphere.radius;
      break;
    case PrimitiveClass::cylinder:
      p["center"] = vec(o.cylinder.center);
      p["axis"] = vec(o.cylinder.axis);
      p["radius"] = o.cylinder.radius;
      p["height"] = o.cylinder.height;
      break;
    case PrimitiveClass::box:
      p["center"] = vec(o.box.center);
      p["axes"] = {vec(o.box.axes.col(0)), vec(o.box.axes.col(1)), vec(o.box.axes.col(2))};
      p["extents"] = vec(o.box.extents);
      break;
  }
  p["inliers"] = o.inliers;
  p["rms"] = o.rms;
  return p;
}

// --- the picture -------------------------------------------------------------------------------
// A virtual pinhole framing the cloud (so that any camera-frame cloud fills the picture); points
// splatted with a z-buffer; the primitives as wireframes over them.
struct View {
  double f = 525.0, cx = 320.0, cy = 240.0;
  int w = 640, h = 480;
  bool project(const Eigen::Vector3d& p, double& u, double& v) const {
    if (!(p.z() > 1e-3)) return false;
    u = f * p.x() / p.z() + cx;
    v = f * p.y() / p.z() + cy;
    return true;
  }
};

// Frames the points of `subset` (all points when it is empty).
View frame_view(const Matrix3Xf& pts, const std::vector<Index>& subset) {
  std::vector<double> xs, ys;
  const Index n = subset.empty() ? static_cast<Index>(pts.cols()) : static_cast<Index>(subset.size());
  for (Index k = 0; k < n; ++k) {
    const Index i = subset.empty() ? k : subset[static_cast<std::size_t>(k)];
    if (!is_finite_point(pts.col(i)) || !(pts(2, i) > 0.05f)) continue;
    xs.push_back(pts(0, i) / pts(2, i));
    ys.push_back(pts(1, i) / pts(2, i));
  }
  View v;
  if (xs.size() < 10) return v;
  const auto q = [](std::vector<double>& a, double t) {
    const auto k = static_cast<std::size_t>(t * double(a.size() - 1));
    std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(k), a.end());
    return a[k];
  };
  const double x0 = q(xs, 0.002), x1 = q(xs, 0.998), y0 = q(ys, 0.002), y1 = q(ys, 0.998);
  v.f = std::min(0.94 * v.w / std::max(x1 - x0, 1e-6), 0.82 * v.h / std::max(y1 - y0, 1e-6));
  v.cx = 0.5 * v.w - v.f * 0.5 * (x0 + x1);
  v.cy = 0.5 * v.h - v.f * 0.5 * (y0 + y1);
  return v;
}

Rgb class_colour(PrimitiveClass c, int shade) {
  const int k = shade % 3 * 25;
  switch (c) {
    case PrimitiveClass::box: return Rgb{255, static_cast<std::uint8_t>(140 + k), 30};
    case PrimitiveClass::cylinder: return Rgb{40, static_cast<std::uint8_t>(170 + k), 60};
    case PrimitiveClass::sphere: return Rgb{static_cast<std::uint8_t>(190 + k), 60, 200};
  }
  return Rgb{0, 0, 0};
}

Rgb darker(Rgb c) { return Rgb{static_cast<std::uint8_t>(c.r / 2), static_cast<std::uint8_t>(c.g / 2), static_cast<std::uint8_t>(c.b / 2)}; }

void polyline(Image& img, const View& v, const std::vector<Eigen::Vector3d>& pts, Rgb c, bool closed) {
  for (std::size_t k = 0; k + 1 < pts.size() + (closed ? 1 : 0); ++k) {
    double u0, v0, u1, v1;
    if (v.project(pts[k], u0, v0) && v.project(pts[(k + 1) % pts.size()], u1, v1)) img.line(u0, v0, u1, v1, c, 2);
  }
}

std::vector<Eigen::Vector3d> circle(const Eigen::Vector3d& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < 48; ++k) {
    const double t = 2.0 * 3.141592653589793 * k / 48.0;
    out.push_back(c + r * (std::cos(t) * a + std::sin(t) * b));
  }
  return out;
}

void draw_primitive(Image& img, const View& v, const SceneObject& o, Rgb c) {
  if (o.fit_status != Status::ok) return;
  switch (o.cls) {
    case PrimitiveClass::sphere: {
      // The outline as seen from the sensor, and the equator.
      const Eigen::Vector3d view = o.sphere.center.normalized();
      const Eigen::Vector3d a = view.unitOrthogonal(), b = view.cross(a);
      polyline(img, v, circle(o.sphere.center, a, b, o.sphere.radius), c, true);
      break;
    }
    case PrimitiveClass::cylinder: {
      const Eigen::Vector3d& z = o.cylinder.axis;
      const Eigen::Vector3d a = z.unitOrthogonal(), b = z.cross(a);
      const Eigen::Vector3d lo = o.cylinder.center - 0.5 * o.cylinder.height * z, hi = o.cylinder.center + 0.5 * o.cylinder.height * z;
      polyline(img, v, circle(lo, a, b, o.cylinder.radius), c, true);
      polyline(img, v, circle(hi, a, b, o.cylinder.radius), c, true);
      // The two silhouette lines: where the surface is seen edge-on.
      Eigen::Vector3d side = z.cross(o.cylinder.center).normalized() * o.cylinder.radius;
      for (const double s : {-1.0, 1.0}) polyline(img, v, {lo + s * side, hi + s * side}, c, false);
      break;
    }
    case PrimitiveClass::box: {
      std::array<Eigen::Vector3d, 8> corner;
      for (int k = 0; k < 8; ++k) {
        const Eigen::Vector3d s((k & 1) ? 0.5 : -0.5, (k & 2) ? 0.5 : -0.5, (k & 4) ? 0.5 : -0.5);
        corner[static_cast<std::size_t>(k)] = o.box.center + o.box.axes * s.cwiseProduct(o.box.extents);
      }
      for (int a = 0; a < 8; ++a)
        for (int bit = 1; bit < 8; bit <<= 1)
          if (!(a & bit)) polyline(img, v, {corner[static_cast<std::size_t>(a)], corner[static_cast<std::size_t>(a | bit)]}, c, false);
      break;
    }
  }
}

// The packed rgb / rgba colours of a PCL cloud (bytes b, g, r, a of a 4-byte field), if it has them.
std::vector<Rgb> cloud_colours(const io::Cloud& cloud) {
  int f = cloud.field_index("rgba");
  if (f < 0) f = cloud.field_index("rgb");
  std::vector<Rgb> out;
  if (f < 0 || cloud.fields[static_cast<std::size_t>(f)].size != 4) return out;
  const std::size_t off = cloud.field_offset(f), stride = cloud.point_size();
  out.resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const std::uint8_t* b = cloud.data.data() + i * stride + off;
    out[i] = Rgb{b[2], b[1], b[0]};
  }
  return out;
}

void draw_grasp(Image& img, const View& v, const Grasp& g, bool selected) {
  const Rgb arrow = selected ? Rgb{200, 0, 0} : Rgb{120, 60, 60};
  const Rgb fingers = selected ? Rgb{0, 60, 220} : Rgb{70, 90, 150};
  const int t = selected ? 3 : 2;
  double u0, v0, u1, v1;
  // The approach: from the pre-grasp to the grasp point, with a head.
  if (v.project(g.pregrasp, u0, v0) && v.project(g.position, u1, v1)) {
    img.line(u0, v0, u1, v1, arrow, t);
    const Eigen::Vector3d back = g.position - 0.025 * g.approach;
    for (const double s : {-1.0, 1.0}) {
      double ua, va;
      if (v.project(back + s * 0.012 * g.closing, ua, va)) img.line(ua, va, u1, v1, arrow, t);
    }
  }
  // The closing: the two fingertips' positions, joined.
  const Eigen::Vector3d a = g.position - 0.5 * g.width * g.closing, b = g.position + 0.5 * g.width * g.closing;
  if (v.project(a, u0, v0) && v.project(b, u1, v1)) {
    img.line(u0, v0, u1, v1, fingers, t);
    img.fill_rect(static_cast<int>(u0) - 3, static_cast<int>(v0) - 3, static_cast<int>(u0) + 4, static_cast<int>(v0) + 4, fingers);
    img.fill_rect(static_cast<int>(u1) - 3, static_cast<int>(v1) - 3, static_cast<int>(u1) + 4, static_cast<int>(v1) + 4, fingers);
  }
}

void write_scene_png(const std::string& path, const Matrix3Xf& pts, const std::vector<Rgb>& colours,
                     const SceneResult& r, const std::vector<std::vector<RankedGrasp>>& grasps, int selected,
                     const std::string& title) {
  // Frame the table and the objects (not the whole room).
  std::vector<Index> framed = r.support.inliers;
  for (const SceneObject& o : r.objects) framed.insert(framed.end(), o.indices.begin(), o.indices.end());
  const View v = frame_view(pts, framed);
  Image img(v.w, v.h, Rgb{250, 250, 250});
  std::vector<float> depth(static_cast<std::size_t>(v.w * v.h), std::numeric_limits<float>::infinity());
  // 0 background, 1 table, 2 + object index
  std::vector<int> role(static_cast<std::size_t>(pts.cols()), 0);
  for (const Index i : r.support.inliers) role[static_cast<std::size_t>(i)] = 1;
  for (std::size_t k = 0; k < r.objects.size(); ++k)
    for (const Index i : r.objects[k].indices) role[static_cast<std::size_t>(i)] = 2 + static_cast<int>(k);
  float zmin = std::numeric_limits<float>::infinity(), zmax = 0.0f;
  for (Index i = 0; i < pts.cols(); ++i)
    if (is_finite_point(pts.col(i)) && pts(2, i) > 0.0f) {
      zmin = std::min(zmin, pts(2, i));
      zmax = std::max(zmax, pts(2, i));
    }
  const int splat = std::max(1, static_cast<int>(std::lround(v.f / 525.0)));
  for (Index i = 0; i < pts.cols(); ++i) {
    double u, w;
    if (!is_finite_point(pts.col(i)) || !v.project(pts.col(i).cast<double>(), u, w)) continue;
    const int role_i = role[static_cast<std::size_t>(i)];
    Rgb c;
    if (role_i == 0 && !colours.empty()) {  // the sensor's colour, faded
      const Rgb k = colours[static_cast<std::size_t>(i)];
      c = Rgb{static_cast<std::uint8_t>(128 + k.r / 2), static_cast<std::uint8_t>(128 + k.g / 2),
              static_cast<std::uint8_t>(128 + k.b / 2)};
    } else if (role_i == 0) {
      const auto g = static_cast<std::uint8_t>(200 - 110 * (pts(2, i) - zmin) / std::max(1e-3f, zmax - zmin));
      c = Rgb{g, g, g};
    } else if (role_i == 1) {
      c = Rgb{150, 185, 230};
    } else {
      const SceneObject& o = r.objects[static_cast<std::size_t>(role_i - 2)];
      c = o.fit_status == Status::ok || o.classification.status == Status::ok ? class_colour(o.cls, static_cast<int>(o.id))
                                                                               : Rgb{230, 220, 40};
    }
    const int x0 = static_cast<int>(u), y0 = static_cast<int>(w);
    for (int dy = 0; dy <= splat; ++dy)
      for (int dx = 0; dx <= splat; ++dx) {
        const int x = x0 + dx, y = y0 + dy;
        if (x < 0 || y < 0 || x >= v.w || y >= v.h) continue;
        float& d = depth[static_cast<std::size_t>(y * v.w + x)];
        if (pts(2, i) >= d) continue;
        d = pts(2, i);
        img.set(x, y, c);
      }
  }
  for (const SceneObject& o : r.objects) draw_primitive(img, v, o, darker(class_colour(o.cls, static_cast<int>(o.id))));
  // Each object's best collision-free grasp; the selected one stronger.
  for (std::size_t k = 0; k < grasps.size() && k < r.objects.size(); ++k)
    if (!grasps[k].empty() && grasps[k][0].collision_free)
      draw_grasp(img, v, grasps[k][0].grasp, static_cast<int>(k) == selected);
  std::vector<std::array<int, 4>> placed;  // label boxes x0, y0, x1, y1
  for (const SceneObject& o : r.objects) {
    // The label goes just above the object's highest pixel, centred on its centroid.
    double u, w, top = std::numeric_limits<double>::infinity();
    if (!v.project(o.centroid, u, w)) continue;
    for (const Index i : o.indices) {
      double ui, wi;
      if (v.project(pts.col(i).cast<double>(), ui, wi)) top = std::min(top, wi);
    }
    std::ostringstream label;
    label << "#" << o.id << " " << (o.classification.status == Status::ok ? to_string(o.cls) : "?");
    if (o.classification.status == Status::ok) {
      label.precision(2);
      label << std::fixed << " " << o.classification.scores[static_cast<std::size_t>(o.classification.cls)];
    }
    if (o.veto != Veto::none) label << " (fit)";
    if (!o.plausible) label << " ?";
    const int tw = Image::text_width(label.str(), 2);
    int x = static_cast<int>(u) - tw / 2, y = static_cast<int>(std::max(24.0, top - 20.0));
    x = std::clamp(x, 2, std::max(2, v.w - tw - 2));
    // Move up past the labels already placed that it would cover.
    for (bool moved = true; moved;) {
      moved = false;
      for (const auto& b : placed)
        if (x < b[2] && x + tw > b[0] && y < b[3] && y + 18 > b[1]) {
          y = b[1] - 19;
          moved = true;
        }
    }
    placed.push_back({x - 2, y - 2, x + tw + 2, y + 16});
    img.fill_rect(x - 2, y - 2, x + tw + 2, y + 16, Rgb{255, 255, 255});
    img.text(x, y, label.str(), Rgb{20, 20, 20}, 2);
  }
  img.fill_rect(0, 0, v.w, 22, Rgb{255, 255, 255});
  img.text(6, 4, title, Rgb{20, 20, 20}, 2);
  const char* names[] = {"box", "cylinder", "sphere", "table"};
  const Rgb swatches[] = {class_colour(PrimitiveClass::box, 0), class_colour(PrimitiveClass::cylinder, 0),
                          class_colour(PrimitiveClass::sphere, 0), Rgb{150, 185, 230}};
  int x = 6;
  for (int k = 0; k < 4; ++k) {
    img.fill_rect(x, v.h - 18, x + 12, v.h - 6, swatches[k]);
    img.text(x + 16, v.h - 20, names[k], Rgb{20, 20, 20}, 2);
    x += 30 + Image::text_width(names[k], 2);
  }
  if (!img.write_png(path)) throw CommandError{path + ": cannot write the picture"};
}

}  // namespace

// The whole stage on one file: the scene, its grasps ranked for the arm, the selection.
struct SceneRun {
  io::Cloud cloud;
  Matrix3Xf pts;
  SerialChain arm;
  std::optional<Eigen::Isometry3d> camera_pose;  // given
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();
  SceneResult r;
  std::vector<std::vector<RankedGrasp>> ranked;
  int sel_object = -1, sel_grasp = -1;
  double grasps_ms = 0.0;
};

SceneRun compute_scene(const SceneOptions& o) {
  SceneRun run;
  run.cloud = load_cloud(o.scene);
  const io::Cloud& cloud = run.cloud;
  run.pts = cloud.xyz<float>();
  const Matrix3Xf& pts = run.pts;
  SerialChain& arm = run.arm;
  std::optional<Eigen::Isometry3d>& camera_pose = run.camera_pose;
  if (!arm_by_name(o.arm.c_str(), arm)) throw CommandError{"--arm: unknown arm '" + o.arm + "'"};
  if (o.camera_pose) {
    const std::vector<double> v = parse_numbers(*o.camera_pose, 7, "--camera-pose");
    const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (!(q.norm() > 1e-9)) throw CommandError{"--camera-pose: the quaternion qw,qx,qy,qz is zero"};
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    camera_pose = T;
  }
  SceneParams prm;
  prm.descriptor = o.descriptor == "gpcsd" ? DescriptorKind::gpcsd : DescriptorKind::grsd;
  prm.seed = o.seed;
  prm.cluster_tolerance = o.tolerance;
  prm.use_grid = o.clusters == "grid";
  prm.grid_window = o.grid_window;
  MlpModel model;
  if (!o.model.empty()) {
    if (const ModelResult m = load_model(o.model, model); !m) throw CommandError{m.message};
    if (model.descriptor != prm.descriptor && o.descriptor_given)
      throw CommandError{o.model + ": a " + std::string(to_string(model.descriptor)) + " model, not " + o.descriptor};
    prm.descriptor = model.descriptor;
    prm.model = &model;
  }
  if (o.up) {
    const std::vector<double> u = parse_numbers(*o.up, 3, "--up");
    prm.support.up = Eigen::Vector3d(u[0], u[1], u[2]);
    if (!(prm.support.up.norm() > 0.0)) throw CommandError{"--up: the zero vector has no direction"};
    prm.support.up.normalize();
  }
  run.r = analyze_table_top(make_point_span(pts), static_cast<Index>(cloud.width),
                                          static_cast<Index>(cloud.height), prm);
  const SceneResult& r = run.r;
  if (r.status != Status::ok)
    throw CommandError{o.scene + ": no supporting plane found (" + std::string(to_string(r.status)) + ")"};
  // Grasps: candidates per object, checked and ranked for the arm (docs/grasps.md).
  const auto t_grasps = Clock::now();
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();
  double weight = 0.0;
  for (const SceneObject& ob : r.objects)
    if (ob.plausible) {
      middle += double(ob.indices.size()) * ob.centroid;
      weight += double(ob.indices.size());
    }
  middle = weight > 0.0 ? Eigen::Vector3d(middle / weight) : Eigen::Vector3d::Constant(std::nan(""));
  run.T_base_camera = camera_pose ? *camera_pose : default_camera_pose(r.support.plane, middle);
  const Eigen::Isometry3d& T_base_camera = run.T_base_camera;
  Matrix3Xf above(3, static_cast<Index>(r.support.above.size()));
  for (std::size_t k = 0; k < r.support.above.size(); ++k) above.col(static_cast<Index>(k)) = pts.col(r.support.above[k]);
  KdTree<float> tree;
  if (above.cols() > 0) check(tree.build(make_point_span(above)), o.scene + ": kd-tree");
  const GraspParams gp;
  std::vector<std::vector<RankedGrasp>>& ranked = run.ranked;
  ranked.resize(r.objects.size());
  int& sel_object = run.sel_object;
  int& sel_grasp = run.sel_grasp;
  double sel_kappa = -1.0;
  for (std::size_t k = 0; k < r.objects.size(); ++k) {
    std::vector<Grasp> cand;
    grasp_candidates(r.objects[k], r.support.plane.normal, Eigen::Vector3d::Zero(), gp, cand);
    ranked[k] = rank_grasps(cand, arm, T_base_camera, r.support.plane, make_point_span(above), tree, gp.gripper);
    if (!ranked[k].empty() && ranked[k][0].collision_free && ranked[k][0].kappa > sel_kappa &&
        r.objects[k].plausible) {
      sel_kappa = ranked[k][0].kappa;
      sel_object = static_cast<int>(k);
      sel_grasp = 0;
    }
  }
  run.grasps_ms = ms_since(t_grasps);
  return run;
}

int run_scene(const SceneOptions& o) {
  const SceneRun run = compute_scene(o);
  const SceneResult& r = run.r;
  const Matrix3Xf& pts = run.pts;
  const io::Cloud& cloud = run.cloud;
  const SerialChain& arm = run.arm;
  const auto& camera_pose = run.camera_pose;
  const Eigen::Isometry3d& T_base_camera = run.T_base_camera;
  const auto& ranked = run.ranked;
  const int sel_object = run.sel_object, sel_grasp = run.sel_grasp;
  const double grasps_ms = run.grasps_ms;
  nlohmann::json j;
  j["file"] = o.scene;
  const Plane& pl = r.support.plane;
  j["plane"] = {{"coefficients", {pl.normal.x(), pl.normal.y(), pl.normal.z(), pl.d}},
                {"inliers", r.support.inliers.size()},
                {"rms", r.support.rms},
                {"above", r.support.above.size()}};
  nlohmann::json objects = nlohmann::json::array();
  for (const SceneObject& ob : r.objects) {
    nlohmann::json jo;
    jo["id"] = ob.id;
    jo["points"] = ob.indices.size();
    jo["centroid"] = vec(ob.centroid);
    if (ob.classification.status == Status::ok) {
      jo["class"] = to_string(ob.cls);
      jo["mlp_class"] = to_string(ob.classification.cls);
      jo["scores"] = {{"box", ob.classification.scores[0]},
                      {"cylinder", ob.classification.scores[1]},
                      {"sphere", ob.classification.scores[2]}};
    } else {
      jo["class"] = nullptr;
      jo["mlp_class"] = nullptr;
      jo["scores"] = nullptr;
    }
    jo["veto"] = to_string(ob.veto);
    jo["plausible"] = ob.plausible;
    jo["fit_status"] = to_string(ob.fit_status);
    if (ob.fit_status == Status::ok) {
      jo["primitive"] = primitive_json(ob);
      jo["pose"] = {{"position", vec(ob.pose.center)},
                    {"orientation", quat(ob.pose.orientation)},
                    {"dimensions", vec(ob.pose.dimensions)}};
    } else {
      jo["primitive"] = nullptr;
      jo["pose"] = nullptr;
    }
    nlohmann::json grasps = nlohmann::json::array();
    for (const RankedGrasp& rg : ranked[static_cast<std::size_t>(&ob - r.objects.data())]) {
      const Grasp& g = rg.grasp;
      grasps.push_back({{"type", to_string(g.type)},
                        {"position", vec(g.position)},
                        {"orientation", quat(g.orientation)},
                        {"approach", vec(g.approach)},
                        {"closing", vec(g.closing)},
                        {"width", g.width},
                        {"pregrasp", vec(g.pregrasp)},
                        {"kappa", rg.kappa},
                        {"reachable", rg.reachable},
                        {"collision_free", rg.collision_free},
                        {"ik_solutions", rg.solutions},
                        {"base_position", vec(rg.base_position)},
                        {"base_orientation", quat(rg.base_orientation)}});
    }
    jo["grasps"] = grasps;
    objects.push_back(jo);
  }
  j["objects"] = objects;
  if (sel_object >= 0) j["selected"] = {{"object", r.objects[static_cast<std::size_t>(sel_object)].id}, {"grasp", sel_grasp}};
  else j["selected"] = nullptr;
  j["arm"] = arm.name;
  const Eigen::Quaterniond qc(T_base_camera.linear());
  j["camera_pose"] = {{"position", vec(T_base_camera.translation())}, {"orientation", quat(qc)},
                      {"default", !camera_pose.has_value()}};
  j["timing_ms"] = {{"support_plane", r.timing.support_plane}, {"clusters", r.timing.clusters},
                    {"features", r.timing.features},           {"classify", r.timing.classify},
                    {"fit", r.timing.fit},                     {"grasps", grasps_ms},
                    {"total", r.timing.total + grasps_ms}};
  if (!o.png.empty()) {
    const std::size_t slash = o.scene.find_last_of('/');
    write_scene_png(o.png, pts, cloud_colours(cloud), r, ranked, sel_object, slash == std::string::npos ? o.scene : o.scene.substr(slash + 1));
    j["png"] = o.png;
  }
  std::cout << j.dump() << "\n";
  return 0;
}

int run_intent(const IntentOptions& o) {
  // The trajectory first: a malformed file is rejected whole before any work.
  struct Row {
    double t;
    Eigen::Isometry3d pose;
  };
  std::vector<Row> rows;
  {
    std::ifstream in(o.trajectory);
    if (!in) throw CommandError{o.trajectory + ": cannot open the trajectory"};
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty() || line[0] == '#') continue;
      if (rows.empty() && (line[0] == 't' || line[0] == 'T')) continue;  // a header
      const std::string where = o.trajectory + ":" + std::to_string(number);
      std::vector<double> v;
      try {
        v = parse_numbers(line, 8, where);
      } catch (const CommandError& e) {
        throw CommandError{e.message + " (expected t,x,y,z,qw,qx,qy,qz)"};
      }
      const Eigen::Quaterniond q(v[4], v[5], v[6], v[7]);
      if (!(q.norm() > 1e-9)) throw CommandError{where + ": the quaternion qw,qx,qy,qz is zero"};
      if (!rows.empty() && !(v[0] >= rows.back().t)) throw CommandError{where + ": time goes backwards"};
      Row r{v[0], Eigen::Isometry3d::Identity()};
      r.pose.linear() = q.normalized().toRotationMatrix();
      r.pose.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
      rows.push_back(r);
    }
    if (rows.empty()) throw CommandError{o.trajectory + ": no poses"};
  }
  const SceneRun run = compute_scene(o.scene);
  // Every collision-free grasp of every plausible object is a goal.
  std::vector<Eigen::Isometry3d> goals;
  std::vector<std::pair<Index, int>> owner;  // (object id, grasp index in its ranked list)
  for (std::size_t k = 0; k < run.ranked.size(); ++k) {
    if (!run.r.objects[k].plausible) continue;
    for (std::size_t g = 0; g < run.ranked[k].size(); ++g) {
      if (!run.ranked[k][g].collision_free) continue;
      goals.push_back(grasp_frame(run.ranked[k][g].grasp));
      owner.emplace_back(run.r.objects[k].id, static_cast<int>(g));
    }
  }
  if (goals.empty()) throw CommandError{o.scene.scene + ": no collision-free grasp to infer among"};
  IntentFilter filter(goals);
  for (const Row& row : rows) {
    const IntentFilter::Estimate e = filter.update(row.pose);
    nlohmann::json j;
    j["t"] = row.t;
    j["object"] = owner[static_cast<std::size_t>(e.goal)].first;
    j["grasp"] = owner[static_cast<std::size_t>(e.goal)].second;
    j["confidence"] = e.confidence;
    j["nearest"] = {{"object", owner[static_cast<std::size_t>(e.nearest)].first},
                    {"grasp", owner[static_cast<std::size_t>(e.nearest)].second}};
    std::cout << j.dump() << "\n";
  }
  return 0;
}

int run_render_scenes(const RenderOptions& o) {
  sim::TableSceneParams p;
  p.families = o.families;
  for (const auto& name : p.families)
    if (sim::find_object_family(name) < 0) throw CommandError{"--family: unknown family '" + name + "'"};
  if (o.objects) {
    const std::vector<double> mm = parse_numbers(*o.objects, 2, "--objects");
    if (!(mm[0] >= 1 && mm[1] >= mm[0] && mm[1] <= 12)) throw CommandError{"--objects: expected a,b with 1 <= a <= b <= 12"};
    p.min_objects = static_cast<int>(mm[0]);
    p.max_objects = static_cast<int>(mm[1]);
  }
  make_dir(o.out_dir);
  sim::Rng rng(o.seed);
  nlohmann::json truth = nlohmann::json::array();
  Progress progress("rendering scenes");
  for (int k = 0; k < o.count; ++k) {
    const std::uint64_t seed = rng.next();
    sim::TableScene s;
    const Status st = sim::make_table_scene(seed, p, s);
    progress.update(k + 1, o.count);
    if (st != Status::ok) throw CommandError{"scene " + std::to_string(k) + ": " + to_string(st)};
    const std::string path = join(o.out_dir, "scene_" + std::to_string(k) + ".pcd");
    const Matrix3Xf pts = s.frame.points.cast<float>();
    const io::Cloud cloud = io::make_cloud(make_point_span(pts), static_cast<std::uint32_t>(s.frame.width),
                                           static_cast<std::uint32_t>(s.frame.height));
    if (const io::IoResult r = io::write_pcd(path, cloud, io::Encoding::binary_compressed); !r) throw CommandError{r.message};
    const Eigen::Isometry3d T_cw = s.T_world_camera.inverse();
    const Eigen::Vector3d n = T_cw.linear() * Eigen::Vector3d::UnitZ();
    nlohmann::json t;
    t["file"] = path;
    t["seed"] = seed;
    const Eigen::Quaterniond qc(s.T_world_camera.linear());
    t["camera_in_world"] = {{"position", vec(s.T_world_camera.translation())}, {"orientation", quat(qc)}};
    t["plane"] = {n.x(), n.y(), n.z(), -n.dot(T_cw.translation())};
    nlohmann::json objs = nlohmann::json::array();
    for (const auto& ob : s.objects) {
      nlohmann::json jo;
      jo["family"] = sim::object_families()[static_cast<std::size_t>(ob.family)].name;
      jo["class"] = to_string(ob.cls);
      jo["center"] = vec(T_cw * ob.center);
      const Eigen::Matrix3d axes = T_cw.linear() * ob.axes;
      jo["axes"] = {vec(axes.col(0)), vec(axes.col(1)), vec(axes.col(2))};
      jo["orientation"] = quat(Eigen::Quaterniond(axes));
      jo["dimensions"] = vec(ob.dimensions);
      if (ob.cls != PrimitiveClass::box) jo["radius"] = ob.radius;
      jo["visible_points"] = ob.visible_points;
      objs.push_back(jo);
    }
    t["objects"] = objs;
    truth.push_back(t);
  }
  const std::string truth_path = join(o.out_dir, "truth.json");
  std::ofstream out(truth_path, std::ios::trunc);
  out << truth.dump(1) << "\n";
  if (!out) throw CommandError{truth_path + ": cannot write"};
  nlohmann::json j;
  j["scenes"] = truth.size();
  j["truth"] = truth_path;
  std::cout << j.dump() << "\n";
  return 0;
}

}  // namespace surfgrasp::cli
