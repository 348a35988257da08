// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Grasp candidates on planted primitives (top grasps approach along the table normal, side grasps
// parallel to the table, widths within the gripper's, right-handed frames), the gripper's
// collision test on constructed cases, the default mounting, and ranking on simulated scenes:
// every object gets a collision-free reachable grasp, kappa in (0, 1], best first.

#include <cmath>

#include "support/catch.hpp"
#include "surfgrasp/grasp/ranking.hpp"
#include "surfgrasp/scene_grasps.hpp"
#include "surfgrasp/sim/scenes.hpp"

using namespace surfgrasp;

namespace {

const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();
const Eigen::Vector3d kEye(0.0, -0.9, 0.7);  // the sensor, in front of and above the objects

SceneObject box_object(double sx, double sy, double sz, double yaw) {
  SceneObject o;
  o.cls = PrimitiveClass::box;
  o.box.center = Eigen::Vector3d(0.0, 0.0, 0.5 * sz);
  o.box.axes = Eigen::AngleAxisd(yaw, kUp).toRotationMatrix();
  o.box.extents = Eigen::Vector3d(sx, sy, sz);
  return o;
}

// The candidates around a scene object's primitive (none for a failed fit), as the planner takes them.
int candidates(const SceneObject& o, const Eigen::Vector3d& up, const Eigen::Vector3d& eye, const GraspParams& p,
               std::vector<Grasp>& out) {
  const std::optional<Primitive> prim = primitive_of(o);
  return prim ? grasp_candidates(*prim, o.id, up, eye, p, out) : 0;
}

void check_frame(const Grasp& g, const GraspParams& p) {
  CHECK(std::abs(g.approach.norm() - 1.0) < 1e-9);
  CHECK(std::abs(g.closing.norm() - 1.0) < 1e-9);
  CHECK(std::abs(g.approach.dot(g.closing)) < 1e-9);
  const Eigen::Matrix3d R = g.orientation.toRotationMatrix();
  CHECK((R.col(2) - g.approach).norm() < 1e-9);
  CHECK((R.col(0) - g.closing).norm() < 1e-9);
  CHECK(R.determinant() == Approx(1.0));
  CHECK(g.width > 0.0);
  CHECK(g.width <= p.gripper.max_width);
  // The pre-grasp is back along the approach.
  CHECK((g.position - g.pregrasp).dot(g.approach) > p.standoff - 1e-9);
}

}  // namespace

TEST_CASE("box grasps: top ones along the table normal, side ones onto the faces the sensor sees", "[grasp]") {
  GraspParams p;
  const SceneObject o = box_object(0.12, 0.07, 0.2, 0.4);
  std::vector<Grasp> g;
  const int n = candidates(o, kUp, kEye, p, g);
  REQUIRE(n == static_cast<int>(g.size()));
  int tops = 0, sides = 0;
  for (const Grasp& x : g) {
    check_frame(x, p);
    if (x.type == GraspType::top) {
      ++tops;
      CHECK((x.approach + kUp).norm() < 1e-9);
      CHECK(std::abs(x.closing.dot(kUp)) < 1e-9);
      CHECK(x.position.z() < 0.2);  // below the top: the fingers wrap it
      CHECK(x.position.z() > 0.15);
    } else {
      ++sides;
      CHECK(std::abs(x.approach.dot(kUp)) < 1e-9);  // parallel to the table
      // onto a face the sensor sees: the gripper comes from the sensor's side
      CHECK((-x.approach).dot(kEye - o.box.center) > 0.0);
    }
  }
  CHECK(tops == 2);   // closing across 7 cm and across 12 cm
  CHECK(sides == 2);  // two faces seen
  // A gripper that opens 10 cm cannot close across the 12 cm side.
  p.gripper.max_width = 0.1;
  g.clear();
  candidates(o, kUp, kEye, p, g);
  for (const Grasp& x : g) CHECK(x.width <= 0.1);
  CHECK(g.size() == 2);  // the top and the side grasp across 7 cm
}

