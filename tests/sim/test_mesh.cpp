// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Triangle meshes in the simulator: the OBJ reader, the topology, sampling, signed distance and
// ray casting against the analytic shapes they approximate. The real meshes are Google Scanned
// Objects (Scanned Objects by Google Research, CC BY 4.0), read from ../shared/meshes/gso.
#include "support/catch.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "support/shared_data.hpp"
#include "support/surfaces.hpp"
#include "surfgrasp/sim/kinect.hpp"
#include "surfgrasp/sim/mesh.hpp"
#include "surfgrasp/sim/objects.hpp"
#include "surfgrasp/sim/scanned.hpp"
#include "surfgrasp/sim/scenes.hpp"

using namespace surfgrasp;
using namespace surfgrasp::sim;

namespace {


io::IoResult parse(const std::string& text, TriangleMesh& out) {
  return parse_obj(text.data(), text.size(), "t.obj", out);
}

// The box |x| <= sx/2, |y| <= sy/2, |z| <= sz/2 as 12 outward triangles.
TriangleMesh box_mesh(double sx, double sy, double sz) {
  TriangleMesh m;
  m.vertices.resize(3, 8);
  for (int i = 0; i < 8; ++i)
    m.vertices.col(i) = Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * sx, (i & 2 ? 0.5 : -0.5) * sy, (i & 4 ? 0.5 : -0.5) * sz);
  m.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  return m;
}

// The side of a cylinder (radius r, |z| <= h/2) in n segments, without caps: an open mesh.
TriangleMesh open_tube(double r, double h, int n) {
  TriangleMesh m;
  m.vertices.resize(3, 2 * n);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * constants::pi<double> * i / n;
    m.vertices.col(2 * i) = Eigen::Vector3d(r * std::cos(a), r * std::sin(a), -h / 2);
    m.vertices.col(2 * i + 1) = Eigen::Vector3d(r * std::cos(a), r * std::sin(a), h / 2);
  }
  for (int i = 0; i < n; ++i) {
    const int a = 2 * i, b = 2 * ((i + 1) % n);
    m.triangles.push_back({a, b, b + 1});
    m.triangles.push_back({a, b + 1, a + 1});
  }
  return m;
}

KinectNoise noiseless() {
  KinectNoise n;
  n.axial = n.quantize = false;
  n.min_depth = 0.1;
  return n;
}

PinholeCamera small_camera() {
  PinholeCamera c;
  c.width = 160;
  c.height = 120;
  c.fx = c.fy = 260.0;
  c.cx = 79.5;
  c.cy = 59.5;
  return c;
}

// Renders `a` and `b` from the same camera: the largest depth difference where both are seen, and
// the pixels that one sees and the other does not.
void compare_renders(const Shape& a, const Shape& b, const Eigen::Isometry3d& T_world_camera, double& max_dz,
                     Index& both, Index& only_one) {
  const DepthFrame fa = render_depth({a}, small_camera(), T_world_camera, noiseless(), 1);
  const DepthFrame fb = render_depth({b}, small_camera(), T_world_camera, noiseless(), 1);
  max_dz = 0.0;
  both = only_one = 0;
  for (Index i = 0; i < fa.points.cols(); ++i) {
    const bool ha = std::isfinite(fa.points(2, i)), hb = std::isfinite(fb.points(2, i));
    if (ha && hb) {
      ++both;
      max_dz = std::max(max_dz, std::abs(fa.points(2, i) - fb.points(2, i)));
    } else if (ha != hb) {
      ++only_one;
    }
  }
}

}  // namespace

TEST_CASE("parse_obj reads vertices and faces, fans polygons and skips what it does not use", "[sim][mesh]") {
  const std::string text =
      "# a unit square and a triangle\n"
      "o square\nmtllib x.mtl\nusemtl y\ns off\n"
      "v 0 0 0\nv 1 0 0\nv 1 1 0 1.0\nv 0 1 0\n"
      "vt 0 0\nvn 0 0 1\n"
      "f 1/1/1 2/1/1 3/1/1 4/1/1\n"  // a quad: two triangles
      "v 0 0 1   # trailing comment\r\n"
      "f -4 -3 -1\n";                 // relative: vertices 2, 3 and 5
  TriangleMesh m;
  const io::IoResult r = parse(text, m);
  INFO(r.message);
  REQUIRE(r.ok);
  REQUIRE(m.vertices.cols() == 5);
  CHECK(m.vertices.col(2) == Eigen::Vector3d(1, 1, 0));
  CHECK(m.vertices.col(4) == Eigen::Vector3d(0, 0, 1));
  REQUIRE(m.triangles.size() == 3);
  CHECK(m.triangles[0] == Eigen::Vector3i(0, 1, 2));
  CHECK(m.triangles[1] == Eigen::Vector3i(0, 2, 3));
  CHECK(m.triangles[2] == Eigen::Vector3i(1, 2, 4));
  CHECK(mesh_area(m) == Approx(1.0 + 0.5 * std::sqrt(2.0)));
}

