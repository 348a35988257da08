// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/sim/objects.hpp"

#include <algorithm>
#include <cmath>

#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/segment/euclidean_clusters.hpp"

namespace surfgrasp::sim {
namespace {

constexpr std::uint64_t kProbeStream = 0x9e3779b97f4a7c15ULL;  // the points that find an object's height

// Sizes in metres, from common household objects (ranges, not one product).
const ObjectFamily kFamilies[] = {
    {"carton", PrimitiveClass::box, true},            // milk / juice carton, standing
    {"cereal_box", PrimitiveClass::box, true},        // tall and thin, standing or lying flat
    {"cube_box", PrimitiveClass::box, true},          // cube-like boxes
    {"soft_box", PrimitiveClass::box, true},          // strongly rounded edges (soap, food tubs)
    {"flat_box", PrimitiveClass::box, false},         // tissue / shoe boxes lying flat
    {"can", PrimitiveClass::cylinder, true},          // drink and food cans
    {"bottle", PrimitiveClass::cylinder, true},       // body, shoulder and neck
    {"jar", PrimitiveClass::cylinder, true},          // wide, short, with a lid step
    {"tube", PrimitiveClass::cylinder, true},         // tall crisp tubes
    {"lying_can", PrimitiveClass::cylinder, true},    // a can on its side
    {"tapered_cup", PrimitiveClass::cylinder, false}, // solid, wider at the top
    {"open_mug", PrimitiveClass::cylinder, false},    // hollow, open at the top
    {"ball", PrimitiveClass::sphere, true},           // balls of all sizes
    {"orange", PrimitiveClass::sphere, true},         // slightly irregular fruit
    {"apple", PrimitiveClass::sphere, true},          // squashed along its axis
    {"melon", PrimitiveClass::sphere, true},          // big, irregular
    {"lemon", PrimitiveClass::sphere, false},         // elongated, lying
    // The shapes of real kitchens that the first families missed (docs/sim.md):
    {"flat_can", PrimitiveClass::cylinder, false},    // tuna / cat-food cans: height / diameter 0.3-0.5
    {"disc", PrimitiveClass::cylinder, false},        // lids, pucks, shoe-polish tins: height / diameter 0.2-0.3
    {"rod", PrimitiveClass::cylinder, false},         // markers, glue sticks, 1-2.5 cm across, standing
    {"lying_rod", PrimitiveClass::cylinder, false},   // the same lying on the table
    {"thin_box", PrimitiveClass::box, false},         // gelatin / pudding boxes, game cases: 1.5-4 cm tall
    {"small_cube", PrimitiveClass::box, false},       // 4-6 cm cubes: stock cubes, dice, small cartons
    {"small_ball", PrimitiveClass::sphere, false},    // golf and ping-pong balls, 3-5 cm
    {"fruit", PrimitiveClass::sphere, false},         // lumpy, flattened spheres (a mesh): apples, tomatoes, peaches
};

Eigen::Isometry3d resting(double x, double y, double z, double yaw, bool lying) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(x, y, z));
  T.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  if (lying) T.rotate(Eigen::AngleAxisd(constants::pi<double> / 2, Eigen::Vector3d::UnitX()));
  return T;
}

using Profile = std::vector<Eigen::Vector2d>;

// A (rho, z) profile shifted so that z runs from -h/2 to h/2 (for lying objects).
Profile centred(Profile p, double h) {
  for (auto& v : p) v.y() -= h / 2;
  return p;
}

// A fruit-like sphere: an icosphere of radius r (5120 triangles), squashed along z by `squash`,
// its radius modulated by three smooth bumps or dents (+-6 %, about 35 degrees wide) and a dimple
// at the top (the stalk).
TriangleMesh lumpy_sphere(double r, double squash, Rng& rng) {
  TriangleMesh m = make_icosphere(1.0, 4);
  Eigen::Vector3d centre[3];
  double amplitude[3];
  for (int k = 0; k < 3; ++k) {
    const double z = rng.uniform(-1.0, 1.0);
    const double phi = rng.uniform(0.0, 2 * constants::pi<double>);
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    centre[k] = Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z);
    amplitude[k] = rng.uniform(-0.06, 0.06);
  }
  const double dimple = rng.uniform(0.0, 0.08);
  for (Index i = 0; i < m.vertices.cols(); ++i) {
    const Eigen::Vector3d u = m.vertices.col(i);
    double scale = 1.0 - dimple * std::exp(-(u - Eigen::Vector3d::UnitZ()).squaredNorm() / 0.08);
    for (int k = 0; k < 3; ++k) scale += amplitude[k] * std::exp(-(u - centre[k]).squaredNorm() / 0.35);
    m.vertices.col(i) = r * scale * Eigen::Vector3d(u.x(), u.y(), squash * u.z());
  }
  return m;
}

}  // namespace

