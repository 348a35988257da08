// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The Pipeline object: the same answers as the stages called one by one, frame after frame with
// nothing carried over, float and double alike; either kd-tree; no allocation in steady state;
// PCL's mug scene end to end; bad frames.

#define SURFGRASP_ALLOC_GUARD_DEFINE
#include "support/alloc_guard.hpp"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "support/catch.hpp"
#include "support/shared_data.hpp"
#include "surfgrasp/pipeline.hpp"
#include "surfgrasp/sim/scenes.hpp"

using namespace surfgrasp;

namespace {

struct SimFrame {
  Matrix3Xf points;
  Index width = 0, height = 0;
};

SimFrame sim_frame(std::uint64_t seed, const sim::PinholeCamera& camera = {}) {
  sim::TableSceneParams prm;
  prm.camera = camera;
  sim::TableScene s;
  REQUIRE(sim::make_table_scene(seed, prm, s) == Status::ok);
  return {s.frame.points.cast<float>(), s.frame.width, s.frame.height};
}

// Two runs agree object by object and on the selected grasp, exactly.
void check_same(const SceneResult& a, const GraspPlan& pa, const SceneResult& b, const GraspPlan& pb) {
  REQUIRE(a.status == b.status);
  REQUIRE(a.objects.size() == b.objects.size());
  CHECK(a.support.plane.normal == b.support.plane.normal);
  CHECK(a.support.plane.d == b.support.plane.d);
  for (std::size_t k = 0; k < a.objects.size(); ++k) {
    const SceneObject &x = a.objects[k], &y = b.objects[k];
    CAPTURE(k);
    CHECK(x.indices == y.indices);
    CHECK(x.classification.scores == y.classification.scores);
    CHECK(x.cls == y.cls);
    CHECK(x.veto == y.veto);
    CHECK(x.plausible == y.plausible);
    CHECK(x.inliers == y.inliers);
    CHECK(x.rms == y.rms);
    CHECK(x.pose.center == y.pose.center);
    CHECK(x.pose.orientation.coeffs() == y.pose.orientation.coeffs());
    CHECK(x.pose.dimensions == y.pose.dimensions);
  }
  CHECK(pa.selected_object == pb.selected_object);
  CHECK(pa.selected_grasp == pb.selected_grasp);
  REQUIRE(pa.ranked.size() == pb.ranked.size());
  for (std::size_t k = 0; k < pa.ranked.size(); ++k) {
    REQUIRE(pa.ranked[k].size() == pb.ranked[k].size());
    for (std::size_t g = 0; g < pa.ranked[k].size(); ++g) {
      CHECK(pa.ranked[k][g].kappa == pb.ranked[k][g].kappa);
      CHECK(pa.ranked[k][g].collision_free == pb.ranked[k][g].collision_free);
    }
  }
  if (pa.selected() && pb.selected()) {
    CHECK(pa.selected()->kappa == pb.selected()->kappa);
    CHECK(pa.selected()->base_position == pb.selected()->base_position);
    CHECK(pa.selected()->q == pb.selected()->q);
  }
}

// The heap allocations of one frame through p (which must succeed).
std::size_t frame_allocations(Pipeline<float>& p, const Matrix3Xf& points, Index width, Index height) {
  test::AllocGuard guard;
  const Status s = p.process(make_point_span(points), width, height);
  const std::size_t count = guard.count();
  REQUIRE(s == Status::ok);
  return count;
}

}  // namespace

TEST_CASE("pipeline: PCL's real frames give the same answers as the stages one by one", "[pipeline][data]") {
  for (const test::SharedFrame& f : test::load_real_frames()) {
    CAPTURE(f.name);
    const Matrix3Xf& pts = f.points;
    const Index w = f.width, h = f.height;
    Pipeline<float> p(jaco2_arm());
    REQUIRE(p.process(make_point_span(pts), w, h) == Status::ok);
    const PipelineParams defaults;
    const SceneResult scene = analyze_table_top(make_point_span(pts), w, h, defaults.scene);
    const GraspPlan plan = plan_grasps(scene, make_point_span(pts), jaco2_arm(), defaults.grasps);
    check_same(p.scene(), p.plan(), scene, plan);
  }
}

