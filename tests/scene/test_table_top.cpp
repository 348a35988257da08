// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The table-top stage end to end: simulated scenes with known objects (every one found, one
// cluster each, class and primitive right), float against double, organized against unorganized
// (and shuffled), PCL's mug and milk scenes, and bad input.

#include <algorithm>
#include <numeric>
#include <string>

#include "support/catch.hpp"
#include "support/shared_data.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/scene/table_top.hpp"
#include "surfgrasp/sim/scenes.hpp"

using namespace surfgrasp;

namespace {

sim::TableSceneParams regular_families() {
  sim::TableSceneParams p;
  // The families whose primitive is exact (irregular fruit and strongly rounded boxes are
  // measured in docs/scene.md, not held to millimetres here).
  p.families = {"carton", "cereal_box", "cube_box", "can", "bottle", "jar", "tube", "lying_can", "ball", "orange"};
  return p;
}

// Scene `seed` of `sp`, rendered into `scene` and analysed with the defaults (a support plane found).
SceneResult analyzed_scene(std::uint64_t seed, const sim::TableSceneParams& sp, sim::TableScene& scene) {
  REQUIRE(sim::make_table_scene(seed, sp, scene) == Status::ok);
  const Eigen::Matrix3Xf pts = scene.frame.points.cast<float>();
  SceneResult r = analyze_table_top(make_point_span(pts), scene.frame.width, scene.frame.height);
  REQUIRE(r.status == Status::ok);
  return r;
}

}  // namespace

TEST_CASE("simulated table tops: every object found once, its class and primitive right", "[scene]") {
  const sim::TableSceneParams sp = regular_families();
  int checked = 0, confident = 0;
  for (const std::uint64_t seed : {11u, 12u, 13u, 14u}) {
    sim::TableScene scene;
    const SceneResult r = analyzed_scene(seed, sp, scene);
    // The table: its normal is world z seen from the camera, its offset the camera's height.
    const Eigen::Isometry3d T_cw = scene.T_world_camera.inverse();
    const Eigen::Vector3d up = T_cw.linear() * Eigen::Vector3d::UnitZ();
    CHECK(r.support.plane.normal.dot(up) > std::cos(0.01));
    CHECK(r.support.plane.d == Approx(scene.T_world_camera.translation().z()).margin(0.004));
    std::vector<int> clusters_of(scene.objects.size(), 0);
    for (const SceneObject& o : r.objects) {
      const Index k = sim::match_truth(scene, o.indices).object;
      REQUIRE(k >= 0);  // no cluster of the table, the floor or the legs
      ++clusters_of[static_cast<std::size_t>(k)];
      const sim::ObjectTruth& t = scene.objects[static_cast<std::size_t>(k)];
      CAPTURE(seed, sim::object_families()[static_cast<std::size_t>(t.family)].name, t.visible_points);
      REQUIRE(o.fit_status == Status::ok);
      // An object mostly hidden behind another may be misread; one seen by 1000 pixels may not.
      if (t.visible_points >= 1000) CHECK(o.cls == t.cls);
      if (o.cls != t.cls) continue;
      const Eigen::Vector3d c = T_cw * t.center;
      CHECK((o.pose.center - c).norm() < 0.005);
      if (t.cls == PrimitiveClass::sphere) CHECK(std::abs(o.sphere.radius - t.radius) < 0.005);
      if (t.cls == PrimitiveClass::cylinder) {
        CHECK(std::abs(o.cylinder.radius - t.radius) < 0.005);
        CHECK(std::abs(o.cylinder.height - t.dimensions.z()) < 0.01);
        const Eigen::Vector3d axis = T_cw.linear() * t.axes.col(2);
        CHECK(std::abs(o.cylinder.axis.dot(axis)) > std::cos(0.05));
      }
      if (t.cls == PrimitiveClass::box) {
        CHECK(std::abs(o.box.extents(2) - t.dimensions.z()) < 0.005);
        CHECK(std::abs(o.box.extents(0) - std::max(t.dimensions.x(), t.dimensions.y())) < 0.008);
        CHECK(std::abs(o.box.extents(1) - std::min(t.dimensions.x(), t.dimensions.y())) < 0.008);
      }
      // The pose's frame is a rotation and its z is the primitive's up axis.
      CHECK(std::abs(o.pose.orientation.norm() - 1.0) < 1e-9);
      ++checked;
      confident += o.confident;
    }
    for (std::size_t k = 0; k < scene.objects.size(); ++k)
      if (scene.objects[k].visible_points >= 300) CHECK(clusters_of[k] == 1);
  }
  CHECK(checked >= 12);
  CHECK(confident >= checked * 9 / 10);  // the descriptor and the fit agree on clean primitives
}