Span<const ObjectFamily> object_families() {
  return Span<const ObjectFamily>(kFamilies, sizeof kFamilies / sizeof kFamilies[0]);
}

Index find_object_family(std::string_view name) {
  const auto f = object_families();
  for (std::size_t i = 0; i < f.size(); ++i)
    if (name == f[i].name) return static_cast<Index>(i);
  return -1;
}

Shape table_top() {
  return Shape::box(1.6, 1.0, 0.04, Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.0, -0.02)));
}

namespace {

// The box families (cartons, cubes, flat and soft boxes): each draws its sizes in a fixed order.
bool make_box_family(std::string_view name, double x, double y, double yaw, Rng& rng, Shape& out) {
  const auto U = [&rng](double lo, double hi) { return rng.uniform(lo, hi); };
  if (name == "carton") {
    const double w = U(0.065, 0.1), d = U(0.065, 0.1), h = U(0.18, 0.26);
    out = Shape::rounded_box(w, d, h, U(0.002, 0.006), resting(x, y, h / 2, yaw, false));
  } else if (name == "cereal_box") {
    const double w = U(0.18, 0.3), d = U(0.05, 0.08), h = U(0.24, 0.33), r = U(0.001, 0.004);
    if (rng.uniform() < 0.5) out = Shape::rounded_box(w, d, h, r, resting(x, y, h / 2, yaw, false));
    else out = Shape::rounded_box(w, h, d, r, resting(x, y, d / 2, yaw, false));
  } else if (name == "cube_box") {
    const double s = U(0.08, 0.2);
    const double sx = s * U(0.9, 1.1), sy = s * U(0.9, 1.1), sz = s * U(0.9, 1.1);
    out = Shape::rounded_box(sx, sy, sz, U(0.002, 0.01), resting(x, y, sz / 2, yaw, false));
  } else if (name == "soft_box") {
    const double sx = U(0.08, 0.16), sy = U(0.08, 0.16), sz = U(0.06, 0.14);
    out = Shape::rounded_box(sx, sy, sz, U(0.012, 0.022), resting(x, y, sz / 2, yaw, false));
  } else if (name == "flat_box") {
    const double sx = U(0.2, 0.35), sy = U(0.11, 0.2), sz = U(0.07, 0.13);
    out = Shape::rounded_box(sx, sy, sz, U(0.003, 0.012), resting(x, y, sz / 2, yaw, false));
  } else if (name == "thin_box") {
    const double sx = U(0.08, 0.25), sy = sx * U(0.45, 0.95), sz = U(0.015, 0.04);
    out = Shape::rounded_box(sx, sy, sz, U(0.001, 0.004), resting(x, y, sz / 2, yaw, false));
  } else if (name == "small_cube") {
    const double e = U(0.04, 0.06);
    const double sx = e * U(0.92, 1.08), sy = e * U(0.92, 1.08), sz = e * U(0.92, 1.08);
    out = Shape::rounded_box(sx, sy, sz, U(0.001, 0.005), resting(x, y, sz / 2, yaw, false));
  } else {
    return false;
  }
  return true;
}

// The solids of revolution (cans, tubes, bottles, jars, cups, mugs, discs, rods).
bool make_revolved_family(std::string_view name, double x, double y, double yaw, Rng& rng, Shape& out) {
  const auto U = [&rng](double lo, double hi) { return rng.uniform(lo, hi); };
  if (name == "can" || name == "tube" || name == "lying_can") {
    const bool tube = name == "tube";
    const double r = tube ? U(0.035, 0.04) : U(0.032, 0.042);
    const double h = tube ? U(0.22, 0.26) : U(0.09, 0.16);
    const Profile p = round_profile({{0, 0}, {r, 0}, {r, h}, {0, h}}, 0.003);
    if (name == "lying_can") out = Shape::revolved(centred(p, h), resting(x, y, r, yaw, true));
    else out = Shape::revolved(p, resting(x, y, 0.0, yaw, false));
  } else if (name == "bottle") {
    const double r = U(0.03, 0.05), h = U(0.18, 0.3), rn = U(0.012, 0.018);
    const double hs = h * U(0.6, 0.72), hn = hs + (r - rn) * U(0.8, 1.5);
    out = Shape::revolved(round_profile({{0, 0}, {r, 0}, {r, hs}, {rn, std::min(hn, h - 0.02)}, {rn, h}, {0, h}}, 0.006),
                          resting(x, y, 0.0, yaw, false));
  } else if (name == "jar") {
    const double r = U(0.04, 0.065), h = U(0.08, 0.15), rl = r * U(0.85, 0.95);
    out = Shape::revolved(round_profile({{0, 0}, {r, 0}, {r, h * 0.85}, {rl, h * 0.87}, {rl, h}, {0, h}}, 0.004),
                          resting(x, y, 0.0, yaw, false));
  } else if (name == "tapered_cup") {
    const double rb = U(0.025, 0.035), rt = rb * U(1.2, 1.5), h = U(0.08, 0.13);
    out = Shape::revolved(round_profile({{0, 0}, {rb, 0}, {rt, h}, {0, h}}, 0.003), resting(x, y, 0.0, yaw, false));
  } else if (name == "open_mug") {
    const double r = U(0.035, 0.045), h = U(0.08, 0.11), t = 0.004, rt = r * U(1.0, 1.1);
    out = Shape::revolved(round_profile({{0, 0}, {r, 0}, {rt, h}, {rt - t, h}, {r - t, 0.008}, {0, 0.008}}, 0.0015),
                          resting(x, y, 0.0, yaw, false));
  } else if (name == "flat_can" || name == "disc") {
    const bool disc = name == "disc";
    const double r = disc ? U(0.045, 0.08) : U(0.03, 0.05);
    const double h = 2 * r * (disc ? U(0.2, 0.3) : U(0.3, 0.5));
    out = Shape::revolved(round_profile({{0, 0}, {r, 0}, {r, h}, {0, h}}, std::min(0.003, h / 6)),
                          resting(x, y, 0.0, yaw, false));
  } else if (name == "rod" || name == "lying_rod") {
    const double r = U(0.005, 0.0125), h = U(0.1, 0.2);
    const Profile p = round_profile({{0, 0}, {r, 0}, {r, h}, {0, h}}, 0.3 * r);
    if (name == "lying_rod") out = Shape::revolved(centred(p, h), resting(x, y, r, yaw, true));
    else out = Shape::revolved(p, resting(x, y, 0.0, yaw, false));
  } else {
    return false;
  }
  return true;
}

// Spheres, ellipsoids and the lumpy fruit.
bool make_round_family(std::string_view name, double x, double y, double yaw, Rng& rng, Shape& out) {
  const auto U = [&rng](double lo, double hi) { return rng.uniform(lo, hi); };
  if (name == "ball") {
    const double r = U(0.03, 0.12);
    out = Shape::sphere(r, resting(x, y, r, yaw, false));
  } else if (name == "orange") {
    const double r = U(0.035, 0.05);
    const double a = r * U(0.94, 1.0), b = r * U(0.94, 1.0), c = r * U(0.9, 1.0);
    out = Shape::ellipsoid(a, b, c, resting(x, y, c, yaw, false));
  } else if (name == "apple") {
    const double r = U(0.035, 0.05), c = r * U(0.8, 0.92);
    out = Shape::ellipsoid(r, r * U(0.95, 1.0), c, resting(x, y, c, yaw, false));
  } else if (name == "melon") {
    const double r = U(0.08, 0.12);
    const double a = r * U(0.9, 1.1), b = r * U(0.9, 1.1), c = r * U(0.85, 1.0);
    out = Shape::ellipsoid(a, b, c, resting(x, y, c, yaw, false));
  } else if (name == "lemon") {
    const double r = U(0.025, 0.035), l = r * U(1.2, 1.35);
    out = Shape::ellipsoid(l, r, r * U(0.95, 1.0), resting(x, y, r, yaw, false));
  } else if (name == "small_ball") {
    const double r = U(0.015, 0.025);
    out = Shape::sphere(r, resting(x, y, r, yaw, false));
  } else if (name == "fruit") {
    const double r = U(0.03, 0.05), squash = U(0.82, 1.0);
    auto surface = MeshSurface::build(lumpy_sphere(r, squash, rng));
    const double bottom = -surface->bounds().min().z();
    out = Shape::mesh(std::move(surface), resting(x, y, bottom, yaw, false));
  } else {
    return false;
  }
  return true;
}

}  // namespace

