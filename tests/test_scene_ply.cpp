// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The scene in 3-D (scene_ply.hpp): every part drawn once in its colour, the file read back.
#include <cstdio>
#include <map>
#include <string>

#include "support/catch.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/pipeline.hpp"
#include "surfgrasp/scene_ply.hpp"
#include "surfgrasp/sim/scenes.hpp"

using namespace surfgrasp;

namespace {

struct Frame {
  Matrix3Xf points;
  Index width = 0, height = 0;
};

Frame table_frame(std::uint64_t seed) {
  sim::TableScene s;
  REQUIRE(sim::make_table_scene(seed, sim::TableSceneParams{}, s) == Status::ok);
  return {s.frame.points.cast<float>(), s.frame.width, s.frame.height};
}

std::map<std::tuple<int, int, int>, Index> colour_counts(const SceneMesh& m, std::size_t from, std::size_t to) {
  std::map<std::tuple<int, int, int>, Index> n;
  for (std::size_t i = from; i < to; ++i) ++n[{m.colours[i].r, m.colours[i].g, m.colours[i].b}];
  return n;
}

Index count_of(const std::map<std::tuple<int, int, int>, Index>& n, Rgb8 c) {
  const auto it = n.find({c.r, c.g, c.b});
  return it == n.end() ? 0 : it->second;
}

}  // namespace

TEST_CASE("scene_ply: points, primitives, table patch and grippers, each in its colour", "[scene_ply]") {
  const Frame f = table_frame(5);
  Pipeline<float> p(jaco2_arm());
  REQUIRE(p.process(make_point_span(f.points), f.width, f.height) == Status::ok);
  const SceneResult& scene = p.scene();
  const GraspPlan& plan = p.plan();
  REQUIRE(scene.objects.size() >= 3);
  REQUIRE(plan.selected() != nullptr);
  const SceneMesh m = scene_mesh(make_point_span(f.points), scene, plan);
  REQUIRE(m.colours.size() == m.vertices.size());

  // The measured points, in order, coloured by what they are.
  Index valid = 0, table = 0;
  std::map<PrimitiveClass, Index> by_class;
  for (Index i = 0; i < f.points.cols(); ++i) valid += is_valid_point(f.points.col(i));
  for (const Index i : scene.support.inliers) table += is_valid_point(f.points.col(i));
  for (const SceneObject& o : scene.objects)
    for (const Index i : o.indices) by_class[o.cls] += is_valid_point(f.points.col(i));
  REQUIRE(m.cloud_vertices == valid);
  const auto cloud = colour_counts(m, 0, static_cast<std::size_t>(m.cloud_vertices));
  CHECK(count_of(cloud, scene_colours::table) == table);
  for (const auto& [cls, n] : by_class) CHECK(count_of(cloud, class_point_colour(cls)) == n);
  CHECK(count_of(cloud, scene_colours::faded) == valid - table - by_class[PrimitiveClass::box] -
                                                     by_class[PrimitiveClass::cylinder] - by_class[PrimitiveClass::sphere]);

  // The meshes after them: one patch, a primitive per fitted object, 3 boxes per gripper.
  const auto meshes = colour_counts(m, static_cast<std::size_t>(m.cloud_vertices), m.vertices.size());
  CHECK(count_of(meshes, scene_colours::plane_patch) == 4);
  CHECK(count_of(meshes, scene_colours::selected_gripper) == 24);
  Index feasible = 0;
  for (const auto& ranked : plan.ranked)
    for (const RankedGrasp& g : ranked) feasible += g.collision_free && g.reachable;
  CHECK(count_of(meshes, scene_colours::other_gripper) == 24 * (feasible - 1));
  for (const SceneObject& o : scene.objects)
    if (o.fit_status == Status::ok) CHECK(count_of(meshes, class_colour(o.cls)) > 0);
  for (const auto& t : m.faces)
    for (const std::uint32_t v : t) {
      REQUIRE(v < m.vertices.size());
      CHECK(v >= static_cast<std::uint32_t>(m.cloud_vertices));  // the points stay unconnected
    }

  // The selected gripper's fingertips reach past the grasp point along the approach.
  const Grasp& g = plan.selected()->grasp;
  float reach = -1e9f;
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    if (m.colours[i] == scene_colours::selected_gripper)
      reach = std::max(reach, static_cast<float>((m.vertices[i].cast<double>() - g.position).dot(g.approach)));
  CHECK(reach == Approx(GripperModel{}.tip_past_grasp).margin(1e-4));
}

TEST_CASE("scene_ply: the file reads back vertex for vertex, and an unwritable path is an error naming it", "[scene_ply]") {
  const Frame f = table_frame(2);
  Pipeline<float> p(jaco2_arm());
  REQUIRE(p.process(make_point_span(f.points), f.width, f.height) == Status::ok);
  const SceneMesh m = scene_mesh(make_point_span(f.points), p.scene(), p.plan());
  const std::string path = "test_scene_ply_out.ply";
  REQUIRE(write_ply_mesh(path, m).ok);
  io::Cloud back;
  REQUIRE(io::read_cloud(path, back).ok);
  std::remove(path.c_str());
  REQUIRE(back.size() == m.vertices.size());
  const Matrix3Xf xyz = back.xyz<float>();
  const std::vector<double> red = back.values("red"), blue = back.values("blue");
  REQUIRE(red.size() == m.vertices.size());
  for (std::size_t i = 0; i < m.vertices.size(); i += 97) {
    CHECK(xyz.col(static_cast<Index>(i)) == m.vertices[i]);
    CHECK(red[i] == m.colours[i].r);
    CHECK(blue[i] == m.colours[i].b);
  }
  const io::IoResult bad = write_ply_mesh("/nonexistent-dir/scene.ply", m);
  CHECK_FALSE(bad.ok);
  CHECK(bad.message.find("/nonexistent-dir/scene.ply: cannot open for writing") == 0);
}

TEST_CASE("scene_ply: a frame without a table is its points alone, faded", "[scene_ply]") {
  Matrix3Xf line(3, 300);
  for (Index i = 0; i < 300; ++i) line.col(i) = Eigen::Vector3f(0.001f * i, 0.0f, 0.8f);
  line.col(7).setConstant(std::numeric_limits<float>::quiet_NaN());
  line.col(8).setZero();  // no return, as a driver marks it
  Pipeline<float> p(jaco2_arm());
  CHECK(p.process(make_point_span(line), 0, 0) != Status::ok);
  const SceneMesh m = scene_mesh(make_point_span(line), p.scene(), p.plan());
  CHECK(m.cloud_vertices == 298);
  CHECK(m.vertices.size() == 298);
  CHECK(m.faces.empty());
  for (const Rgb8& c : m.colours) CHECK(c == scene_colours::faded);
}