TEST_CASE("a malformed OBJ file is rejected whole, naming the file, the line and the reason", "[sim][mesh]") {
  const std::string good = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const struct {
    std::string text, reason;
  } bad[] = {
      {"v 0 0\nf 1 1 1\n", "a vertex needs 3 coordinates, found 2 on line 1"},
      {"v 0 0 nan\n", "vertex coordinate 'nan' is not a finite number on line 1"},
      {"v 0 0 1e999\n", "is not a finite number on line 1"},
      {"v 0 0 zero\n", "vertex coordinate 'zero' is not a finite number"},
      {good + "f 1 2\n", "a face needs at least 3 corners, found 2 on line 4"},
      {good + "f 1 2 4\n", "face corner '4' names no vertex read so far (3) on line 4"},
      {good + "f 0 1 2\n", "face corner '0' names no vertex"},
      {good + "f 1 2 -4\n", "face corner '-4' names no vertex"},
      {good + "f 1 2 x/1\n", "face corner 'x/1' names no vertex"},
      {good + "f 1 2 2\n", "a face uses one vertex twice on line 4"},
      {good + "bevel on\n", "unknown statement 'bevel' on line 4"},
      {good, "no face: not a triangle mesh"},
      {"", "no face"},
      {good + std::string("f 1 2 3\n\0\n", 10), "a NUL byte on line 5"},
  };
  for (const auto& b : bad) {
    TriangleMesh m;
    m.vertices.resize(3, 1);  // a sentinel: untouched on failure
    const io::IoResult r = parse(b.text, m);
    INFO(b.text);
    CHECK_FALSE(r.ok);
    CHECK(r.message.rfind("t.obj: ", 0) == 0);
    CHECK(r.message.find(b.reason) != std::string::npos);
    CHECK(m.vertices.cols() == 1);
    CHECK(m.triangles.empty());
  }
}

TEST_CASE("read_obj names the file it cannot read, and reads a file whose name is not UTF-8", "[sim][mesh]") {
  TriangleMesh m;
  const io::IoResult missing = read_obj("/nonexistent/folder/cup.obj", m);
  CHECK_FALSE(missing.ok);
  CHECK(missing.message.rfind("/nonexistent/folder/cup.obj: cannot open file", 0) == 0);
  const std::string path = std::string(P_tmpdir) + "/surfgrasp_mesh_\xff\xfe.obj";
  {
    std::ofstream f(path, std::ios::binary);
    f << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  }
  const io::IoResult r = read_obj(path, m);
  INFO(r.message);
  CHECK(r.ok);
  CHECK(m.triangles.size() == 1);
  std::remove(path.c_str());
}

TEST_CASE("mesh topology tells closed meshes from open and non-manifold ones", "[sim][mesh]") {
  const TriangleMesh sphere = make_icosphere(1.0, 2);
  const MeshTopology closed = mesh_topology(sphere);
  CHECK(closed.closed());
  CHECK(closed.edges == 3 * static_cast<Index>(sphere.triangles.size()) / 2);
  TriangleMesh holed = sphere;
  holed.triangles.pop_back();
  const MeshTopology open = mesh_topology(holed);
  CHECK_FALSE(open.closed());
  CHECK(open.boundary_edges == 3);
  TriangleMesh fin = sphere;
  fin.triangles.push_back(fin.triangles.front());
  CHECK(mesh_topology(fin).non_manifold_edges == 3);
  CHECK(mesh_topology(open_tube(0.04, 0.1, 32)).boundary_edges == 64);
  // Area and volume of a box: exact.
  const TriangleMesh box = box_mesh(0.1, 0.2, 0.3);
  CHECK(mesh_topology(box).closed());
  CHECK(mesh_area(box) == Approx(2 * (0.02 + 0.03 + 0.06)).epsilon(1e-12));
  CHECK(mesh_volume(box) == Approx(0.006).epsilon(1e-12));
  // Inscribed in the unit sphere: a little less than 4 pi / 3.
  const double v = mesh_volume(make_icosphere(1.0, 4));
  CHECK(v < 4 * constants::pi<double> / 3);
  CHECK(v > 0.99 * 4 * constants::pi<double> / 3);
}