bool make_object(Index family, Rng& rng, Shape& out) {
  if (family < 0 || family >= static_cast<Index>(object_families().size())) return false;
  const std::string_view name = object_families()[static_cast<std::size_t>(family)].name;
  const double x = rng.uniform(-0.05, 0.05), y = rng.uniform(-0.05, 0.05);
  const double yaw = rng.uniform(0.0, 2 * constants::pi<double>);
  return make_box_family(name, x, y, yaw, rng, out) || make_revolved_family(name, x, y, yaw, rng, out) ||
         make_round_family(name, x, y, yaw, rng, out);
}

namespace {

// Render `out.object` on the table from `view` and segment it; `probe_seed` draws the points that
// find its height, `render_seed` the sensor's noise.
Status capture(const View& view, std::uint64_t probe_seed, std::uint64_t render_seed, const CaptureParams& params,
               ObjectCapture& out) {
  out.view = view;
  // Look at the middle of the object's height above its foot (a mesh's: the centre of its bounds).
  Eigen::Vector3d foot = out.object.T_world_shape.translation();
  if (out.object.type == ShapeType::mesh && out.object.surface)
    foot = out.object.T_world_shape * out.object.surface->bounds().center();
  Rng probe(probe_seed);  // the object's height, from points on its surface
  const SurfaceSample surface = sample_surface(out.object, 256, 0.0, probe);
  const double top = surface.points.row(2).maxCoeff();
  const Eigen::Vector3d target(foot.x(), foot.y(), std::max(0.02, top / 2));
  const Eigen::Vector3d dir(std::cos(view.elevation) * std::cos(view.azimuth),
                            std::cos(view.elevation) * std::sin(view.azimuth), std::sin(view.elevation));
  out.T_world_camera = look_at(target + view.distance * dir, target);
  // Render only the window around the object's bounding ball: the same rays as the full frame
  // (a cropped camera is the same pinhole with a shifted principal point), a fraction of the work.
  PinholeCamera cam = params.camera;
  const Eigen::Vector3d c = out.T_world_camera.inverse() * out.object.T_world_shape.translation();
  const double R = out.object.bounding_radius();
  if (c.z() > R + 1e-3) {
    const double pr = std::max(cam.fx, cam.fy) * R / (c.z() - R) + 8.0;
    const double u = cam.fx * c.x() / c.z() + cam.cx, v = cam.fy * c.y() / c.z() + cam.cy;
    const auto u0 = static_cast<Index>(std::clamp(std::floor(u - pr), 0.0, double(cam.width)));
    const auto u1 = static_cast<Index>(std::clamp(std::ceil(u + pr), 0.0, double(cam.width)));
    const auto v0 = static_cast<Index>(std::clamp(std::floor(v - pr), 0.0, double(cam.height)));
    const auto v1 = static_cast<Index>(std::clamp(std::ceil(v + pr), 0.0, double(cam.height)));
    cam.width = u1 - u0;
    cam.height = v1 - v0;
    cam.cx -= double(u0);
    cam.cy -= double(v0);
  }
  const std::vector<Shape> shapes = {table_top(), out.object};
  const DepthFrame frame = render_depth(shapes, cam, out.T_world_camera, params.noise, render_seed);

  // Segment as a table-top pipeline would: above the table, then the largest cluster.
  std::vector<Index> above;
  for (Index i = 0; i < frame.points.cols(); ++i) {
    if (!is_finite_point(frame.points.col(i))) continue;
    ++out.frame_points;
    const Eigen::Vector3d w = out.T_world_camera * frame.points.col(i);
    if (w.z() > params.min_height) above.push_back(i);
  }
  Eigen::Matrix3Xf cand(3, static_cast<Index>(above.size()));
  for (std::size_t k = 0; k < above.size(); ++k) cand.col(static_cast<Index>(k)) = frame.points.col(above[k]).cast<float>();
  NeighborIndex<float> tree;
  if (above.empty() || tree.build(make_point_span(cand)) != Status::ok) return Status::too_few_points;
  ClusterParams cp;
  cp.tolerance = static_cast<float>(params.cluster_tolerance);
  const Clusters cl = euclidean_clusters(make_point_span(cand), tree, cp);
  if (cl.status != Status::ok || cl.clusters.empty()) return Status::too_few_points;
  const auto& best = cl.clusters.front().indices;
  out.cluster.resize(3, static_cast<Index>(best.size()));
  for (std::size_t k = 0; k < best.size(); ++k) out.cluster.col(static_cast<Index>(k)) = cand.col(best[k]);
  return static_cast<Index>(best.size()) >= params.min_cluster ? Status::ok : Status::too_few_points;
}

}  // namespace

Status capture_object(Index family, const View& view, std::uint64_t seed, const CaptureParams& params,
                      ObjectCapture& out) {
  out = ObjectCapture{};
  Rng rng(seed);
  if (!make_object(family, rng, out.object)) return Status::invalid_argument;
  out.family = family;
  out.cls = object_families()[static_cast<std::size_t>(family)].cls;
  return capture(view, seed ^ kProbeStream, rng.next(), params, out);
}

Status capture_shape(const Shape& object, PrimitiveClass cls, const View& view, std::uint64_t seed,
                     const CaptureParams& params, ObjectCapture& out) {
  out = ObjectCapture{};
  out.object = object;
  out.cls = cls;
  return capture(view, seed ^ kProbeStream, Rng(seed).next(), params, out);
}

}  // namespace surfgrasp::sim