TEST_CASE("top grasps on flat objects stop short of the table; low cans get a rim pinch", "[grasp]") {
  GraspParams p;
  // Fingertips: tip_past_grasp past the grasp point, along the approach (down).
  const auto tip_height = [&p](const Grasp& g) { return (g.position + p.gripper.tip_past_grasp * g.approach).z(); };
  for (const double h : {0.1, 0.04, 0.03, 0.022, 0.016, 0.0105}) {
    CAPTURE(h);
    std::vector<Grasp> g;
    candidates(box_object(0.12, 0.07, h, 0.3), kUp, kEye, p, g);
    int tops = 0;
    for (const Grasp& x : g) {
      if (x.type != GraspType::top) continue;
      ++tops;
      CHECK(tip_height(x) >= p.table_clearance - 1e-12);  // never into the table
      CHECK(tip_height(x) <= h - 0.002 + 1e-12);          // at least 2 mm of the object between the fingertips
      // As deep as the gripper's grip where the object is tall enough, less where it is not; on
      // an object lower than the fingertips' reach (1.8 cm) the grasp point is above its top.
      CHECK(x.position.z() ==
            Approx(h - std::min({p.gripper.grip_depth, 0.5 * h, h - p.gripper.tip_past_grasp - p.table_clearance})));
      CHECK((x.position.z() < h) == (h > p.gripper.tip_past_grasp + p.table_clearance));
    }
    CHECK(tops == 2);
  }
  // Lower than the clearance and 2 mm: no top grasp.
  std::vector<Grasp> g;
  candidates(box_object(0.12, 0.07, 0.0095, 0.3), kUp, kEye, p, g);
  for (const Grasp& x : g) CHECK(x.type != GraspType::top);
  // A tuna can, 3.3 cm tall and 8.6 cm across: its top grasp and a rim pinch, both above the table.
  SceneObject tuna;
  tuna.cls = PrimitiveClass::cylinder;
  tuna.cylinder.axis = kUp;
  tuna.cylinder.radius = 0.043;
  tuna.cylinder.height = 0.033;
  tuna.cylinder.center = Eigen::Vector3d(0.0, 0.0, 0.0165);
  g.clear();
  candidates(tuna, kUp, kEye, p, g);
  int tops = 0, pinches = 0;
  for (const Grasp& x : g) {
    if (x.type == GraspType::side) continue;
    tops += x.type == GraspType::top;
    pinches += x.type == GraspType::pinch;
    CHECK(tip_height(x) >= p.table_clearance - 1e-12);
  }
  CHECK(tops == 1);
  CHECK(pinches == 1);  // under low_height: a pinch on the rim too
  tuna.cylinder.height = 0.05;
  tuna.cylinder.center.z() = 0.025;
  g.clear();
  candidates(tuna, kUp, kEye, p, g);
  for (const Grasp& x : g) CHECK(x.type != GraspType::pinch);  // 5 cm: not low, fits, not thin
}