TEST_CASE("MeshSurface refuses meshes it cannot use", "[sim][mesh]") {
  CHECK(MeshSurface::build(TriangleMesh{}) == nullptr);
  TriangleMesh flat = box_mesh(1, 1, 1);
  flat.vertices.setZero();  // every triangle of zero area
  CHECK(MeshSurface::build(flat) == nullptr);
  TriangleMesh out_of_range = box_mesh(1, 1, 1);
  out_of_range.triangles[3](1) = 8;
  CHECK(MeshSurface::build(out_of_range) == nullptr);
  // A shape without a surface is never hit and has no area.
  const Shape none = Shape::mesh(nullptr);
  double t;
  Eigen::Vector3d n;
  CHECK_FALSE(intersect(none, Eigen::Vector3d(0, 0, -1), Eigen::Vector3d::UnitZ(), 0.0, t, n));
  CHECK(none.area() == 0.0);
}

TEST_CASE("mesh samples are uniform by area and lie on the surface; the distance is signed when closed",
          "[sim][mesh]") {
  const auto box = MeshSurface::build(box_mesh(0.1, 0.2, 0.4));
  REQUIRE(box);
  const Eigen::Isometry3d T = test::pose(0.7, {0.3, -0.2, 0.9}, {0.5, 0.1, 0.2});
  const Shape s = Shape::mesh(box, T);
  CHECK(s.area() == Approx(2 * (0.02 + 0.04 + 0.08)).epsilon(1e-12));
  Rng rng(3);
  const SurfaceSample sample = sample_surface(s, 20000, 0.0, rng);
  // The share of the samples on the faces normal to each axis follows the faces' areas.
  Eigen::Vector3d share = Eigen::Vector3d::Zero();
  for (Index i = 0; i < sample.points.cols(); ++i) {
    CHECK(std::abs(signed_distance(s, sample.points.col(i))) < 1e-12);
    const Eigen::Vector3d local_n = T.linear().transpose() * sample.normals.col(i);
    Index axis;
    local_n.cwiseAbs().maxCoeff(&axis);
    share(axis) += 1.0 / static_cast<double>(sample.points.cols());
  }
  const Eigen::Vector3d expected = Eigen::Vector3d(0.08, 0.04, 0.02) / 0.14;  // faces normal to x, y, z
  CHECK((share - expected).cwiseAbs().maxCoeff() < 0.015);  // ~4 sigma of 20000 draws
  // Signed distance: inside negative, outside positive, the box's own values.
  const Shape analytic = Shape::box(0.1, 0.2, 0.4, T);
  for (const Eigen::Vector3d& local : {Eigen::Vector3d(0.01, 0.02, 0.03), Eigen::Vector3d(0.2, 0, 0),
                                      Eigen::Vector3d(0.04, -0.09, 0.19), Eigen::Vector3d(0.3, 0.3, 0.3)}) {
    const Eigen::Vector3d p = T * local;
    CHECK(signed_distance(s, p) == Approx(signed_distance(analytic, p)).margin(1e-12));
  }
  // Open: unsigned.
  const Shape tube = Shape::mesh(MeshSurface::build(open_tube(0.04, 0.1, 64)));
  CHECK(signed_distance(tube, Eigen::Vector3d::Zero()) == Approx(0.04 * std::cos(constants::pi<double> / 64)).epsilon(1e-9));
}

TEST_CASE("a rendered sphere mesh has the analytic sphere's depth within 0.5 mm", "[sim][mesh]") {
  const double r = 0.06;
  const auto surface = MeshSurface::build(make_icosphere(r, 5));  // 20480 triangles
  REQUIRE(surface);
  CHECK(surface->topology().closed());
  const Eigen::Isometry3d T = test::pose(0.4, {0.1, 0.02, 0.0}, {0.3, 0.5, 0.1});
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(0.5, 0.3, 0.4), Eigen::Vector3d(-0.2, -0.6, -0.3)}) {
    double max_dz;
    Index both, only_one;
    compare_renders(Shape::mesh(surface, T), Shape::sphere(r, T), look_at(T * eye, T.translation()), max_dz, both,
                    only_one);
    INFO("pixels seen by both " << both << ", by one " << only_one << ", max |dz| " << max_dz);
    CHECK(both > 1000);
    CHECK(max_dz < 0.5e-3);
    CHECK(only_one < both / 100);  // the silhouette only: the mesh is inscribed
  }
}