TEST_CASE("objects that are none of the three are mostly not confident, and keep a class", "[scene][data]") {
  // Scanned mugs, shoes, pots, toys (Google Scanned Objects, CC BY 4.0) alone on the table.
  if (!test::present(test::shared_mesh_path("labels.json"))) return;
  sim::TableSceneParams sp;
  std::vector<sim::SceneMesh> all;
  REQUIRE(sim::load_scene_meshes(SURFGRASP_SHARED_MESH_DIR, true, all).ok);
  for (sim::SceneMesh& m : all)
    if (m.other) sp.meshes.push_back(std::move(m));
  sp.mesh_fraction = 1.0;
  int seen = 0, unconfident = 0;
  for (const std::uint64_t seed : {31u, 32u, 33u, 34u, 35u, 36u}) {
    sim::TableScene scene;
    const SceneResult r = analyzed_scene(seed, sp, scene);
    for (const SceneObject& o : r.objects) {
      const Index k = sim::match_truth(scene, o.indices).object;
      if (k < 0 || scene.objects[static_cast<std::size_t>(k)].visible_points < 300) continue;
      ++seen;
      unconfident += !o.confident;
      CHECK(o.fit_status == Status::ok);  // it keeps its nearest class and that class's primitive
    }
  }
  CHECK(seen >= 15);
  CHECK(unconfident >= seen / 2);  // 14 of 24 when written; primitives: under 1 in 10 (above)
}

TEST_CASE("flat cylinders are cylinders: discs and flat cans by their round footprint", "[scene]") {
  // Their side band is too short for a side fit (the segmentation cuts the lowest centimetre),
  // and the descriptor sees mostly a plane: the footprint decides (docs/scene.md).
  sim::TableSceneParams sp;
  sp.families = {"disc", "flat_can", "thin_box"};
  int cylinders = 0, right = 0, boxes = 0, boxes_right = 0;
  for (const std::uint64_t seed : {21u, 22u, 23u, 24u, 25u}) {
    sim::TableScene scene;
    const SceneResult r = analyzed_scene(seed, sp, scene);
    const Eigen::Isometry3d T_cw = scene.T_world_camera.inverse();
    for (const SceneObject& o : r.objects) {
      const Index k = sim::match_truth(scene, o.indices).object;
      REQUIRE(k >= 0);
      const sim::ObjectTruth& t = scene.objects[static_cast<std::size_t>(k)];
      if (t.visible_points < 300) continue;
      CAPTURE(seed, sim::object_name(sp, t), t.visible_points, to_string(o.veto));
      if (t.cls == PrimitiveClass::box) {
        ++boxes;
        boxes_right += o.cls == PrimitiveClass::box;
        CHECK(o.veto != Veto::round_footprint);  // a thin box's footprint is a rectangle
        continue;
      }
      ++cylinders;
      right += o.cls == PrimitiveClass::cylinder;
      if (o.cls != PrimitiveClass::cylinder) continue;
      CHECK(std::abs(o.cylinder.radius - t.radius) < 0.005);
      CHECK(std::abs(o.cylinder.height - t.dimensions.z()) < 0.01);
      CHECK((o.pose.center - T_cw * t.center).norm() < 0.01);
    }
  }
  CHECK(cylinders >= 10);
  CHECK(right >= cylinders - 1);
  CHECK(boxes_right == boxes);
}

TEST_CASE("the scene stage: float and double, organized and unorganized agree", "[scene]") {
  sim::TableScene scene;
  REQUIRE(sim::make_table_scene(21, regular_families(), scene) == Status::ok);
  const Eigen::Matrix3Xf pf = scene.frame.points.cast<float>();
  const SceneResult a = analyze_table_top(make_point_span(pf), scene.frame.width, scene.frame.height);
#if SURFGRASP_WITH_DOUBLE
  const SceneResult b = analyze_table_top(make_point_span(scene.frame.points), scene.frame.width, scene.frame.height);
#else
  const SceneResult b = a;  // the firmware profile is float only: no double half to compare
#endif
  // Unorganized and shuffled: the kd-tree clusters the same objects.
  std::vector<Index> order(static_cast<std::size_t>(pf.cols()));
  std::iota(order.begin(), order.end(), 0);
  sim::Rng rng(5);
  for (std::size_t i = order.size() - 1; i > 0; --i) std::swap(order[i], order[rng.next() % (i + 1)]);
  Eigen::Matrix3Xf shuffled(3, pf.cols());
  for (std::size_t k = 0; k < order.size(); ++k) shuffled.col(static_cast<Index>(k)) = pf.col(order[k]);
  const SceneResult c = analyze_table_top(make_point_span(shuffled), 0, 0);
  REQUIRE(a.status == Status::ok);
  REQUIRE(b.status == Status::ok);
  REQUIRE(c.status == Status::ok);
  REQUIRE(a.objects.size() == b.objects.size());
  REQUIRE(a.objects.size() == c.objects.size());
  for (std::size_t k = 0; k < a.objects.size(); ++k) {
    CAPTURE(k);
    CHECK(a.objects[k].cls == b.objects[k].cls);
    CHECK(a.objects[k].cls == c.objects[k].cls);
    CHECK((a.objects[k].pose.center - b.objects[k].pose.center).norm() < 0.002);
    CHECK((a.objects[k].pose.center - c.objects[k].pose.center).norm() < 0.002);
    // The same points, whatever their order (sizes within a pixel or two of the grid's difference).
    const double na = double(a.objects[k].indices.size()), nc = double(c.objects[k].indices.size());
    CHECK(std::abs(na - nc) <= 0.01 * na);
  }
}

