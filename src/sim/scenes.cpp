// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/sim/scenes.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace surfgrasp::sim {
namespace {

// Centre and radius of the disc of the table that the shape covers (from points on its surface).
void footprint(const Shape& s, std::uint64_t seed, Eigen::Vector2d& centre, double& radius) {
  Rng rng(seed);
  const SurfaceSample sample = sample_surface(s, 400, 0.0, rng);
  const Eigen::Vector2d lo = sample.points.topRows<2>().rowwise().minCoeff();
  const Eigen::Vector2d hi = sample.points.topRows<2>().rowwise().maxCoeff();
  centre = 0.5 * (lo + hi);
  radius = 0.0;
  for (Index i = 0; i < sample.points.cols(); ++i)
    radius = std::max(radius, (sample.points.col(i).head<2>() - centre).norm());
}

}  // namespace

ObjectTruth primitive_truth(const Shape& s) {
  ObjectTruth t;
  const Eigen::Isometry3d& T = s.T_world_shape;
  t.center = T.translation();
  t.axes = T.linear();
  switch (s.type) {
    case ShapeType::sphere:
      t.cls = PrimitiveClass::sphere;
      t.radius = s.size.x();
      t.dimensions = Eigen::Vector3d::Constant(2.0 * t.radius);
      break;
    case ShapeType::ellipsoid:
      t.cls = PrimitiveClass::sphere;
      t.radius = s.size.mean();
      t.dimensions = 2.0 * s.size;
      break;
    case ShapeType::cylinder:
      t.cls = PrimitiveClass::cylinder;
      t.radius = s.size.x();
      t.dimensions = Eigen::Vector3d(2.0 * t.radius, 2.0 * t.radius, s.size.y());
      break;
    case ShapeType::revolved: {
      // The bounding cylinder: the widest radius of the profile, over its whole height.
      t.cls = PrimitiveClass::cylinder;
      double rho = 0.0, z0 = 1e300, z1 = -1e300;
      for (const auto& v : s.profile) {
        rho = std::max(rho, v.x());
        z0 = std::min(z0, v.y());
        z1 = std::max(z1, v.y());
      }
      t.radius = rho;
      t.center = T * Eigen::Vector3d(0.0, 0.0, 0.5 * (z0 + z1));
      t.dimensions = Eigen::Vector3d(2.0 * rho, 2.0 * rho, z1 - z0);
      break;
    }
    case ShapeType::box:
    case ShapeType::rounded_box:
    case ShapeType::plane:
      t.cls = PrimitiveClass::box;
      t.dimensions = s.size;
      break;
    case ShapeType::mesh:
      // A mesh knows no class (its catalogue entry does): its axis-aligned bounds, and the radius
      // of its cross-section (half the mean of the bounds' x and y sizes).
      t.cls = PrimitiveClass::box;
      if (s.surface) {
        t.center = T * s.surface->bounds().center();
        t.dimensions = s.surface->bounds().sizes();
        t.radius = 0.25 * (t.dimensions.x() + t.dimensions.y());
      }
      break;
  }
  return t;
}

std::string object_name(const TableSceneParams& p, const ObjectTruth& t) {
  if (t.mesh >= 0 && t.mesh < static_cast<Index>(p.meshes.size())) return p.meshes[static_cast<std::size_t>(t.mesh)].name;
  if (t.family >= 0 && t.family < static_cast<Index>(object_families().size()))
    return object_families()[static_cast<std::size_t>(t.family)].name;
  return "unknown";
}

TruthMatch match_truth(const TableScene& scene, const std::vector<Index>& pixels) {
  std::map<Index, Index> votes;  // shape id (-1: no return) -> pixels
  for (const Index i : pixels)
    if (i >= 0 && static_cast<std::size_t>(i) < scene.frame.shape_id.size()) ++votes[scene.frame.shape_id[static_cast<std::size_t>(i)]];
  TruthMatch m;
  Index best = -1;
  for (const auto& [shape, n] : votes) {
    if (n > m.votes) {
      m.runner_up = m.votes;
      m.votes = n;
      best = shape;
    } else {
      m.runner_up = std::max(m.runner_up, n);
    }
  }
  for (std::size_t k = 0; k < scene.objects.size() && m.votes > 0; ++k)
    if (scene.objects[k].shape == best) m.object = static_cast<Index>(k);
  return m;
}