TEST_CASE("a rendered box mesh is the analytic box, and no ray leaks between its triangles", "[sim][mesh]") {
  const auto surface = MeshSurface::build(box_mesh(0.12, 0.08, 0.2));
  REQUIRE(surface);
  const Eigen::Isometry3d T = test::pose(1.1, {0.0, 0.0, 0.1}, {0.2, -0.3, 0.4});
  // Looking at a corner: the diagonals of three faces split the view.
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(0.4, 0.4, 0.4), Eigen::Vector3d(0.5, 0.0, 0.1)}) {
    double max_dz;
    Index both, only_one;
    compare_renders(Shape::mesh(surface, T), Shape::box(0.12, 0.08, 0.2, T), look_at(T * eye, T.translation()),
                    max_dz, both, only_one);
    INFO("pixels seen by both " << both << ", by one " << only_one << ", max |dz| " << max_dz);
    CHECK(both > 1000);
    CHECK(max_dz < 1e-9);
    CHECK(only_one <= 2);  // rays that graze the silhouette exactly
  }
}

TEST_CASE("an open mesh is rendered like the uncapped cylinder, its inside seen through the rim",
          "[sim][mesh]") {
  const double r = 0.04, h = 0.12;
  const auto surface = MeshSurface::build(open_tube(r, h, 512));
  REQUIRE(surface);
  CHECK_FALSE(surface->topology().closed());
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // From above and to the side: the inner wall shows through the open top.
  double max_dz;
  Index both, only_one;
  compare_renders(Shape::mesh(surface, T), Shape::cylinder(r, h, false, T),
                  look_at(Eigen::Vector3d(0.25, 0.1, 0.35), Eigen::Vector3d::Zero()), max_dz, both, only_one);
  INFO("pixels seen by both " << both << ", by one " << only_one << ", max |dz| " << max_dz);
  CHECK(both > 1000);
  CHECK(max_dz < 0.5e-3);
  CHECK(only_one < both / 100);
}

TEST_CASE("the scanned household meshes read, closed and outward (Google Scanned Objects, CC BY 4.0)",
          "[sim][mesh][data]") {
  // A few meshes across the set: a box, a jar, the ball and an open pot (labels.json's classes).
  for (const char* name : {"Beetle_Adventure_Racing_Nintendo_64", "Ecoforms_Plant_Container_Urn_55_Avocado",
                           "Toys_R_Us_Treat_Dispenser_Smart_Puzzle_Foobler", "Threshold_Ramekin_White_Porcelain"}) {
    const std::string path = test::shared_mesh_path(std::string(name) + ".obj");
    if (!test::present(path)) continue;
    TriangleMesh m;
    const io::IoResult r = read_obj(path, m);
    INFO(r.message);
    REQUIRE(r.ok);
    const auto surface = MeshSurface::build(m);
    REQUIRE(surface);
    CHECK(surface->topology().closed());
    CHECK(mesh_volume(m) > 0.0);
    // It rests on z = 0 (the scan's frame), and a ray down its middle hits its top.
    CHECK(surface->bounds().min().z() == Approx(0.0).margin(2e-3));
    const Eigen::Vector3d c = surface->bounds().center();
    double t;
    Eigen::Vector3d n;
    REQUIRE(surface->intersect(Eigen::Vector3d(c.x(), c.y(), 1.0), -Eigen::Vector3d::UnitZ(), 0.0, t, n));
    CHECK(1.0 - t <= surface->bounds().max().z() + 1e-12);
    CHECK(n.z() > 0.0);  // outward: the top faces up
  }
}