TEST_CASE("cylinder and sphere grasps", "[grasp]") {
  GraspParams p;
  SceneObject can;
  can.cls = PrimitiveClass::cylinder;
  can.cylinder.center = Eigen::Vector3d(0.1, 0.0, 0.06);
  can.cylinder.axis = kUp;
  can.cylinder.radius = 0.033;
  can.cylinder.height = 0.12;
  std::vector<Grasp> g;
  candidates(can, kUp, kEye, p, g);
  int sides = 0, tops = 0, pinches = 0;
  for (const Grasp& x : g) {
    check_frame(x, p);
    if (x.type == GraspType::side) {
      ++sides;
      CHECK(std::abs(x.approach.dot(kUp)) < 1e-9);
      CHECK(x.width == Approx(2 * 0.033 + p.gripper.clearance));
      // approaching the axis
      const Eigen::Vector3d to_axis = can.cylinder.center - x.position;
      CHECK(to_axis.dot(x.approach) > -1e-9);
    }
    tops += x.type == GraspType::top;
    pinches += x.type == GraspType::pinch;
  }
  CHECK(sides == p.azimuths);
  CHECK(tops == 1);
  CHECK(pinches == 0);  // it fits the gripper and is not thin
  // A wide pot: no top grasp across it, a pinch on its rim instead.
  can.cylinder.radius = 0.1;
  g.clear();
  candidates(can, kUp, kEye, p, g);
  for (const Grasp& x : g) CHECK(x.type == GraspType::pinch);
  REQUIRE(g.size() == 1);
  CHECK(g[0].width == Approx(p.gripper.pinch_width));
  CHECK((g[0].approach + kUp).norm() < 1e-9);
  // A lying can: from above, closing across its axis.
  can.cylinder.radius = 0.033;
  can.cylinder.axis = Eigen::Vector3d::UnitX();
  can.cylinder.center.z() = 0.033;
  g.clear();
  candidates(can, kUp, kEye, p, g);
  REQUIRE(g.size() == 3);
  for (const Grasp& x : g) {
    CHECK(x.type == GraspType::top);
    CHECK(std::abs(x.closing.dot(Eigen::Vector3d::UnitX())) < 1e-9);
  }
  SceneObject ball;
  ball.cls = PrimitiveClass::sphere;
  ball.sphere.center = Eigen::Vector3d(0, 0, 0.04);
  ball.sphere.radius = 0.04;
  g.clear();
  candidates(ball, kUp, kEye, p, g);
  CHECK(g.size() == static_cast<std::size_t>(1 + p.azimuths));
  // A failed fit gives nothing.
  ball.fit_status = Status::degenerate;
  g.clear();
  CHECK(candidates(ball, kUp, kEye, p, g) == 0);
}

TEST_CASE("the gripper's collision test", "[grasp][collision]") {
  // The points of a 7 x 12 x 20 cm box standing on z = 0.
  sim::Rng rng(1);
  const sim::Shape shape = sim::Shape::box(0.07, 0.12, 0.2, Eigen::Isometry3d(Eigen::Translation3d(0, 0, 0.1)));
  const Eigen::Matrix3Xf pts = sim::sample_surface(shape, 4000, 0.0, rng).points.cast<float>();
  NeighborIndex<float> tree;
  REQUIRE(tree.build(make_point_span(pts)) == Status::ok);
  Plane table;  // z = 0, normal up
  GraspParams p;
  const SceneObject o = box_object(0.07, 0.12, 0.2, 0.0);
  std::vector<Grasp> g;
  candidates(o, kUp, kEye, p, g);
  const Grasp* top = nullptr;
  for (const Grasp& x : g)
    if (x.type == GraspType::top && x.width < 0.1) top = &x;
  REQUIRE(top != nullptr);
  CHECK(gripper_free(*top, p.gripper, make_point_span(pts), tree, table));
  // Fingers closer together than the box is wide go through it.
  Grasp narrow = *top;
  narrow.width = 0.04;
  CHECK_FALSE(gripper_free(narrow, p.gripper, make_point_span(pts), tree, table));
  // A top grasp pushed down to the table puts the fingertips into it.
  Grasp low = *top;
  low.position.z() = 0.005;
  NeighborIndex<float> empty;
  CHECK_FALSE(gripper_free(low, p.gripper, make_point_span(pts), empty, table));
}