TEST_CASE("pipeline: the same answers as the stages one by one", "[pipeline]") {
  const SimFrame f = sim_frame(5);
  const SerialChain arm = jaco2_arm();
  Pipeline<float> p(arm);
  REQUIRE(p.process(make_point_span(f.points), f.width, f.height) == Status::ok);
  CHECK(p.frames() == 1);
  const PipelineParams defaults;
  CHECK(defaults.scene.tree == NeighborBackend::native);
  const SceneResult scene = analyze_table_top(make_point_span(f.points), f.width, f.height, defaults.scene);
  const GraspPlan plan = plan_grasps(scene, make_point_span(f.points), arm, defaults.grasps);
  check_same(p.scene(), p.plan(), scene, plan);
  // Seed 5, the demo's table: a bottle, a carton, a can and an orange, and a grasp for the JACO2.
  Index plausible = 0;
  for (const SceneObject& o : p.scene().objects) plausible += o.plausible;
  CHECK(plausible == 4);
  REQUIRE(p.selected() != nullptr);
  REQUIRE(p.selected_object() != nullptr);
  CHECK(p.selected_object()->plausible);
  CHECK(p.selected()->collision_free);
  const PipelineTiming& t = p.timing();
  CHECK(t.scene.total >= t.scene.support_plane + t.scene.clusters + t.scene.features + t.scene.fit - 1e-6);
  CHECK(t.total >= t.scene.total + t.grasps - 1e-6);
  CHECK(t.grasps > 0.0);
}

#if !SURFGRASP_FIRMWARE  // the firmware profile has no nanoflann
TEST_CASE("pipeline: nanoflann's trees or the native ones, the same scene", "[pipeline]") {
  // The trees find the same neighbours in another order: the normals differ in their last bits,
  // the clusters, classes and grasps not at all, the poses by far less than the noise.
  const SimFrame f = sim_frame(5);
  PipelineParams native, nano;
  native.scene.grid_normals = nano.scene.grid_normals = false;  // the normals from the trees too
  nano.scene.tree = nano.grasps.tree = NeighborBackend::nanoflann;
  Pipeline<float> a(jaco2_arm(), native), b(jaco2_arm(), nano);
  REQUIRE(a.process(make_point_span(f.points), f.width, f.height) == Status::ok);
  REQUIRE(b.process(make_point_span(f.points), f.width, f.height) == Status::ok);
  REQUIRE(a.scene().objects.size() == b.scene().objects.size());
  for (std::size_t k = 0; k < a.scene().objects.size(); ++k) {
    const SceneObject &x = a.scene().objects[k], &y = b.scene().objects[k];
    CHECK(x.indices == y.indices);
    CHECK(x.cls == y.cls);
    CHECK(x.plausible == y.plausible);
    CHECK((x.pose.center - y.pose.center).norm() < 1e-3);
  }
  CHECK(a.plan().selected_object == b.plan().selected_object);
}
#endif

TEST_CASE("pipeline: the normals on the image grid or from a kd-tree, the same scene", "[pipeline]") {
  // The grid finds the kd-tree's neighbours and sums them in another order: the same clusters,
  // classes and grasps; poses within a micrometre.
  std::vector<SimFrame> frames{sim_frame(5), sim_frame(2)};
  io::Cloud mug;
  if (test::load_shared("table_scene_mug_stereo_textured.pcd", mug))
    frames.push_back({mug.xyz<float>(), Index(mug.width), Index(mug.height)});
  for (const SimFrame& f : frames) {
    PipelineParams tree_params;
    tree_params.scene.grid_normals = false;
    Pipeline<float> grid(jaco2_arm()), tree(jaco2_arm(), tree_params);
    REQUIRE(grid.process(make_point_span(f.points), f.width, f.height) == Status::ok);
    REQUIRE(tree.process(make_point_span(f.points), f.width, f.height) == Status::ok);
    CHECK(grid.scene().normals_on_grid);
    CHECK_FALSE(tree.scene().normals_on_grid);
    REQUIRE(grid.scene().objects.size() == tree.scene().objects.size());
    REQUIRE_FALSE(grid.scene().objects.empty());
    for (std::size_t k = 0; k < grid.scene().objects.size(); ++k) {
      const SceneObject &x = grid.scene().objects[k], &y = tree.scene().objects[k];
      CHECK(x.indices == y.indices);
      CHECK(x.classification.cls == y.classification.cls);
      CHECK(x.cls == y.cls);
      CHECK(x.plausible == y.plausible);
      CHECK((x.pose.center - y.pose.center).norm() < 1e-6);
    }
    CHECK(grid.plan().selected_object == tree.plan().selected_object);
    CHECK(grid.plan().selected_grasp == tree.plan().selected_grasp);
    // Unorganized, the same points take the kd-tree.
    Pipeline<float> flat(jaco2_arm());
    REQUIRE(flat.process(make_point_span(f.points), 0, 0) == Status::ok);
    CHECK_FALSE(flat.scene().normals_on_grid);
  }
}

