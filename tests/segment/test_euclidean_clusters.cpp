// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "support/catch.hpp"

#include <algorithm>
#include <set>

#include "support/surfaces.hpp"
#include "surfgrasp/segment/euclidean_clusters.hpp"
#include "surfgrasp/sim/kinect.hpp"

using namespace surfgrasp;
using test::pose;

TEMPLATE_TEST_CASE("Euclidean clusters separate objects farther apart than the tolerance",
                   "[clusters]", SURFGRASP_SCALARS) {
  using S = TestType;
  // Three spheres of different sizes, 5 cm apart at the closest, and some NaN points.
  const auto a = test::sample<S>(sim::Shape::sphere(0.04, pose(0, {0, 0, 1}, {0, 0, 1})), 3000, 0, 1);
  const auto b = test::sample<S>(sim::Shape::sphere(0.03, pose(0, {0, 0, 1}, {0.12, 0, 1})), 1500, 0, 2);
  const auto c = test::sample<S>(sim::Shape::sphere(0.02, pose(0, {0, 0, 1}, {0, 0.11, 1})), 600, 0, 3);
  Matrix3X<S> pts(3, 5100 + 10);
  pts << a.points, b.points, c.points, Matrix3X<S>::Constant(3, 10, std::numeric_limits<S>::quiet_NaN());
  NeighborIndex<S> tree;
  REQUIRE(tree.build(make_point_span(pts)) == Status::ok);
  ClusterParams p;
  p.tolerance = S(0.01);
  const Clusters cl = euclidean_clusters(make_point_span(pts), tree, p);
  REQUIRE(cl.status == Status::ok);
  REQUIRE(cl.clusters.size() == 3);
  CHECK(cl.clusters[0].indices.size() == 3000);
  CHECK(cl.clusters[1].indices.size() == 1500);
  CHECK(cl.clusters[2].indices.size() == 600);
  CHECK(cl.clusters[1].indices.front() == 3000);
  CHECK(std::is_sorted(cl.clusters[2].indices.begin(), cl.clusters[2].indices.end()));
  // Size limits drop the smallest and the largest.
  p.min_size = 700;
  p.max_size = 2000;
  const Clusters mid = euclidean_clusters(make_point_span(pts), tree, p);
  REQUIRE(mid.clusters.size() == 1);
  CHECK(mid.clusters[0].indices.size() == 1500);
  // A tolerance larger than the gaps joins everything finite.
  p = ClusterParams{};
  p.tolerance = S(0.2);
  CHECK(euclidean_clusters(make_point_span(pts), tree, p).clusters.at(0).indices.size() == 5100);
}

TEMPLATE_TEST_CASE("Euclidean clusters: bad parameters and empty input", "[clusters]", SURFGRASP_SCALARS) {
  using S = TestType;
  Matrix3X<S> pts = Matrix3X<S>::Random(3, 50);
  NeighborIndex<S> tree;
  REQUIRE(tree.build(make_point_span(pts)) == Status::ok);
  ClusterParams p;
  p.tolerance = 0;
  CHECK(euclidean_clusters(make_point_span(pts), tree, p).status == Status::invalid_argument);
  p.tolerance = S(0.1);
  p.min_size = 10;
  p.max_size = 5;
  CHECK(euclidean_clusters(make_point_span(pts), tree, p).status == Status::invalid_argument);
  Matrix3X<S> other = Matrix3X<S>::Random(3, 51);
  CHECK(euclidean_clusters(make_point_span(other), tree, ClusterParams{}).status ==
        Status::invalid_argument);  // a tree over another cloud
  Matrix3X<S> none(3, 0);
  NeighborIndex<S> empty;
  CHECK(empty.build(make_point_span(none)) == Status::empty_input);
  CHECK(euclidean_clusters(make_point_span(none), empty, ClusterParams{}).status ==
        Status::empty_input);
}