TEST_CASE("PCL's mug scene: a cylinder of radius about 4 cm standing on the table", "[scene][data]") {
  io::Cloud cloud;
  if (!test::load_shared("table_scene_mug_stereo_textured.pcd", cloud)) return;
  const Eigen::Matrix3Xf pts = cloud.xyz<float>();
  const SceneResult r = analyze_table_top(make_point_span(pts), cloud.width, cloud.height);
  REQUIRE(r.status == Status::ok);
  REQUIRE(!r.objects.empty());
  const SceneObject& mug = r.objects.front();  // the largest cluster
  CHECK(mug.cls == PrimitiveClass::cylinder);
  REQUIRE(mug.fit_status == Status::ok);
  CHECK(mug.cylinder.radius == Approx(0.0396).margin(0.004));  // PCL's tutorial: 0.0396 m
  CHECK(mug.cylinder.axis.dot(r.support.plane.normal) > std::cos(5.0 * constants::pi<double> / 180.0));
  // PCL's axis passes through (0.0452, 0.0925, 0.7902); it leans 14 deg off the table's normal
  // (one RANSAC run with a 5 cm threshold), ours stands: 1.5 cm apart at that point.
  const Eigen::Vector3d q(0.0452105, 0.0924601, 0.790215);
  const Eigen::Vector3d d = q - mug.cylinder.center;
  CHECK((d - d.dot(mug.cylinder.axis) * mug.cylinder.axis).norm() < 0.015);
  CHECK(mug.cylinder.height == Approx(0.10).margin(0.02));
}

TEST_CASE("PCL's milk scene: the carton is a box, the bleach bottle a cylinder", "[scene][data]") {
  io::Cloud cloud;
  if (!test::load_shared("milk_cartoon_all_small_clorox.pcd", cloud)) return;
  const Eigen::Matrix3Xf pts = cloud.xyz<float>();
  const SceneResult r = analyze_table_top(make_point_span(pts), cloud.width, cloud.height);
  REQUIRE(r.status == Status::ok);
  REQUIRE(r.objects.size() >= 3);
  // The carton is the largest cluster: a box standing on the floor, about 9.5 x 9.5 x 24 cm.
  const SceneObject& carton = r.objects[0];
  CHECK(carton.cls == PrimitiveClass::box);
  CHECK(carton.veto == Veto::none);
  CHECK(carton.box.extents(0) == Approx(0.095).margin(0.01));
  CHECK(carton.box.extents(1) == Approx(0.095).margin(0.01));
  CHECK(carton.box.extents(2) == Approx(0.24).margin(0.015));
  // The bleach bottle: the next one, a standing cylinder.
  const SceneObject& bottle = r.objects[1];
  CHECK(bottle.cls == PrimitiveClass::cylinder);
  CHECK(bottle.cylinder.axis.dot(r.support.plane.normal) > std::cos(0.2));
}

TEST_CASE("the scene stage: bad input gives a status", "[scene]") {
  Eigen::Matrix3Xf nan = Eigen::Matrix3Xf::Constant(3, 1000, std::numeric_limits<float>::quiet_NaN());
  const SceneResult r = analyze_table_top(make_point_span(nan), 0, 0);
  CHECK(r.status != Status::ok);
  CHECK(r.objects.empty());
  Eigen::Matrix3Xf pts = Eigen::Matrix3Xf::Random(3, 1000);
  SceneParams p;
  p.cluster_tolerance = 0.0;
  CHECK(analyze_table_top(make_point_span(pts), 0, 0, p).status == Status::invalid_argument);
  p = SceneParams{};
  p.min_cluster = 10;
  p.max_cluster = 5;
  CHECK(analyze_table_top(make_point_span(pts), 0, 0, p).status == Status::invalid_argument);
  // A frame with no horizontal plane: a sphere alone.
  sim::Rng rng(3);
  const sim::SurfaceSample s = sim::sample_surface(sim::Shape::sphere(0.3, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 1.5))), 5000, 0.0, rng);
  const Eigen::Matrix3Xf ball = s.points.cast<float>();
  CHECK(analyze_table_top(make_point_span(ball), 0, 0).status != Status::ok);
}