TEST_CASE("pipeline: frame after frame, nothing carries over", "[pipeline]") {
  const SimFrame a = sim_frame(5), b = sim_frame(2);
  Pipeline<float> p(ur5_arm());
  REQUIRE(p.process(make_point_span(a.points), a.width, a.height) == Status::ok);
  const SceneResult first = p.scene();
  const GraspPlan first_plan = p.plan();
  REQUIRE(p.process(make_point_span(b.points), b.width, b.height) == Status::ok);
  CHECK(p.scene().objects.size() != first.objects.size());  // seed 2's table holds another number of objects
  REQUIRE(p.process(make_point_span(a.points), a.width, a.height) == Status::ok);
  check_same(p.scene(), p.plan(), first, first_plan);
  CHECK(p.frames() == 3);
}

TEST_CASE("pipeline: the pinhole fit carries to the next frame; another camera is fitted afresh", "[pipeline][data]") {
  // The simulated Kinect (fx 525), a simulated wider lens, PCL's stereo mug frame (fx 964) and
  // its milk frame (fx 525, another principal point), through one Pipeline: each frame as a fresh
  // Pipeline sees it. Each PCL frame comes twice: the second time the fit carries, its slack
  // measured on the clusters only (at most the whole frame's, so narrower windows: the same
  // neighbours).
  sim::PinholeCamera wide;
  wide.fx = wide.fy = 420.0;
  wide.cx = 322.0;
  std::vector<SimFrame> frames{sim_frame(5), sim_frame(5, wide)};
  for (const test::SharedFrame& f : test::load_real_frames()) {
    frames.push_back({f.points, f.width, f.height});
    frames.push_back(frames.back());
  }
  frames.push_back(sim_frame(2));
  Pipeline<float> carried(jaco2_arm());
  for (const SimFrame& f : frames) {
    Pipeline<float> fresh(jaco2_arm());
    REQUIRE(carried.process(make_point_span(f.points), f.width, f.height) == Status::ok);
    REQUIRE(fresh.process(make_point_span(f.points), f.width, f.height) == Status::ok);
    CHECK(carried.scene().normals_on_grid);
    CHECK(fresh.scene().normals_on_grid);
    check_same(carried.scene(), carried.plan(), fresh.scene(), fresh.plan());
  }
}