TEMPLATE_TEST_CASE("grid clusters of an organized frame equal the kd-tree's", "[clusters][grid]", SURFGRASP_SCALARS) {
  using S = TestType;
  // Four objects on a table, 4-10 cm apart, seen by the simulated Kinect (640 x 480, holes and all).
  const auto at = [](double x, double y, double z) { return Eigen::Isometry3d(Eigen::Translation3d(x, y, z)); };
  const std::vector<sim::Shape> shapes = {
      sim::Shape::box(1.2, 0.8, 0.04, at(0, 0, -0.02)),
      sim::Shape::box(0.12, 0.07, 0.2, at(-0.18, 0.05, 0.1)),
      sim::Shape::cylinder(0.035, 0.12, true, at(-0.03, 0.02, 0.06)),
      sim::Shape::sphere(0.04, at(0.1, -0.05, 0.04)),
      sim::Shape::cylinder(0.03, 0.2, true, at(0.1, 0.12, 0.1)),
  };
  const Eigen::Isometry3d T = sim::look_at(Eigen::Vector3d(0.0, -0.9, 0.75), Eigen::Vector3d(0, 0.03, 0.05));
  const sim::DepthFrame f = sim::render_depth(shapes, sim::PinholeCamera{}, T, sim::KinectNoise{}, 3);
  const Matrix3X<S> pts = f.points.cast<S>();
  // The object points: those of shapes 1..4 (exactly what a support-plane stage should keep).
  std::vector<Index> subset;
  for (std::size_t i = 0; i < f.shape_id.size(); ++i)
    if (f.shape_id[i] >= 1 && std::isfinite(pts(0, static_cast<Index>(i)))) subset.push_back(static_cast<Index>(i));
  ClusterParams p;
  p.tolerance = S(0.02);
  p.min_size = 100;
  const Clusters grid = grid_clusters(make_point_span(pts), f.width, f.height, Span<const Index>(subset), p);
  REQUIRE(grid.status == Status::ok);
  Matrix3X<S> sub(3, static_cast<Index>(subset.size()));
  for (std::size_t k = 0; k < subset.size(); ++k) sub.col(static_cast<Index>(k)) = pts.col(subset[k]);
  NeighborIndex<S> tree;
  REQUIRE(tree.build(make_point_span(sub)) == Status::ok);
  const Clusters kd = euclidean_clusters(make_point_span(sub), tree, p);
  REQUIRE(kd.clusters.size() == 4);
  REQUIRE(grid.clusters.size() == kd.clusters.size());
  for (std::size_t c = 0; c < kd.clusters.size(); ++c) {
    std::vector<Index> mapped;
    for (const Index k : kd.clusters[c].indices) mapped.push_back(subset[static_cast<std::size_t>(k)]);
    std::sort(mapped.begin(), mapped.end());
    CAPTURE(c, mapped.size(), grid.clusters[c].indices.size());
    std::vector<Index> only;
    std::set_symmetric_difference(mapped.begin(), mapped.end(), grid.clusters[c].indices.begin(),
                                  grid.clusters[c].indices.end(), std::back_inserter(only));
    // A stray pixel more than `window` pixels from its object but within the tolerance of it in
    // space joins it in the kd-tree's clusters only (the documented difference): a handful at most.
    CHECK(double(only.size()) <= 0.002 * double(mapped.size()));
    // One object per cluster.
    std::set<int> ids;
    for (const Index i : grid.clusters[c].indices) ids.insert(f.shape_id[static_cast<std::size_t>(i)]);
    CHECK(ids.size() == 1);
  }
  // Bad input.
  CHECK(grid_clusters(make_point_span(pts), f.width + 1, f.height, Span<const Index>(subset), p).status ==
        Status::invalid_argument);
  CHECK(grid_clusters(make_point_span(pts), f.width, f.height, Span<const Index>(subset), p, 0).status ==
        Status::invalid_argument);
  Matrix3X<S> nan = Matrix3X<S>::Constant(3, 12, std::numeric_limits<S>::quiet_NaN());
  CHECK(grid_clusters(make_point_span(nan), 4, 3, Span<const Index>(), p).status == Status::empty_input);
}

