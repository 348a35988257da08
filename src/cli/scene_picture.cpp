// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The picture of `surfgrasp scene --png`: the frame seen from a virtual pinhole that frames the
// table and the objects, points splatted with a z-buffer, clusters coloured by class, the fitted
// primitives as wireframes, labels, and the best grasps as arrows.
#include "scene_picture.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "commands.hpp"

namespace surfgrasp::cli {
namespace {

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

// The normalised image bounds (x/z, y/z) of the points `idx` (all when empty) between the
// quantiles q and 1 - q; false when fewer than 10 are in front of the camera.
bool bounds(const Matrix3Xf& pts, const std::vector<Index>& idx, double q, Eigen::Array4d& out) {
  std::vector<double> xs, ys;
  const Index n = idx.empty() ? static_cast<Index>(pts.cols()) : static_cast<Index>(idx.size());
  for (Index k = 0; k < n; ++k) {
    const Index i = idx.empty() ? k : idx[static_cast<std::size_t>(k)];
    if (!is_valid_point(pts.col(i)) || !(pts(2, i) > 0.05f)) continue;
    xs.push_back(pts(0, i) / pts(2, i));
    ys.push_back(pts(1, i) / pts(2, i));
  }
  if (xs.size() < 10) return false;
  const auto at = [](std::vector<double>& a, double t) {
    const auto k = static_cast<std::size_t>(t * double(a.size() - 1));
    std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(k), a.end());
    return a[k];
  };
  out << at(xs, q), at(xs, 1.0 - q), at(ys, q), at(ys, 1.0 - q);
  return true;
}

// Frames the objects (the plausible ones, else all) with room around them for the grasps'
// arrows and some of the table, never wider than the table and the objects together; the table
// alone when there are no objects; the whole cloud when there is neither.
View frame_view(const Matrix3Xf& pts, const SceneResult& r) {
  View v;
  Eigen::Array4d all, b;
  const bool have_table = bounds(pts, r.support.inliers, 0.002, all);
  if (!have_table && !bounds(pts, {}, 0.002, all)) return v;
  bool have_objects = false;
  for (const bool plausible_only : {true, false}) {
    for (const SceneObject& o : r.objects) {
      Eigen::Array4d ob;
      if ((plausible_only && !o.plausible) || !bounds(pts, o.indices, 0.01, ob)) continue;
      b = have_objects ? Eigen::Array4d(std::min(b(0), ob(0)), std::max(b(1), ob(1)), std::min(b(2), ob(2)), std::max(b(3), ob(3))) : ob;
      have_objects = true;
    }
    if (have_objects) break;
  }
  if (have_objects) {
    const double mx = 0.35 * std::max(b(1) - b(0), 0.1), my = 0.35 * std::max(b(3) - b(2), 0.1);
    const Eigen::Array4d grown(b(0) - mx, b(1) + mx, b(2) - my, b(3) + my);
    const Eigen::Array4d outer(std::min(all(0), b(0)), std::max(all(1), b(1)), std::min(all(2), b(2)), std::max(all(3), b(3)));
    b << std::max(grown(0), outer(0)), std::min(grown(1), outer(1)), std::max(grown(2), outer(2)), std::min(grown(3), outer(3));
  } else {
    b = all;
  }
  v.f = std::min(0.94 * v.w / std::max(b(1) - b(0), 1e-6), 0.82 * v.h / std::max(b(3) - b(2), 1e-6));
  v.cx = 0.5 * v.w - v.f * 0.5 * (b(0) + b(1));
  v.cy = 0.5 * v.h - v.f * 0.5 * (b(2) + b(3));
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
    const double t = 2.0 * constants::pi<double> * k / 48.0;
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

// level 0: another collision-free grasp (thin, faded); 1: an object's best; 2: the selected one.
void draw_grasp(Image& img, const View& v, const Grasp& g, int level) {
  const Rgb arrows[3] = {{215, 160, 160}, {150, 50, 50}, {210, 0, 0}};
  const Rgb hands[3] = {{160, 175, 215}, {60, 80, 160}, {0, 60, 230}};
  const Rgb arrow = arrows[level], fingers = hands[level];
  const int t = level + 1;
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
    const int m = 1 + level;
    img.fill_rect(static_cast<int>(u0) - m, static_cast<int>(v0) - m, static_cast<int>(u0) + m + 1, static_cast<int>(v0) + m + 1, fingers);
    img.fill_rect(static_cast<int>(u1) - m, static_cast<int>(v1) - m, static_cast<int>(u1) + m + 1, static_cast<int>(v1) + m + 1, fingers);
  }
}

}  // namespace