// A carried fit is re-measured on the clusters only, and only a fit that held is carried. One
// background point 3 px off its pixel: the frame alone is not a pinhole grid (the kd-tree's
// normals), frame after frame; after a clean frame of the same camera, the carried fit holds on
// the clusters (the grid's normals, the same classes).
TEST_CASE("pipeline: a carried fit is judged on the clusters; a fit that failed is not carried", "[pipeline]") {
  const SimFrame clean = sim_frame(5);
  SimFrame off = clean;
  Pipeline<float> probe(jaco2_arm());
  REQUIRE(probe.process(make_point_span(clean.points), clean.width, clean.height) == Status::ok);
  std::vector<bool> in_cluster(static_cast<std::size_t>(clean.width * clean.height), false);
  for (const SceneObject& o : probe.scene().objects)
    for (const Index i : o.indices) in_cluster[static_cast<std::size_t>(i)] = true;
  Index moved = -1;
  for (Index i = 0; i < off.points.cols() && moved < 0; ++i)
    if (!in_cluster[static_cast<std::size_t>(i)] && off.points.col(i).allFinite()) moved = i;
  REQUIRE(moved >= 0);
  off.points(0, moved) += 3.0f * off.points(2, moved) / 525.0f;  // the simulated Kinect's fx

  Pipeline<float> alone(jaco2_arm());
  for (int k = 0; k < 2; ++k) {
    INFO("frame " << k << " of the off-grid frame alone");
    REQUIRE(alone.process(make_point_span(off.points), off.width, off.height) == Status::ok);
    CHECK_FALSE(alone.scene().normals_on_grid);
  }
  Pipeline<float> carried(jaco2_arm());
  REQUIRE(carried.process(make_point_span(clean.points), clean.width, clean.height) == Status::ok);
  CHECK(carried.scene().normals_on_grid);
  REQUIRE(carried.process(make_point_span(off.points), off.width, off.height) == Status::ok);
  CHECK(carried.scene().normals_on_grid);
  REQUIRE(carried.scene().objects.size() == alone.scene().objects.size());
  for (std::size_t k = 0; k < carried.scene().objects.size(); ++k) {
    CHECK(carried.scene().objects[k].indices == alone.scene().objects[k].indices);
    CHECK(carried.scene().objects[k].cls == alone.scene().objects[k].cls);
  }
}

#if SURFGRASP_WITH_DOUBLE  // the firmware profile is float only
TEST_CASE("pipeline: float and double agree", "[pipeline]") {
  const SimFrame f = sim_frame(3);
  const Matrix3Xd pd = f.points.cast<double>();
  Pipeline<float> pf(jaco2_arm());
  Pipeline<double> pdbl(jaco2_arm());
  REQUIRE(pf.process(make_point_span(f.points), f.width, f.height) == Status::ok);
  REQUIRE(pdbl.process(make_point_span(pd), f.width, f.height) == Status::ok);
  REQUIRE(pf.scene().objects.size() == pdbl.scene().objects.size());
  for (std::size_t k = 0; k < pf.scene().objects.size(); ++k) {
    const SceneObject &x = pf.scene().objects[k], &y = pdbl.scene().objects[k];
    CHECK(x.indices == y.indices);
    CHECK(x.cls == y.cls);
    if (x.fit_status == Status::ok && y.fit_status == Status::ok) CHECK((x.pose.center - y.pose.center).norm() < 2e-3);
  }
}
#endif

TEST_CASE("pipeline: scene only", "[pipeline]") {
  const SimFrame f = sim_frame(5);
  PipelineParams params;
  params.plan_grasps = false;
  Pipeline<float> p(jaco2_arm(), params);
  REQUIRE(p.process(make_point_span(f.points), f.width, f.height) == Status::ok);
  CHECK_FALSE(p.scene().objects.empty());
  CHECK(p.plan().ranked.size() == p.scene().objects.size());
  CHECK(p.selected() == nullptr);
  CHECK(p.timing().grasps == 0.0);
}

TEST_CASE("pipeline: bad frames are statuses", "[pipeline]") {
  Pipeline<float> p(jaco2_arm());
  const SimFrame f = sim_frame(5);
  SECTION("a size that disagrees with width x height: the Pipeline and analyze_table_top alike") {
    SceneWorkspace<float> ws;
    SceneResult direct;
    const std::pair<Index, Index> shapes[] = {{f.width, f.height - 1}, {-f.width, -f.height}, {f.width, 0},
                                              {0, f.height}, {f.width * f.height + 1, 1}};
    for (const auto& [w, h] : shapes) {
      INFO(w << " x " << h);
      // A good frame first: nothing of it may stay.
      REQUIRE(p.process(make_point_span(f.points), f.width, f.height) == Status::ok);
      analyze_table_top(make_point_span(f.points), f.width, f.height, p.params().scene, ws, direct);
      REQUIRE_FALSE(direct.objects.empty());
      CHECK(p.process(make_point_span(f.points), w, h) == Status::invalid_argument);
      CHECK(p.scene().status == Status::invalid_argument);
      CHECK(p.scene().objects.empty());
      CHECK(p.scene().support.inliers.empty());
      CHECK(p.plan().ranked.empty());
      CHECK(p.selected() == nullptr);
      analyze_table_top(make_point_span(f.points), w, h, p.params().scene, ws, direct);
      CHECK(direct.status == Status::invalid_argument);
      CHECK(direct.objects.empty());
      CHECK(direct.support.inliers.empty());
      CHECK(analyze_table_top(make_point_span(f.points), w, h).status == Status::invalid_argument);
    }
  }
  SECTION("a frame of no returns") {
    const Matrix3Xf nan = Matrix3Xf::Constant(3, f.width * f.height, std::numeric_limits<float>::quiet_NaN());
    const Status s = p.process(make_point_span(nan), f.width, f.height);
    CHECK(s != Status::ok);
    CHECK(p.scene().status == s);
    CHECK(p.scene().objects.empty());
    CHECK(p.selected() == nullptr);
    // and the next good frame is whole again
    REQUIRE(p.process(make_point_span(f.points), f.width, f.height) == Status::ok);
    CHECK(p.selected() != nullptr);
  }
  SECTION("an empty cloud") {
    const Matrix3Xf none(3, 0);
    CHECK(p.process(make_point_span(none), 0, 0) != Status::ok);
    CHECK(p.selected() == nullptr);
  }
}