namespace {

bool valid_table_params(const TableSceneParams& p) {
  if (p.min_objects < 1 || p.max_objects < p.min_objects || !(p.min_gap >= 0.0) || !(p.table_height > 0.1) ||
      !(p.min_distance > 0.3) || p.max_distance < p.min_distance || !(p.min_elevation > 0.0) ||
      p.max_elevation < p.min_elevation || !(p.max_elevation < 1.5708) ||
      !(p.mesh_fraction >= 0.0 && p.mesh_fraction <= 1.0))
    return false;
  for (const SceneMesh& m : p.meshes)
    if (!m.surface) return false;
  return true;
}

// The families to draw from: the named ones, or every family with `in_scenes`; false for a name
// that is no family.
bool scene_families(const TableSceneParams& p, std::vector<Index>& families) {
  if (p.families.empty()) {
    const auto all = object_families();
    for (std::size_t i = 0; i < all.size(); ++i)
      if (all[i].in_scenes) families.push_back(static_cast<Index>(i));
    return true;
  }
  for (const auto& name : p.families) {
    const Index f = find_object_family(name);
    if (f < 0) return false;
    families.push_back(f);
  }
  return true;
}

// World: z up, the table top at z = 0 (1.2 x 0.8 m, 4 cm thick) on four legs, the floor at
// -table_height.
void add_table(double table_height, std::vector<Shape>& shapes) {
  const double H = table_height, top_x = 1.2, top_y = 0.8, thick = 0.04;
  shapes.push_back(Shape::box(top_x, top_y, thick, Eigen::Isometry3d(Eigen::Translation3d(0, 0, -thick / 2))));
  const double leg = H - thick;
  for (const double sx : {-1.0, 1.0})
    for (const double sy : {-1.0, 1.0})
      shapes.push_back(Shape::box(0.05, 0.05, leg, Eigen::Isometry3d(Eigen::Translation3d(
                                                      sx * (top_x / 2 - 0.06), sy * (top_y / 2 - 0.06), -thick - leg / 2))));
  shapes.push_back(Shape::plane(6.0, 6.0, Eigen::Isometry3d(Eigen::Translation3d(0, 0, -H))));
}

// A scanned object (with probability mesh_fraction, when there are meshes: upright, or lying one
// time in three) or one of `families`, at the origin of the table; its family and mesh.
bool draw_object(const TableSceneParams& p, const std::vector<Index>& families, Rng& rng, Shape& s, Index& family,
                 Index& mesh) {
  mesh = -1;
  if (!p.meshes.empty() && rng.uniform() < p.mesh_fraction) mesh = static_cast<Index>(rng.next() % p.meshes.size());
  family = mesh >= 0 ? -1 : families[static_cast<std::size_t>(rng.next() % families.size())];
  if (mesh < 0) return make_object(family, rng, s);
  const MeshSurface& surface = *p.meshes[static_cast<std::size_t>(mesh)].surface;
  const RestPose pose = rng.uniform() < 1.0 / 3.0 ? RestPose::lying : RestPose::upright;
  s = Shape::mesh(p.meshes[static_cast<std::size_t>(mesh)].surface, rest_on_table(surface, pose, Eigen::Vector2d::Zero(), rng));
  return true;
}

// The objects, on the area x in [-0.36, 0.36], y in [-0.22, 0.22], footprints min_gap apart.
Status place_objects(const TableSceneParams& p, const std::vector<Index>& families, Rng& rng, TableScene& out) {
  const int count = p.min_objects + static_cast<int>(rng.next() % static_cast<std::uint64_t>(p.max_objects - p.min_objects + 1));
  std::vector<Eigen::Vector3d> placed;  // x, y, radius
  int attempts = 0;
  while (static_cast<int>(placed.size()) < count) {
    if (++attempts > 400) return Status::degenerate;
    Shape s;
    Index family = -1, mesh = -1;
    if (!draw_object(p, families, rng, s, family, mesh)) return Status::invalid_argument;
    Eigen::Vector2d c;
    double r = 0.0;
    footprint(s, rng.next(), c, r);
    const double half_x = 0.36 - r, half_y = 0.22 - r;
    if (half_x <= 0.0 || half_y <= 0.0) continue;
    // y before x: one draw per statement, in the x86-64 build's order (see implicit_sample).
    const double at_y = rng.uniform(-half_y, half_y);
    const double at_x = rng.uniform(-half_x, half_x);
    const Eigen::Vector2d at(at_x, at_y);
    bool apart = true;
    for (const auto& q : placed) apart = apart && (at - q.head<2>()).norm() >= r + q.z() + p.min_gap;
    if (!apart) continue;
    s.T_world_shape.pretranslate(Eigen::Vector3d(at.x() - c.x(), at.y() - c.y(), 0.0));
    placed.emplace_back(at.x(), at.y(), r);
    ObjectTruth t = primitive_truth(s);
    t.family = family;
    t.mesh = mesh;
    if (mesh >= 0) {
      t.cls = p.meshes[static_cast<std::size_t>(mesh)].cls;
      t.other = p.meshes[static_cast<std::size_t>(mesh)].other;
    } else {
      t.cls = object_families()[static_cast<std::size_t>(family)].cls;
    }
    t.shape = static_cast<Index>(out.shapes.size());
    out.shapes.push_back(std::move(s));
    out.objects.push_back(t);
  }
  return Status::ok;
}

// Each object's material (TableSceneParams::varied_materials), from a stream of its own.
void vary_materials(std::uint64_t seed, std::size_t first_object, std::vector<Shape>& shapes) {
  Rng materials(seed ^ 0x3A7E21A1ull);
  for (std::size_t i = first_object; i < shapes.size(); ++i) {
    SurfaceMaterial& m = shapes[i].material;
    const double albedo = materials.uniform(), shiny = materials.uniform(), specular = materials.uniform();
    m.ir_albedo = 0.02 * std::pow(0.9 / 0.02, albedo);
    m.specular = shiny < 0.25 ? 0.3 + 0.6 * specular : 0.0;
  }
}

}  // namespace