// Every point at its pixel, nearest first: the objects in their class's colour, the table light
// blue, the rest grey by depth (or the sensor's colour, faded).
void splat_points(Image& img, const View& v, const Matrix3Xf& pts, const std::vector<Rgb>& colours, const SceneResult& r) {
  std::vector<float> depth(static_cast<std::size_t>(v.w * v.h), std::numeric_limits<float>::infinity());
  // 0 background, 1 table, 2 + object index
  std::vector<int> role(static_cast<std::size_t>(pts.cols()), 0);
  for (const Index i : r.support.inliers) role[static_cast<std::size_t>(i)] = 1;
  for (std::size_t k = 0; k < r.objects.size(); ++k)
    for (const Index i : r.objects[k].indices) role[static_cast<std::size_t>(i)] = 2 + static_cast<int>(k);
  float zmin = std::numeric_limits<float>::infinity(), zmax = 0.0f;
  for (Index i = 0; i < pts.cols(); ++i)
    if (is_valid_point(pts.col(i)) && pts(2, i) > 0.0f) {
      zmin = std::min(zmin, pts(2, i));
      zmax = std::max(zmax, pts(2, i));
    }
  const int splat = std::max(1, static_cast<int>(std::lround(v.f / 525.0)));
  for (Index i = 0; i < pts.cols(); ++i) {
    double u, w;
    if (!is_valid_point(pts.col(i)) || !v.project(pts.col(i).cast<double>(), u, w)) continue;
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
}

// The plausible objects' collision-free grasps (as the paper's Fig. 5): the others faded first,
// then each object's best, the selected one strongest.
void draw_grasps(Image& img, const View& v, const SceneResult& r, const std::vector<std::vector<RankedGrasp>>& grasps,
                 int selected) {
  for (int level = 0; level < 2; ++level)
    for (std::size_t k = 0; k < grasps.size() && k < r.objects.size(); ++k) {
      if (!r.objects[k].plausible) continue;
      for (std::size_t g = level == 0 ? 1 : 0; g < (level == 0 ? grasps[k].size() : std::min<std::size_t>(1, grasps[k].size())); ++g)
        if (grasps[k][g].collision_free)
          draw_grasp(img, v, grasps[k][g].grasp, level == 0 ? 0 : (static_cast<int>(k) == selected ? 2 : 1));
    }
}

// A label per object (id, class, score; "(fit)" when the fit vetoed the class, "?" when
// implausible), just above its highest pixel, moved off the labels placed before it.
void draw_labels(Image& img, const View& v, const Matrix3Xf& pts, const SceneResult& r) {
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
    // Move up past the labels already placed that it would cover; when that runs into the title,
    // move down past them instead (and stop above the legend).
    const int start = y;
    for (const int dir : {-1, 1}) {
      y = start;
      for (bool moved = true; moved;) {
        moved = false;
        for (const auto& b : placed)
          if (x < b[2] && x + tw > b[0] && y < b[3] && y + 18 > b[1]) {
            y = dir < 0 ? b[1] - 19 : b[3] + 3;
            moved = true;
          }
      }
      if (y >= 24) break;
    }
    y = std::clamp(y, 24, v.h - 44);
    placed.push_back({x - 2, y - 2, x + tw + 2, y + 16});
    img.fill_rect(x - 2, y - 2, x + tw + 2, y + 16, Rgb{255, 255, 255});
    img.text(x, y, label.str(), Rgb{20, 20, 20}, 2);
  }
}

void draw_title_and_legend(Image& img, const View& v, const std::string& title) {
  img.fill_rect(0, 0, v.w, 22, Rgb{255, 255, 255});
  img.text(6, 4, title, Rgb{20, 20, 20}, 2);
  const char* names[] = {"box", "cylinder", "sphere", "table"};
  const Rgb swatches[] = {class_colour(PrimitiveClass::box, 0), class_colour(PrimitiveClass::cylinder, 0),
                          class_colour(PrimitiveClass::sphere, 0), Rgb{150, 185, 230}};
  img.fill_rect(0, v.h - 24, v.w, v.h, Rgb{255, 255, 255});
  int x = 6;
  for (int k = 0; k < 4; ++k) {
    img.fill_rect(x, v.h - 18, x + 12, v.h - 6, swatches[k]);
    img.text(x + 16, v.h - 20, names[k], Rgb{20, 20, 20}, 2);
    x += 30 + Image::text_width(names[k], 2);
  }
}

void write_scene_png(const std::string& path, const Matrix3Xf& pts, const std::vector<Rgb>& colours,
                     const SceneResult& r, const std::vector<std::vector<RankedGrasp>>& grasps, int selected,
                     const std::string& title) {
  const View v = frame_view(pts, r);
  Image img(v.w, v.h, Rgb{250, 250, 250});
  splat_points(img, v, pts, colours, r);
  // The primitives of the objects that can rest on the table as fitted (an implausible one keeps
  // its points' colour and its label's '?', not a wireframe that may span the room).
  for (const SceneObject& o : r.objects)
    if (o.plausible) draw_primitive(img, v, o, darker(class_colour(o.cls, static_cast<int>(o.id))));
  draw_grasps(img, v, r, grasps, selected);
  draw_labels(img, v, pts, r);
  draw_title_and_legend(img, v, title);
  img.write_png(path);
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

}  // namespace surfgrasp::cli