TEST_CASE("the scanned catalogue reads labels.json, and a malformed one is rejected naming the entry",
          "[sim][mesh]") {
  const std::string dir = std::string(P_tmpdir) + "/surfgrasp_catalogue_test";
  std::system(("mkdir -p '" + dir + "'").c_str());
  const auto write = [&](const std::string& text) { std::ofstream(dir + "/labels.json") << text; };
  const std::string good =
      R"({"objects": {"Jar": {"class": "cylinder", "extents_m": [0.1, 0.1, 0.08], "family": "jars",
          "stats": {"fill": 0.78, "circularity": 0.99, "sphericity": 0.8}},
        "Bowl": {"class": "other", "extents_m": [0.2, 0.2, 0.07], "note": "open",
          "stats": {"fill": 0.3, "circularity": 0.98, "sphericity": 0.7}}}})";
  write(good);
  std::vector<ScannedObject> cat;
  io::IoResult r = read_scanned_catalogue(dir, cat);
  INFO(r.message);
  REQUIRE(r.ok);
  REQUIRE(cat.size() == 2);
  CHECK(cat[0].name == "Bowl");  // name order
  CHECK(cat[0].label == MeshLabel::other);
  CHECK(cat[0].nearest_primitive() == PrimitiveClass::cylinder);
  CHECK(cat[0].group() == "Bowl");
  CHECK(cat[1].group() == "jars");
  PrimitiveClass cls;
  CHECK(cat[1].primitive(cls));
  CHECK(cls == PrimitiveClass::cylinder);
  CHECK(cat[1].extents == Eigen::Vector3d(0.1, 0.1, 0.08));
  const struct {
    std::string text, reason;
  } bad[] = {
      {"{", "labels.json: not JSON"},
      {R"({"things": {}})", "no \"objects\""},
      {R"({"objects": {"A": {"class": "cone", "extents_m": [1, 1, 1], "stats": {"fill": 1, "circularity": 1, "sphericity": 1}}}})",
       "object 'A' has no class"},
      {R"({"objects": {"A": {"class": "box", "extents_m": [1, -1, 1], "stats": {"fill": 1, "circularity": 1, "sphericity": 1}}}})",
       "object 'A' has an extent that is not a positive number"},
      {R"({"objects": {"A": {"class": "box", "extents_m": [1, 1], "stats": {"fill": 1, "circularity": 1, "sphericity": 1}}}})",
       "object 'A' has no three extents_m"},
      {R"({"objects": {"A": {"class": "box", "extents_m": [1, 1, 1], "stats": {"fill": 1}}}})",
       "object 'A' has no stats"},
      {R"({"objects": {"../A": {"class": "box", "extents_m": [1, 1, 1], "stats": {"fill": 1, "circularity": 1, "sphericity": 1}}}})",
       "is not a file stem"},
  };
  for (const auto& b : bad) {
    write(b.text);
    std::vector<ScannedObject> kept = cat;
    r = read_scanned_catalogue(dir, kept);
    INFO(b.text);
    CHECK_FALSE(r.ok);
    CHECK(r.message.rfind(dir + "/labels.json: ", 0) == 0);
    CHECK(r.message.find(b.reason) != std::string::npos);
    CHECK(kept.size() == 2);  // untouched
  }
  std::system(("rm -rf '" + dir + "'").c_str());
}

TEST_CASE("a mesh rests on the table in each pose, and is captured like the analytic objects", "[sim][mesh]") {
  const auto surface = MeshSurface::build(box_mesh(0.16, 0.08, 0.04));
  REQUIRE(surface);
  Rng rng(11);
  for (const RestPose pose : {RestPose::upright, RestPose::lying, RestPose::tilted}) {
    INFO(to_string(pose));
    const Eigen::Isometry3d T = rest_on_table(*surface, pose, Eigen::Vector2d(0.02, -0.01), rng);
    Eigen::AlignedBox3d world;
    for (Index i = 0; i < surface->mesh().vertices.cols(); ++i) world.extend(T * surface->mesh().vertices.col(i));
    CHECK(world.min().z() == Approx(0.0).margin(1e-12));  // touching the table, not in it
    CHECK(world.center().head<2>().isApprox(Eigen::Vector2d(0.02, -0.01), 1e-12));
    const double up = (T.linear() * Eigen::Vector3d::UnitZ()).z();
    if (pose == RestPose::upright) CHECK(world.sizes().z() == Approx(0.04).epsilon(1e-12));
    if (pose == RestPose::lying) {
      CHECK(std::abs(up) < 1e-12);  // turned onto a side face: 16 or 8 cm tall
      CHECK((world.sizes().z() == Approx(0.16).epsilon(1e-9) || world.sizes().z() == Approx(0.08).epsilon(1e-9)));
    }
    if (pose == RestPose::tilted) {
      CHECK(up < std::cos(10.0 * constants::pi<double> / 180) + 1e-12);
      CHECK(up > std::cos(25.0 * constants::pi<double> / 180) - 1e-12);
    }
    ObjectCapture cap;
    View view;
    view.distance = 1.0;
    view.elevation = 0.6;
    REQUIRE(capture_shape(Shape::mesh(surface, T), PrimitiveClass::box, view, 5, CaptureParams{}, cap) == Status::ok);
    CHECK(cap.family == -1);
    CHECK(cap.cls == PrimitiveClass::box);
    CHECK(cap.cluster.cols() > 200);
    // Every point of the cluster is on the box (the sensor's noise aside: a few mm at 1 m).
    for (Index i = 0; i < cap.cluster.cols(); ++i)
      CHECK(std::abs(signed_distance(cap.object, cap.T_world_camera * cap.cluster.col(i).cast<double>())) < 0.012);
  }
}