TEST_CASE("default mounting: the base on the table, facing the objects", "[grasp]") {
  Plane table;
  table.normal = Eigen::Vector3d(0.0, -0.8, -0.6);
  table.d = 0.7;
  const Eigen::Isometry3d T = default_camera_pose(table);
  // The sensor sits straight above the base, d above the table.
  CHECK(T.translation().head<2>().norm() < 1e-9);
  CHECK(T.translation().z() == Approx(0.7));
  // The base's z is the table's normal; its x the optical axis on the table.
  CHECK((T.linear() * table.normal - Eigen::Vector3d::UnitZ()).norm() < 1e-9);
  const Eigen::Vector3d optical = T.linear() * Eigen::Vector3d::UnitZ();
  CHECK(optical.x() > 0.0);
  CHECK(std::abs(optical.y()) < 1e-9);
  // With objects 1.2 m in front (on the table): the base stands 0.5 m short of them, facing them.
  const Eigen::Vector3d foot = -0.7 * table.normal;
  const Eigen::Vector3d ahead = Eigen::Vector3d(0.3, 0.6, -0.8).normalized();  // on the table: orthogonal to n
  REQUIRE(std::abs(ahead.dot(table.normal)) < 1e-9);
  const Eigen::Vector3d objects = foot + 1.2 * ahead + 0.05 * table.normal;
  const Eigen::Isometry3d T2 = default_camera_pose(table, objects);
  const Eigen::Vector3d in_base = T2 * objects;
  CHECK(in_base.head<2>().norm() == Approx(0.5).margin(1e-9));
  CHECK(in_base.y() == Approx(0.0).margin(1e-9));
  CHECK(in_base.z() == Approx(0.05).margin(1e-9));
}

TEST_CASE("ranking on simulated scenes: every object gets a collision-free, reachable grasp", "[grasp][scene]") {
  sim::TableSceneParams sp;
  sp.families = {"carton", "cube_box", "can", "jar", "tube", "ball", "orange", "lying_can"};
  for (const char* arm_name : {"jaco2", "ur5"}) {
    SerialChain arm;
    REQUIRE(arm_by_name(arm_name, arm));
    for (const std::uint64_t seed : {31u, 32u}) {
      CAPTURE(arm_name, seed);
      sim::TableScene scene;
      REQUIRE(sim::make_table_scene(seed, sp, scene) == Status::ok);
      const Eigen::Matrix3Xf pts = scene.frame.points.cast<float>();
      const SceneResult r = analyze_table_top(make_point_span(pts), scene.frame.width, scene.frame.height);
      REQUIRE(r.status == Status::ok);
      Eigen::Matrix3Xf above(3, static_cast<Index>(r.support.above.size()));
      for (std::size_t k = 0; k < r.support.above.size(); ++k) above.col(static_cast<Index>(k)) = pts.col(r.support.above[k]);
      NeighborIndex<float> tree;
      REQUIRE(tree.build(make_point_span(above)) == Status::ok);
      Eigen::Vector3d middle = Eigen::Vector3d::Zero();
      for (const SceneObject& o : r.objects) middle += o.centroid / double(r.objects.size());
      const Eigen::Isometry3d T_base_camera = default_camera_pose(r.support.plane, middle);
      GraspParams gp;
      for (const SceneObject& o : r.objects) {
        if (o.indices.size() < 1000) continue;  // mostly hidden objects are not held to this
        std::vector<Grasp> g;
        if (candidates(o, r.support.plane.normal, Eigen::Vector3d::Zero(), gp, g) == 0) {
          // Only an object wider than the gripper opens, every way, has none.
          REQUIRE(o.cls != PrimitiveClass::cylinder);  // a wide cylinder still has its rim pinch
          const double narrowest = o.cls == PrimitiveClass::box ? o.box.extents(1) : 2.0 * o.sphere.radius;
          CHECK(narrowest + gp.gripper.clearance > gp.gripper.max_width);
          continue;
        }
        const std::vector<RankedGrasp> ranked =
            rank_grasps(g, arm, T_base_camera, r.support.plane, make_point_span(above), tree, gp.gripper);
        REQUIRE(ranked.size() == g.size());
        CAPTURE(o.id, to_string(o.cls), o.indices.size());
        if (!ranked.front().collision_free)
          for (const RankedGrasp& x : ranked)
            WARN(to_string(x.grasp.type) << " width " << x.grasp.width << " gripper_free " << x.gripper_free
                 << " reachable " << x.reachable << " solutions " << x.solutions << " extents " << o.box.extents.transpose()
                 << " pos " << x.base_position.transpose());
        CHECK(ranked.front().collision_free);
        CHECK(ranked.front().reachable);
        for (std::size_t k = 0; k < ranked.size(); ++k) {
          if (!ranked[k].collision_free) continue;  // its kappa (of the arm alone) may be anything
          CHECK(ranked[k].kappa > 0.0);
          CHECK(ranked[k].kappa <= 1.0);
          if (k > 0 && ranked[k - 1].collision_free) CHECK(ranked[k - 1].kappa >= ranked[k].kappa);
          // The best IK solution puts the tool on the grasp (in the base frame).
          SerialChain with_tool = arm;
          with_tool.tool = arm.tool * Eigen::Translation3d(0, 0, gripper_tool_length(gp.gripper));
          const Eigen::Isometry3d T = forward_kinematics(with_tool, ranked[k].q);
          CHECK((T.translation() - ranked[k].base_position).norm() < 1e-3);
        }
      }
    }
  }
}

