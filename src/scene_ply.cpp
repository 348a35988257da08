// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/scene_ply.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

// The vertex and face records are written in the machine's byte order, declared little-endian.
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "write_ply_mesh writes little-endian records: byte-swap them on this target"
#endif

namespace surfgrasp {

Rgb8 class_colour(PrimitiveClass c) noexcept {
  switch (c) {
    case PrimitiveClass::cylinder: return scene_colours::cylinder;
    case PrimitiveClass::sphere: return scene_colours::sphere;
    case PrimitiveClass::box: break;
  }
  return scene_colours::box;
}

Rgb8 class_point_colour(PrimitiveClass c) noexcept {
  const Rgb8 k = class_colour(c);
  const auto half = [](std::uint8_t v) { return static_cast<std::uint8_t>((v + 255) / 2); };
  return {half(k.r), half(k.g), half(k.b)};
}

namespace {

// Appends vertices and triangles to a mesh, in one colour per part.
class MeshBuilder {
 public:
  explicit MeshBuilder(SceneMesh& m) : m_(m) {}

  std::uint32_t vertex(const Eigen::Vector3d& p, Rgb8 c) {
    m_.vertices.push_back(p.cast<float>());
    m_.colours.push_back(c);
    return static_cast<std::uint32_t>(m_.vertices.size() - 1);
  }
  void face(std::uint32_t a, std::uint32_t b, std::uint32_t c) { m_.faces.push_back({a, b, c}); }
  void quad(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) {
    face(a, b, c);
    face(a, c, d);
  }

  // A box: centre, rotation (its columns the box's axes) and half sizes.
  void box(const Eigen::Vector3d& centre, const Eigen::Matrix3d& R, const Eigen::Vector3d& half, Rgb8 c) {
    std::uint32_t v[8];
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d s((k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0);
      v[k] = vertex(centre + R * s.cwiseProduct(half), c);
    }
    // Each face's corners counter-clockwise seen from outside.
    quad(v[0], v[2], v[3], v[1]);  // -z
    quad(v[4], v[5], v[7], v[6]);  // +z
    quad(v[0], v[1], v[5], v[4]);  // -y
    quad(v[2], v[6], v[7], v[3]);  // +y
    quad(v[0], v[4], v[6], v[2]);  // -x
    quad(v[1], v[3], v[7], v[5]);  // +x
  }

  // A closed cylinder: the centre of its axis, the unit axis, radius and height.
  void cylinder(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, double r, double h, int n, Rgb8 c) {
    const Eigen::Vector3d a = axis.normalized();
    const Eigen::Vector3d u = a.unitOrthogonal(), w = a.cross(u);
    const Eigen::Vector3d bottom = centre - 0.5 * h * a, top = centre + 0.5 * h * a;
    const std::uint32_t first = static_cast<std::uint32_t>(m_.vertices.size());
    for (int k = 0; k < n; ++k) {
      const double t = 2.0 * constants::pi<double> * k / n;
      const Eigen::Vector3d d = r * (std::cos(t) * u + std::sin(t) * w);
      vertex(bottom + d, c);
      vertex(top + d, c);
    }
    const std::uint32_t cb = vertex(bottom, c), ct = vertex(top, c);
    for (int k = 0; k < n; ++k) {
      const std::uint32_t b0 = first + 2 * static_cast<std::uint32_t>(k), b1 = first + 2 * static_cast<std::uint32_t>((k + 1) % n);
      quad(b0, b1, b1 + 1, b0 + 1);
      face(cb, b1, b0);
      face(ct, b0 + 1, b1 + 1);
    }
  }

  // A UV sphere of n segments around and n / 2 from pole to pole.
  void sphere(const Eigen::Vector3d& centre, double r, int n, Rgb8 c) {
    const int rings = std::max(2, n / 2);
    const std::uint32_t first = static_cast<std::uint32_t>(m_.vertices.size());
    for (int i = 0; i <= rings; ++i) {
      const double phi = constants::pi<double> * i / rings;
      for (int k = 0; k < n; ++k) {
        const double t = 2.0 * constants::pi<double> * k / n;
        vertex(centre + r * Eigen::Vector3d(std::sin(phi) * std::cos(t), std::sin(phi) * std::sin(t), std::cos(phi)), c);
      }
    }
    const auto at = [&](int i, int k) { return first + static_cast<std::uint32_t>(i * n + (k % n)); };
    for (int i = 0; i < rings; ++i)
      for (int k = 0; k < n; ++k) quad(at(i, k), at(i + 1, k), at(i + 1, k + 1), at(i, k + 1));
  }

