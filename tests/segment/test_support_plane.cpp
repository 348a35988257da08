// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The support plane: a simulated table above a larger floor and beside a wall, and PCL's mug scene.

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "support/catch.hpp"
#include "support/shared_data.hpp"
#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/segment/support_plane.hpp"
#include "surfgrasp/sim/kinect.hpp"

using namespace surfgrasp;

namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180.0 / constants::pi<double>;
}

constexpr double kTableHeight = 0.75;

// A table (top at kTableHeight) with a box and a sphere on it, above a larger floor, beside a
// wall; shape ids 3 and 4 are the objects. T is the camera's pose.
sim::DepthFrame table_floor_wall(Eigen::Isometry3d& T) {
  const double table_h = kTableHeight;
  std::vector<sim::Shape> shapes = {
      sim::Shape::plane(6.0, 6.0),                                                                   // floor, z = 0
      sim::Shape::box(1.2, 0.8, 0.04, Eigen::Isometry3d(Eigen::Translation3d(0, 0, table_h - 0.02))),  // table top
      sim::Shape::plane(6.0, 3.0, Eigen::Translation3d(0, 1.6, 1.5) * Eigen::AngleAxisd(1.5708, Eigen::Vector3d::UnitX())),  // wall
      sim::Shape::box(0.08, 0.08, 0.2, Eigen::Isometry3d(Eigen::Translation3d(0.1, 0.05, table_h + 0.1))),
      sim::Shape::sphere(0.05, Eigen::Isometry3d(Eigen::Translation3d(-0.2, -0.1, table_h + 0.05))),
  };
  T = sim::look_at(Eigen::Vector3d(0.0, -1.4, 1.6), Eigen::Vector3d(0.0, 0.1, table_h));
  return sim::render_depth(shapes, sim::PinholeCamera{}, T, sim::KinectNoise{}, 5);
}

}  // namespace

TEMPLATE_TEST_CASE("support plane: a table above a larger floor, beside a wall", "[segment][plane]", SURFGRASP_SCALARS) {
  using S = TestType;
  const double table_h = kTableHeight;
  Eigen::Isometry3d T;
  const sim::DepthFrame f = table_floor_wall(T);
  const Matrix3X<S> pts = f.points.cast<S>();
  SupportPlaneParams p;
  p.up = T.linear().transpose() * Eigen::Vector3d::UnitZ() + Eigen::Vector3d(0.1, 0.05, 0.0);  // a rough hint
  const SupportPlane sp = find_support_plane(make_point_span(pts), p);
  REQUIRE(sp.status == Status::ok);
  CHECK(sp.planes_found >= 2);  // floor and table at least
  const Eigen::Vector3d up_true = T.linear().transpose() * Eigen::Vector3d::UnitZ();
  CHECK(angle_deg(sp.plane.normal, up_true) < 0.5);
  CHECK(sp.plane.normal.dot(up_true) > 0.0);
  // Height of the camera above the plane = distance from the origin = d.
  CHECK(sp.plane.d == Approx(1.6 - table_h).margin(0.005));
  CHECK(sp.rms < 0.005);
  // The points above are the two objects' (and only theirs).
  Index objects = 0, wrong = 0;
  for (std::size_t i = 0; i < f.shape_id.size(); ++i) objects += f.shape_id[i] >= 3;
  for (const Index i : sp.above) wrong += f.shape_id[static_cast<std::size_t>(i)] < 3;
  CHECK(double(sp.above.size()) >= 0.9 * double(objects));
  CHECK(wrong <= 0.01 * double(sp.above.size()) + 5);
}

TEST_CASE("support plane: a stray inlier 2 km away changes neither the extent nor the objects", "[segment][plane]") {
  // The extent's cells sit on a dense grid over their bounding box; a far-off inlier makes that
  // box millions of cells, and the cells go to a sorted list instead. The patch is the same.
  Eigen::Isometry3d T;
  const sim::DepthFrame f = table_floor_wall(T);
  Matrix3Xf pts = f.points.cast<float>();
  SupportPlaneParams p;
  p.up = T.linear().transpose() * Eigen::Vector3d::UnitZ();
  const SupportPlane near = find_support_plane(make_point_span(pts), p);
  REQUIRE(near.status == Status::ok);
  REQUIRE(near.inliers.size() > 1000);
  // A point of the patch moved 2 km along the table (on the plane, to float precision).
  const Index moved = near.inliers[near.inliers.size() / 2];
  const Eigen::Vector3d along = near.plane.normal.unitOrthogonal();
  pts.col(moved) = (pts.col(moved).cast<double>() + 2000.0 * along).cast<float>();
  const SupportPlane far = find_support_plane(make_point_span(pts), p);
  REQUIRE(far.status == Status::ok);
  CHECK(angle_deg(far.plane.normal, near.plane.normal) < 1e-3);
  CHECK(far.plane.d == Approx(near.plane.d).margin(1e-4));
  CHECK(std::find(far.inliers.begin(), far.inliers.end(), moved) == far.inliers.end());  // its own patch
  CHECK(double(far.inliers.size()) == Approx(double(near.inliers.size() - 1)).epsilon(1e-3));
  CHECK(double(far.above.size()) == Approx(double(near.above.size())).epsilon(1e-3));
  const std::set<Index> above_near(near.above.begin(), near.above.end());
  Index common = 0;
  for (const Index i : far.above) common += above_near.count(i) > 0;
  CHECK(double(common) >= 0.999 * double(near.above.size()));
}