TEST_CASE("ranking: the arm's links stay link_radius + table_margin above the table", "[grasp][scene]") {
  sim::TableSceneParams sp;
  sp.families = {"carton", "can", "ball"};
  sim::TableScene scene;
  REQUIRE(sim::make_table_scene(31, sp, scene) == Status::ok);
  const Eigen::Matrix3Xf pts = scene.frame.points.cast<float>();
  const SceneResult r = analyze_table_top(make_point_span(pts), scene.frame.width, scene.frame.height);
  REQUIRE(r.status == Status::ok);
  REQUIRE_FALSE(r.objects.empty());
  Eigen::Matrix3Xf above(3, static_cast<Index>(r.support.above.size()));
  for (std::size_t k = 0; k < r.support.above.size(); ++k) above.col(static_cast<Index>(k)) = pts.col(r.support.above[k]);
  NeighborIndex<float> tree;
  REQUIRE(tree.build(make_point_span(above)) == Status::ok);
  const SceneObject& o = r.objects.front();
  const Eigen::Isometry3d T_base_camera = default_camera_pose(r.support.plane, o.centroid);
  GraspParams gp;
  std::vector<Grasp> g;
  REQUIRE(candidates(o, r.support.plane.normal, Eigen::Vector3d::Zero(), gp, g) > 0);
  const SerialChain arm = jaco2_arm();
  SerialChain with_tool = arm;
  with_tool.tool = arm.tool * Eigen::Translation3d(0, 0, gripper_tool_length(gp.gripper));
  // The table in the base frame: z = 0 (default_camera_pose stands the base on it).
  const auto solutions = [&](double link_radius) {
    RankParams prm;
    prm.link_radius = link_radius;
    const std::vector<RankedGrasp> ranked = rank_grasps(g, arm, T_base_camera, r.support.plane, make_point_span(above), tree,
                                                        gp.gripper, prm);
    int total = 0, reachable = 0;
    for (const RankedGrasp& x : ranked) {
      total += x.solutions;
      reachable += x.reachable;
      if (x.solutions == 0) continue;
      // The kept solution's joint origins, flange included, clear the table by the capsules' radius.
      std::array<Eigen::Vector3d, kMaxJoints + 2> links;
      link_points(with_tool, x.q, links.data());
      for (int i = 1; i <= arm.dof; ++i) CHECK(links[static_cast<std::size_t>(i)].z() >= link_radius + prm.table_margin - 1e-9);
    }
    return std::pair<int, int>(total, reachable);
  };
  const auto [thin, thin_reachable] = solutions(0.04);
  const auto [thick, thick_reachable] = solutions(0.12);
  const auto [tall, tall_reachable] = solutions(0.28);  // more than the shoulder's 0.2755 m: no solution clears it
  CHECK(thin > 0);
  CHECK(thick <= thin);
  CHECK(tall == 0);
  // The links do not change which grasps IK reaches, only which solutions count.
  CHECK(thin_reachable == tall_reachable);
  CHECK(thick_reachable == thin_reachable);
}