Status make_table_scene(std::uint64_t seed, const TableSceneParams& p, TableScene& out) {
  out = TableScene{};
  std::vector<Index> families;
  if (!valid_table_params(p) || !scene_families(p, families)) return Status::invalid_argument;
  Rng rng(seed);
  add_table(p.table_height, out.shapes);
  const std::size_t first_object = out.shapes.size();
  if (const Status placed = place_objects(p, families, rng, out); placed != Status::ok) return placed;
  if (p.varied_materials) vary_materials(seed, first_object, out.shapes);

  // The camera at the table's near edge (world -y), looking at the middle of the object area.
  const double dist = rng.uniform(p.min_distance, p.max_distance);
  const double el = rng.uniform(p.min_elevation, p.max_elevation);
  const double az = rng.uniform(-0.5, 0.5);
  const Eigen::Vector3d target(0.0, 0.0, 0.05);
  const Eigen::Vector3d dir(std::cos(el) * std::sin(az), -std::cos(el) * std::cos(az), std::sin(el));
  out.T_world_camera = look_at(target + dist * dir, target);
  out.frame = render_depth(out.shapes, p.camera, out.T_world_camera, p.noise, rng.next());
  for (const Index id : out.frame.shape_id)
    if (id >= static_cast<Index>(first_object))
      ++out.objects[static_cast<std::size_t>(id) - first_object].visible_points;
  return Status::ok;
}

}  // namespace surfgrasp::sim