TEST_CASE("pipeline: PCL's mug scene, unorganized or organized alike", "[pipeline][data]") {
  io::Cloud cloud;
  if (!test::load_shared("table_scene_mug_stereo_textured.pcd", cloud)) return;
  const Matrix3Xf pts = cloud.xyz<float>();
  Pipeline<float> organized(jaco2_arm());
  REQUIRE(organized.process(make_point_span(pts), cloud.width, cloud.height) == Status::ok);
  REQUIRE_FALSE(organized.scene().objects.empty());
  const SceneObject& mug = organized.scene().objects.front();
  CHECK(mug.cls == PrimitiveClass::cylinder);
  CHECK(mug.cylinder.radius == Approx(0.0396).margin(0.004));
  Pipeline<float> unorganized(jaco2_arm());
  REQUIRE(unorganized.process(make_point_span(pts), 0, 0) == Status::ok);
  REQUIRE_FALSE(unorganized.scene().objects.empty());
  // The kd-tree clusters and the image-grid clusters find the same mug.
  CHECK(unorganized.scene().objects.front().indices.size() == Approx(double(mug.indices.size())).epsilon(0.02));
  CHECK(unorganized.scene().objects.front().cls == PrimitiveClass::cylinder);
}

TEST_CASE("pipeline: no allocation in steady state", "[pipeline][alloc]") {
  SURFGRASP_CHECK_ALLOCATION_COUNTER();
  // The counter sees Eigen's mallocs as well as operator new (the check could not pass blind).
  {
    test::AllocGuard guard;
    Eigen::MatrixXf m(64, 64);
    std::vector<int> v(64);
    // The pointers escape, so that the compiler cannot elide the allocations (GCC does on aarch64).
    asm volatile("" : : "r"(m.data()), "r"(v.data()) : "memory");
    CHECK(guard.count() == 2);
  }
  struct Frame {
    std::string name;
    Matrix3Xf points;
    Index width, height;
  };
  std::vector<Frame> frames;
  for (const std::uint64_t seed : {1u, 2u, 5u}) {
    const SimFrame f = sim_frame(seed);
    frames.push_back({"simulated seed " + std::to_string(seed), f.points, f.width, f.height});
  }
  for (const test::SharedFrame& f : test::load_real_frames()) {
    frames.push_back({f.name, f.points, f.width, f.height});
    if (frames.size() == 4) frames.push_back({f.name + ", unorganized", f.points, 0, 0});
  }
  // One pass over the frames sizes every workspace (the largest cluster, the most objects of any
  // of them); from then on, in any order, a frame allocates nothing. (The mug scene goes in
  // unorganized too: the kd-tree's clusters.)
  Pipeline<float> p(jaco2_arm());
  std::size_t first = 0;
  for (const Frame& f : frames) {
    test::AllocGuard guard;
    REQUIRE(p.process(make_point_span(f.points), f.width, f.height) == Status::ok);
    first += guard.count();
  }
  CHECK(first > 100);  // the first pass does allocate: what the workspaces hold
  for (std::size_t k = frames.size(); k-- > 0;) {  // the other way round
    const Frame& f = frames[k];
    INFO(f.name << ", second pass");
    CHECK(frame_allocations(p, f.points, f.width, f.height) == 0);
    CHECK_FALSE(p.scene().objects.empty());
  }
  // A fresh Pipeline fed one frame over and over (a fixed camera): its second frame, the first on
  // a carried pinhole fit, allocates nothing already.
  for (const std::size_t k : {std::size_t(0), frames.size() - 1}) {
    const Frame& f = frames[k];
    INFO(f.name << ", a fresh Pipeline's second frame");
    Pipeline<float> q(jaco2_arm());
    REQUIRE(q.process(make_point_span(f.points), f.width, f.height) == Status::ok);
    CHECK(frame_allocations(q, f.points, f.width, f.height) == 0);
  }
}