TEST_CASE("table-top scenes place scanned meshes beside the families, with their truth", "[sim][mesh]") {
  TableSceneParams p;
  p.min_objects = p.max_objects = 5;
  p.mesh_fraction = 0.6;
  p.camera.width = 320;  // a quarter of the rays: the placement is what is tested
  p.camera.height = 240;
  p.camera.fx = p.camera.fy = 262.5;
  p.camera.cx = 159.5;
  p.camera.cy = 119.5;
  p.meshes.push_back({"flat_box_mesh", MeshSurface::build(box_mesh(0.14, 0.09, 0.03)), PrimitiveClass::box, false});
  p.meshes.push_back({"ball_mesh", MeshSurface::build(make_icosphere(0.04, 3)), PrimitiveClass::sphere, false});
  int scanned = 0, seen = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    TableScene s;
    REQUIRE(make_table_scene(seed, p, s) == Status::ok);
    REQUIRE(s.objects.size() == 5);
    for (const ObjectTruth& t : s.objects) {
      const Shape& shape = s.shapes[static_cast<std::size_t>(t.shape)];
      CHECK((t.mesh >= 0) == (shape.type == ShapeType::mesh));
      CHECK((t.mesh >= 0) == (t.family < 0));
      if (t.mesh < 0) continue;
      ++scanned;
      seen += t.visible_points > 0;
      CHECK(t.cls == p.meshes[static_cast<std::size_t>(t.mesh)].cls);
      CHECK(object_name(p, t) == p.meshes[static_cast<std::size_t>(t.mesh)].name);
      // Resting on the table top, not in it.
      double lowest = 1e9;
      const auto& v = shape.surface->mesh().vertices;
      for (Index i = 0; i < v.cols(); ++i) lowest = std::min(lowest, (shape.T_world_shape * v.col(i)).z());
      CHECK(lowest == Approx(0.0).margin(1e-9));
    }
  }
  CHECK(scanned >= 6);  // about 60 % of 20
  CHECK(seen >= scanned - 2);  // a few may hide behind others
  // Without meshes nothing is drawn for them: the scene is the one the families alone give.
  TableSceneParams plain;
  plain.camera = p.camera;
  TableScene a, b;
  p.meshes.clear();
  p.min_objects = plain.min_objects;
  p.max_objects = plain.max_objects;
  REQUIRE(make_table_scene(7, plain, a) == Status::ok);
  REQUIRE(make_table_scene(7, p, b) == Status::ok);
  CHECK(a.frame.shape_id == b.frame.shape_id);
  // A scene mesh without a surface is refused.
  p.meshes.push_back({"none", nullptr, PrimitiveClass::box, false});
  CHECK(make_table_scene(7, p, a) == Status::invalid_argument);
}

TEST_CASE("the scanned catalogue loads as scene meshes, with or without its other objects", "[sim][mesh][data]") {
  if (!test::present(test::shared_mesh_path("labels.json"))) return;
  std::vector<SceneMesh> all;
  REQUIRE(load_scene_meshes(SURFGRASP_SHARED_MESH_DIR, true, all).ok);
  CHECK(all.size() == 200);
  int primitives = 0;
  for (const SceneMesh& m : all) {
    primitives += !m.other;
    CHECK(m.surface->topology().closed());
  }
  CHECK(primitives == 160);  // 148 boxes, 11 cylinders, 1 sphere (its README)
  std::vector<SceneMesh> none;
  const io::IoResult r = load_scene_meshes("/nonexistent", true, none);
  CHECK_FALSE(r.ok);
  CHECK(r.message.rfind("/nonexistent/labels.json: cannot open file", 0) == 0);
}