TEST_CASE("support plane: the points above are those of the hull's edge test, near its edges too", "[segment][plane]") {
  // Points 2-30 cm above the table scattered over and past its edges: the inscribed rectangle that
  // accepts most of them without the edges must accept no point the edges refuse, nor miss one.
  Eigen::Isometry3d T;
  const sim::DepthFrame f = table_floor_wall(T);
  SupportPlaneParams p;
  p.up = T.linear().transpose() * Eigen::Vector3d::UnitZ();
  const Matrix3Xf table = f.points.cast<float>();
  SupportPlaneWorkspace ws;
  SupportPlane sp;
  find_support_plane(make_point_span(table), p, ws, sp);
  REQUIRE(sp.status == Status::ok);
  const Eigen::Vector3d n = sp.plane.normal, e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  // Scatter over the hull's bounding box grown by 10 cm, and exactly on its vertices and edges.
  REQUIRE(ws.hull.size() >= 3);
  Eigen::Vector2d lo = ws.hull[0], hi = ws.hull[0];
  for (const Eigen::Vector2d& v : ws.hull) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  sim::Rng rng(9);
  const Index extra = 20000;
  Matrix3Xf pts(3, table.cols() + extra);
  pts.leftCols(table.cols()) = table;
  for (Index k = 0; k < extra; ++k) {
    Eigen::Vector2d uv(rng.uniform(lo.x() - 0.1, hi.x() + 0.1), rng.uniform(lo.y() - 0.1, hi.y() + 0.1));
    if (k % 4 == 0) {  // on an edge, to rounding
      const std::size_t j = static_cast<std::size_t>(k / 4) % ws.hull.size();
      const Eigen::Vector2d a = ws.hull[j], b = ws.hull[(j + 1) % ws.hull.size()];
      uv = a + rng.uniform(0.0, 1.0) * (b - a);
    }
    const Eigen::Vector3d q = uv.x() * e1 + uv.y() * e2 + (rng.uniform(0.02, 0.3) - sp.plane.d) * n;
    pts.col(table.cols() + k) = q.cast<float>();
  }
  SupportPlane with;
  find_support_plane(make_point_span(pts), p, ws, with);
  REQUIRE(with.status == Status::ok);
  // "above" again by the plain edge test, over the plane and hull this search used.
  const std::vector<Eigen::Vector2d> hull = ws.hull;
  REQUIRE(hull.size() >= 3);
  const Eigen::Vector3d wn = with.plane.normal, w1 = wn.unitOrthogonal(), w2 = wn.cross(w1);
  std::vector<Index> expect;
  for (Index i = 0; i < pts.cols(); ++i) {
    const Eigen::Vector3d q = pts.col(i).cast<double>();
    const double h = wn.dot(q) + with.plane.d;
    if (!(h > p.min_height && h < p.max_height)) continue;
    const double qx = q.dot(w1), qy = q.dot(w2);
    bool right = false;
    for (std::size_t i1 = 0, j = hull.size() - 1; i1 < hull.size(); j = i1++) {
      const Eigen::Vector2d e = hull[i1] - hull[j];
      right |= e.x() * (qy - hull[j].y()) - e.y() * (qx - hull[j].x()) < 0.0;
    }
    if (!right) expect.push_back(i);
  }
  CHECK(with.above == expect);
  CHECK(with.above.size() > sp.above.size() + 5000);  // many of the scattered points are inside
}

TEST_CASE("support plane: PCL's mug scene, the table within 2 deg and 1 cm of the tutorial", "[segment][plane][data]") {
  io::Cloud cloud;
  if (!test::load_shared("table_scene_mug_stereo_textured.pcd", cloud)) return;
  const Matrix3Xf pts = cloud.xyz<float>();  // no depth crop: the floor is in view
  const SupportPlane sp = find_support_plane(make_point_span(pts));
  REQUIRE(sp.status == Status::ok);
  // PCL's tutorial figures (../shared/data/README.md), normal flipped towards the sensor's up.
  const Eigen::Vector3d n_pcl(-0.0161854, 0.837724, 0.545855);
  const double d_pcl = -0.528787;
  CHECK(angle_deg(sp.plane.normal, n_pcl) < 2.0);
  const double d_same_side = sp.plane.normal.dot(n_pcl) < 0 ? -sp.plane.d : sp.plane.d;
  CHECK(std::abs(d_same_side - d_pcl) < 0.01);
  CHECK(sp.inliers.size() > 80000);
  CHECK(sp.above.size() > 5000);  // the mug
  WARN("mug scene: normal " << sp.plane.normal.transpose() << " d " << sp.plane.d << ", " << sp.inliers.size()
                            << " inliers, " << sp.above.size() << " points above, " << sp.planes_found << " horizontal planes");
}