namespace {
// The clusters by definition: union-find over every pair closer than t (d^2 < t^2 in S), kept
// within the size limits, largest first (ties: smallest first index), indices ascending.
template <class S>
std::vector<std::vector<Index>> brute_clusters(const Matrix3X<S>& pts, const ClusterParams& p) {
  const Index n = pts.cols();
  std::vector<Index> up(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) up[i] = i;
  const auto root = [&](Index i) {
    while (up[i] != i) i = up[i];
    return i;
  };
  const S t2 = p.tolerance * p.tolerance;
  for (Index i = 0; i < n; ++i)
    for (Index j = i + 1; j < n; ++j) {
      if (!is_finite_point(pts.col(i)) || !is_finite_point(pts.col(j))) continue;
      const S dx = pts(0, i) - pts(0, j), dy = pts(1, i) - pts(1, j), dz = pts(2, i) - pts(2, j);
      if (dx * dx + dy * dy + dz * dz < t2) {
        const Index a = root(i), b = root(j);
        up[std::max(a, b)] = std::min(a, b);
      }
    }
  std::vector<std::vector<Index>> by_root(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i)
    if (is_finite_point(pts.col(i))) by_root[root(i)].push_back(i);
  std::vector<std::vector<Index>> out;
  for (auto& c : by_root) {
    const auto size = static_cast<Index>(c.size());
    if (size > 0 && size >= p.min_size && size <= p.max_size) out.push_back(c);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return out;
}

template <class S>
void check_against_brute(const Matrix3X<S>& pts, const ClusterParams& p, bool expect_grid) {
  NeighborIndex<S> tree;
  REQUIRE(tree.build(make_point_span(pts)) == Status::ok);
  ClusterWorkspace<S> ws;
  Clusters got;
  euclidean_clusters(make_point_span(pts), tree, p, ws, got);
  REQUIRE(got.status == Status::ok);
  // The grid was used: narrow cells, every point inside the grid's box; or (a far outlier beyond
  // its faces) the breadth-first search was.
  CHECK((detail::cluster_cells_narrow(ws.grid.cell_edge(), static_cast<S>(p.tolerance)) && !ws.grid.open()) == expect_grid);
  const auto want = brute_clusters(pts, p);
  REQUIRE(got.clusters.size() == want.size());
  std::size_t same = 0;
  for (std::size_t k = 0; k < want.size(); ++k) same += got.clusters[k].indices == want[k] ? 1 : 0;
  CHECK(same == want.size());
}
}  // namespace

TEMPLATE_TEST_CASE("Euclidean clusters are the components of 'closer than the tolerance', on the grid and off it",
                   "[clusters]", SURFGRASP_SCALARS) {
  using S = TestType;
  // Points in a 10 cm cube near the percolation density: clusters of every size, many ties.
  sim::Rng rng(7);
  Matrix3X<S> pts(3, 1500);
  for (Index i = 0; i < pts.cols(); ++i)
    for (int a = 0; a < 3; ++a) pts(a, i) = static_cast<S>(0.5 + 0.1 * rng.uniform());
  for (Index i = 0; i < 40; ++i) pts.col(1000 + i) = pts.col(i);  // duplicates
  pts.col(77).setConstant(std::numeric_limits<S>::quiet_NaN());
  ClusterParams p;
  p.tolerance = S(0.0075);
  const bool far = GENERATE(false, true);
  if (far) pts.col(1499) << S(1e5), S(-1e5), S(1e5);  // beyond the faces of the bulk's grid
  check_against_brute(pts, p, !far);
  p.min_size = 3;
  p.max_size = 60;
  check_against_brute(pts, p, !far);
}

TEMPLATE_TEST_CASE("Euclidean clusters: a step of exactly the tolerance does not join", "[clusters]", SURFGRASP_SCALARS) {
  using S = TestType;
  // A 6 x 6 x 6 lattice of step 0.25 (exact in binary): d^2 = 0.0625 exactly between neighbours.
  Matrix3X<S> pts(3, 216);
  // (Shifted by 1 off the origin, which is no point: the coordinates and steps stay exact.)
  for (Index i = 0; i < 216; ++i)
    pts.col(i) << S(1) + S(0.25) * S(i % 6), S(1) + S(0.25) * S((i / 6) % 6), S(1) + S(0.25) * S(i / 36);
  NeighborIndex<S> tree;
  REQUIRE(tree.build(make_point_span(pts)) == Status::ok);
  ClusterParams p;
  p.tolerance = S(0.25);
  CHECK(euclidean_clusters(make_point_span(pts), tree, p).clusters.size() == 216);
  p.tolerance = S(0.25) * (S(1) + std::numeric_limits<S>::epsilon() * 4);
  const Clusters one = euclidean_clusters(make_point_span(pts), tree, p);
  REQUIRE(one.clusters.size() == 1);
  CHECK(one.clusters[0].indices.size() == 216);
}