 private:
  SceneMesh& m_;
};

void add_primitive(MeshBuilder& b, const SceneObject& o, int segments) {
  const Rgb8 c = class_colour(o.cls);
  switch (o.cls) {
    case PrimitiveClass::sphere: b.sphere(o.sphere.center, o.sphere.radius, segments, c); return;
    case PrimitiveClass::cylinder:
      b.cylinder(o.cylinder.center, o.cylinder.axis, o.cylinder.radius, o.cylinder.height, segments, c);
      return;
    case PrimitiveClass::box: b.box(o.box.center, o.box.axes, 0.5 * o.box.extents, c); return;
  }
}

void add_gripper(MeshBuilder& b, const Grasp& g, const GripperModel& model, double thickness, Rgb8 c) {
  const Eigen::Isometry3d T = grasp_frame(g);
  for (const GripperBox& box : gripper_boxes(model, g.width)) {
    Eigen::Vector3d half = box.half;
    half.x() *= thickness;
    half.y() *= thickness;
    b.box(T * box.center, T.linear(), half, c);
  }
}

// The support plane's patch: the rectangle in the plane that holds its measured inlier points.
template <class Scalar>
void add_plane_patch(MeshBuilder& b, PointSpan<Scalar> points, const SupportPlane& s) {
  const Eigen::Vector3d n = s.plane.normal.normalized();
  const Eigen::Vector3d u = n.unitOrthogonal(), w = n.cross(u);
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::Vector2d lo(inf, inf), hi(-inf, -inf);
  for (const Index i : s.inliers) {
    if (!is_valid_point(points.col(i))) continue;
    const Eigen::Vector3d p = points.col(i).template cast<double>();
    const Eigen::Vector2d q(u.dot(p), w.dot(p));
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  if (!(lo.x() <= hi.x())) return;
  const Eigen::Vector3d origin = -s.plane.d * n;  // the plane's point nearest the sensor's origin
  const auto corner = [&](double x, double y) { return b.vertex(origin + x * u + y * w, scene_colours::plane_patch); };
  const std::uint32_t a = corner(lo.x(), lo.y()), c = corner(hi.x(), lo.y()), d = corner(hi.x(), hi.y()), e = corner(lo.x(), hi.y());
  b.quad(a, c, d, e);  // counter-clockwise about n: its front faces the objects
}

// The frame's measured points, coloured as table, object (by class) or the rest.
template <class Scalar>
void add_points(SceneMesh& m, PointSpan<Scalar> points, const SceneResult& scene) {
  std::vector<Rgb8> colour(static_cast<std::size_t>(points.cols()), scene_colours::faded);
  for (const Index i : scene.support.inliers) colour[static_cast<std::size_t>(i)] = scene_colours::table;
  for (const SceneObject& o : scene.objects) {
    const Rgb8 c = o.classification.status == Status::ok ? class_point_colour(o.cls) : scene_colours::unclassified;
    for (const Index i : o.indices) colour[static_cast<std::size_t>(i)] = c;
  }
  for (Index i = 0; i < points.cols(); ++i)
    if (is_valid_point(points.col(i))) {
      m.vertices.push_back(points.col(i).template cast<float>());
      m.colours.push_back(colour[static_cast<std::size_t>(i)]);
    }
  m.cloud_vertices = static_cast<Index>(m.vertices.size());
}

}  // namespace

template <class Scalar>
SceneMesh scene_mesh(PointSpan<Scalar> points, const SceneResult& scene, const GraspPlan& plan,
                     const SceneMeshParams& params) {
  SceneMesh m;
  add_points(m, points, scene);
  MeshBuilder b(m);
  if (scene.status == Status::ok) add_plane_patch(b, points, scene.support);
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const SceneObject& o = scene.objects[k];
    if (o.fit_status == Status::ok) add_primitive(b, o, params.segments);
    if (k >= plan.ranked.size()) continue;
    for (std::size_t j = 0; j < plan.ranked[k].size(); ++j) {
      const RankedGrasp& g = plan.ranked[k][j];
      const bool selected = static_cast<int>(k) == plan.selected_object && static_cast<int>(j) == plan.selected_grasp;
      if (selected) add_gripper(b, g.grasp, params.gripper, 1.0, scene_colours::selected_gripper);
      else if (g.collision_free && g.reachable)
        add_gripper(b, g.grasp, params.gripper, params.other_gripper_scale, scene_colours::other_gripper);
    }
  }
  return m;
}

io::IoResult write_ply_mesh(const std::string& path, const SceneMesh& mesh) {
  const auto fail = [&path](const char* what) {
    const int err = errno;
    return io::IoResult{false, path + ": " + what + ": " + std::strerror(err)};
  };
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return fail("cannot open for writing");
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment surfgrasp scene (docs/scene.md)\n";
  header += "element vertex " + std::to_string(mesh.vertices.size()) +
            "\nproperty float x\nproperty float y\nproperty float z\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  header += "element face " + std::to_string(mesh.faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<unsigned char> body;
  body.reserve(mesh.vertices.size() * 15 + mesh.faces.size() * 13);
  const auto put = [&body](const void* p, std::size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    body.insert(body.end(), c, c + n);
  };
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    put(mesh.vertices[i].data(), 3 * sizeof(float));
    const unsigned char rgb[3] = {mesh.colours[i].r, mesh.colours[i].g, mesh.colours[i].b};
    put(rgb, 3);
  }
  for (const auto& t : mesh.faces) {
    const unsigned char three = 3;
    put(&three, 1);
    const std::int32_t idx[3] = {static_cast<std::int32_t>(t[0]), static_cast<std::int32_t>(t[1]), static_cast<std::int32_t>(t[2])};
    put(idx, sizeof idx);
  }
  const bool wrote = std::fwrite(header.data(), 1, header.size(), f) == header.size() &&
                     std::fwrite(body.data(), 1, body.size(), f) == body.size();
  if (!wrote) {
    const io::IoResult r = fail("write failed");
    std::fclose(f);
    return r;
  }
  if (std::fclose(f) != 0) return fail("write failed");
  return {};
}

template SceneMesh scene_mesh<float>(PointSpan<float>, const SceneResult&, const GraspPlan&, const SceneMeshParams&);
template SceneMesh scene_mesh<double>(PointSpan<double>, const SceneResult&, const GraspPlan&, const SceneMeshParams&);

}  // namespace surfgrasp