TEST_CASE("support plane: milk_cartoon_all_small_clorox.pcd, objects standing on the table", "[segment][plane][data]") {
  io::Cloud cloud;
  if (!test::load_shared("milk_cartoon_all_small_clorox.pcd", cloud)) return;
  const Matrix3Xf pts = cloud.xyz<float>();
  const SupportPlane sp = find_support_plane(make_point_span(pts));
  REQUIRE(sp.status == Status::ok);
  CHECK(sp.rms < 0.005);
  CHECK(sp.inliers.size() > 150000);
  // The carton, the two bottles (~12k points each) and their caps stand on it.
  CHECK(sp.above.size() > 35000);
  for (const Index i : sp.above) {
    const double h = sp.plane.normal.dot(pts.col(i).cast<double>()) + sp.plane.d;
    REQUIRE(h > 0.01);
    REQUIRE(h < 0.5);
  }
}

TEST_CASE("support plane: bad input", "[segment][plane]") {
  Matrix3Xf few = Matrix3Xf::Random(3, 100);
  CHECK(find_support_plane(make_point_span(few)).status == Status::too_few_points);
  // A wall facing the sensor only: no horizontal plane.
  sim::Rng rng(1);
  const auto wall = sim::sample_surface(sim::Shape::plane(2, 2, Eigen::Translation3d(0, 0, 2) * Eigen::AngleAxisd(0.0, Eigen::Vector3d::UnitX())), 5000, 0.001, rng);
  const Matrix3Xf wall_points = wall.points.cast<float>();
  CHECK(find_support_plane(make_point_span(wall_points)).status == Status::degenerate);
  SupportPlaneParams p;
  p.up = Eigen::Vector3d::Zero();
  CHECK(find_support_plane(make_point_span(wall_points), p).status == Status::invalid_argument);
  p = {};
  p.max_height = 0.0;
  CHECK(find_support_plane(make_point_span(wall_points), p).status == Status::invalid_argument);
}

TEST_CASE("support plane: the same plane from float, padded float and double frames", "[segment][plane]") {
  // The rounds on the subset and the pass over every point in 4096-point slices, with the NaN
  // padding of counts that need not be multiples of four. A float frame runs the wide kernels where
  // the CPU has them; the same points in double run their specifications (src/simd/): the same
  // expressions on the same values, so the same answer.
  Eigen::Isometry3d T;
  const sim::DepthFrame frame = table_floor_wall(T);
  Matrix3Xf pts = frame.points.cast<float>();
  pts.conservativeResize(3, pts.cols() - 3);
  SupportPlaneParams prm;
  prm.up = T.linear().transpose() * Eigen::Vector3d::UnitZ();
  prm.ransac_subset = 12345;
  struct Run {
    SupportPlane out;
    SupportPlaneWorkspace ws;
  };
  Run ref;
  find_support_plane(make_point_span(pts), prm, ref.ws, ref.out);
  REQUIRE(ref.out.status == Status::ok);
  CHECK(ref.out.plane.d == Approx(1.6 - kTableHeight).margin(0.005));  // the table, not the floor
  CHECK(ref.out.inliers.size() > 1000);
  CHECK(ref.out.above.size() > 500);  // the two objects
  const auto same = [&ref](const Run& other) {
    REQUIRE(other.out.status == Status::ok);
    CHECK(other.out.plane.d == ref.out.plane.d);
    for (int j = 0; j < 3; ++j) CHECK(other.out.plane.normal(j) == ref.out.plane.normal(j));
    CHECK(other.out.rms == ref.out.rms);
    CHECK(other.out.inliers == ref.out.inliers);
    CHECK(other.out.above == ref.out.above);
    CHECK(other.ws.keys == ref.ws.keys);
    CHECK(other.ws.row_of == ref.ws.row_of);
    CHECK(other.ws.uv == ref.ws.uv);
    REQUIRE(other.ws.hull.size() == ref.ws.hull.size());
    CHECK(std::equal(other.ws.hull.begin(), other.ws.hull.end(), ref.ws.hull.begin()));
  };
  {
    INFO("four floats a point (PCL's layout: x, y, z and a pad)");
    Eigen::Matrix4Xf padded = Eigen::Matrix4Xf::Zero(4, pts.cols());
    padded.topRows<3>() = pts;
    const PointSpan<float> strided(padded.data(), 3, pts.cols(), Eigen::OuterStride<>(4));
    Run other;
    find_support_plane(strided, prm, other.ws, other.out);
    same(other);
  }
#if SURFGRASP_WITH_DOUBLE
  {
    INFO("the same points in double");
    const Matrix3Xd pd = pts.cast<double>();
    Run other;
    find_support_plane(make_point_span(pd), prm, other.ws, other.out);
    same(other);
  }
#endif
  {
    INFO("the same workspace again: nothing carried over");
    find_support_plane(make_point_span(pts), prm, ref.ws, ref.out);
    Run other;
    find_support_plane(make_point_span(pts), prm, other.ws, other.out);
    same(other);
  }
}