TEST_CASE("pipeline: the grid's normals at a stride of 2 keep PCL's mug and milk frames' classes", "[pipeline][data]") {
  for (const test::SharedFrame& f : test::load_real_frames()) {
    CAPTURE(f.name);
    const Matrix3Xf& pts = f.points;
    const Index w = f.width, h = f.height;
    SceneParams strided;
    strided.grid_normal_stride = 2;
    const SceneResult exact = analyze_table_top(make_point_span(pts), w, h);
    const SceneResult fast = analyze_table_top(make_point_span(pts), w, h, strided);
    REQUIRE(exact.status == Status::ok);
    REQUIRE(fast.status == Status::ok);
    CHECK(fast.normals_on_grid);
    REQUIRE(exact.objects.size() == fast.objects.size());
    REQUIRE_FALSE(exact.objects.empty());
    for (std::size_t k = 0; k < exact.objects.size(); ++k) {
      const SceneObject &x = exact.objects[k], &y = fast.objects[k];
      CAPTURE(k, x.indices.size());
      CHECK(x.indices == y.indices);  // the clusters do not use the normals
      CHECK(x.cls == y.cls);
      CHECK(x.plausible == y.plausible);
      // Measured: the mug scene's objects move by 0.02 mm at most; on the milk scene the carton by
      // 3.4 mm (its face selection uses the normals), the bottles by 1 mm at most, and two far
      // clutter clusters of under 1000 points at the radius limit change their cylinders.
      if (x.indices.size() >= 1000) CHECK((x.pose.center - y.pose.center).norm() < 0.004);
    }
  }
}

TEST_CASE("pipeline: the grid's normals at a stride of 2, the same classes; no allocation", "[pipeline][alloc]") {
  SURFGRASP_CHECK_ALLOCATION_COUNTER();
  // The approximation keeps, on these frames, every class; the poses move by at most a few
  // millimetres. Its frames allocate nothing in steady state either, in any order.
  std::vector<SimFrame> frames{sim_frame(1), sim_frame(2), sim_frame(3)};
  PipelineParams strided;
  strided.scene.grid_normal_stride = 2;
  Pipeline<float> exact(jaco2_arm()), fast(jaco2_arm(), strided);
  for (const SimFrame& f : frames) {
    REQUIRE(exact.process(make_point_span(f.points), f.width, f.height) == Status::ok);
    REQUIRE(fast.process(make_point_span(f.points), f.width, f.height) == Status::ok);
    CHECK(fast.scene().normals_on_grid);
    REQUIRE(exact.scene().objects.size() == fast.scene().objects.size());
    REQUIRE_FALSE(exact.scene().objects.empty());
    for (std::size_t k = 0; k < exact.scene().objects.size(); ++k) {
      const SceneObject &x = exact.scene().objects[k], &y = fast.scene().objects[k];
      CHECK(x.cls == y.cls);
      CHECK((x.pose.center - y.pose.center).norm() < 0.003);
    }
  }
  for (std::size_t k = frames.size(); k-- > 0;) {  // the other way round
    const SimFrame& f = frames[k];
    CHECK(frame_allocations(fast, f.points, f.width, f.height) == 0);
  }
  // Stride 0 is refused.
  PipelineParams bad;
  bad.scene.grid_normal_stride = 0;
  Pipeline<float> refused(jaco2_arm(), bad);
  CHECK(refused.process(make_point_span(frames[0].points), frames[0].width, frames[0].height) == Status::invalid_argument);
}
