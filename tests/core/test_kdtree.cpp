// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "support/catch.hpp"

#include "support/shared_data.hpp"
#include "support/surfaces.hpp"
#include "surfgrasp/core/neighbor_index.hpp"

using namespace surfgrasp;

namespace {
template <class Scalar>
Matrix3X<Scalar> random_cloud(Index n, std::uint64_t seed, double offset = 0.0) {
  sim::Rng rng(seed);
  Matrix3X<Scalar> m(3, n);
  for (Index i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) m(k, i) = static_cast<Scalar>(offset + rng.uniform(-1.0, 1.0));
  return m;
}

// Every test runs on each backend this build has: the trees and the cell grid must agree with
// brute force.
std::vector<NeighborBackend> backends() {
#if SURFGRASP_FIRMWARE
  return {NeighborBackend::native, NeighborBackend::cells};
#else
  return {NeighborBackend::nanoflann, NeighborBackend::native, NeighborBackend::cells};
#endif
}
const char* name(NeighborBackend b) {
  return b == NeighborBackend::native ? "native" : b == NeighborBackend::cells ? "cells" : "nanoflann";
}
// The cell edge is a tenth of the random clouds' 2 m box: searches of 0.25 m span several cells,
// k = 10 nearest fit in one.
NeighborIndexParams on(NeighborBackend b, Index leaf = 24, double cell = 0.2) {
  NeighborIndexParams p;
  p.leaf_size = leaf;
  p.backend = b;
  p.cell_size = cell;
  return p;
}
}  // namespace

TEMPLATE_TEST_CASE("kd-tree radius search equals brute force", "[kdtree]", SURFGRASP_SCALARS) {
  using S = TestType;
  for (const NeighborBackend be : backends()) {
    INFO("backend " << name(be));
    const Matrix3X<S> pts = random_cloud<S>(3000, 7);
    NeighborIndex<S> tree;
    REQUIRE(tree.build(make_point_span(pts), on(be)) == Status::ok);
    REQUIRE(tree.size() == 3000);
    std::vector<Neighbor<S>> buf(4000);
    sim::Rng rng(11);
    for (int q = 0; q < 200; ++q) {
      const Vector3<S> query(S(rng.uniform(-1, 1)), S(rng.uniform(-1, 1)), S(rng.uniform(-1, 1)));
      const S r = S(0.25);
      const auto truth = test::brute_radius<S>(make_point_span(pts), query, r);
      const Index n = tree.radius(query, r, 4000, buf.data());
      REQUIRE(n == static_cast<Index>(truth.size()));
      for (Index i = 0; i < n; ++i) {
        CHECK(buf[i].index == truth[i].index);
        CHECK(buf[i].sq_dist == truth[i].sq_dist);
      }
      // A cap keeps exactly the nearest `cap` of them.
      const Index cap = 5;
      const Index m = tree.radius(query, r, cap, buf.data());
      REQUIRE(m == std::min<Index>(cap, static_cast<Index>(truth.size())));
      for (Index i = 0; i < m; ++i) CHECK(buf[i].index == truth[i].index);
    }
  }
}

TEMPLATE_TEST_CASE("kd-tree knn equals brute force, far from the origin too", "[kdtree]", SURFGRASP_SCALARS) {
  using S = TestType;
  for (const NeighborBackend be : backends()) {
    INFO("backend " << name(be));
    for (double offset : {0.0, 1000.0}) {
      const Matrix3X<S> pts = random_cloud<S>(2000, 3, offset);
      NeighborIndex<S> tree;
      REQUIRE(tree.build(make_point_span(pts), on(be)) == Status::ok);
      std::vector<Neighbor<S>> buf(16);
      for (Index q = 0; q < 100; ++q) {
        const Vector3<S> query = pts.col(q * 7);
        const auto all = test::brute_radius<S>(make_point_span(pts), query,
                                               std::numeric_limits<S>::infinity());
        const Index n = tree.knn(query, 16, buf.data());
        REQUIRE(n == 16);
        CHECK(buf[0].index == q * 7);  // the query itself, at distance 0
        for (Index i = 0; i < n; ++i) CHECK(buf[i].sq_dist == all[static_cast<std::size_t>(i)].sq_dist);
      }
    }
  }
}

TEMPLATE_TEST_CASE("kd-tree skips NaN points and NaN queries", "[kdtree]", SURFGRASP_SCALARS) {
  using S = TestType;
  for (const NeighborBackend be : backends()) {
    INFO("backend " << name(be));
    Matrix3X<S> pts = random_cloud<S>(500, 5);
    for (Index i = 0; i < 500; i += 3) pts(i % 3, i) = std::numeric_limits<S>::quiet_NaN();
    NeighborIndex<S> tree;
    REQUIRE(tree.build(make_point_span(pts), on(be)) == Status::ok);
    CHECK(tree.size() == 500 - 167);
    CHECK(tree.source_size() == 500);
    std::vector<Neighbor<S>> buf(600);
    const Index n = tree.radius(Vector3<S>::Zero(), S(10), 600, buf.data());
    CHECK(n == tree.size());
    for (Index i = 0; i < n; ++i) CHECK(buf[i].index % 3 != 0);
    const Vector3<S> bad(std::numeric_limits<S>::quiet_NaN(), 0, 0);
    CHECK(tree.knn(bad, 3, buf.data()) == 0);
    CHECK(tree.radius(bad, S(1), 10, buf.data()) == 0);
  }
}

TEMPLATE_TEST_CASE("kd-tree edge cases", "[kdtree]", SURFGRASP_SCALARS) {
  using S = TestType;
  for (const NeighborBackend be : backends()) {
    INFO("backend " << name(be));
    NeighborIndex<S> tree;
    Matrix3X<S> none(3, 0);
    CHECK(tree.build(make_point_span(none), on(be)) == Status::empty_input);
    std::vector<Neighbor<S>> buf(8);
    CHECK(tree.knn(Vector3<S>::Zero(), 3, buf.data()) == 0);
    Matrix3X<S> all_nan = Matrix3X<S>::Constant(3, 4, std::numeric_limits<S>::quiet_NaN());
    CHECK(tree.build(make_point_span(all_nan), on(be)) == Status::empty_input);

    Matrix3X<S> one(3, 1);
    one << 1, 2, 3;
    REQUIRE(tree.build(make_point_span(one), on(be)) == Status::ok);
    CHECK(tree.knn(Vector3<S>::Zero(), 5, buf.data()) == 1);  // k > size: everything
    CHECK(tree.build(make_point_span(one), on(be, 0)) == Status::invalid_argument);

    // (0, 0, 0) is a pixel with no return, as NaN is (docs/conventions.md).
    const Matrix3X<S> origins = Matrix3X<S>::Zero(3, 6);
    CHECK(tree.build(make_point_span(origins), on(be)) == Status::empty_input);

    // Duplicates: all found, ties broken by index.
    const Vector3<S> at(S(0.5), S(-1), S(2));
    Matrix3X<S> dup(3, 6);
    dup.colwise() = at;
    REQUIRE(tree.build(make_point_span(dup), on(be)) == Status::ok);
    const Index n = tree.knn(at, 4, buf.data());
    REQUIRE(n == 4);
    for (Index i = 0; i < n; ++i) CHECK(buf[i].index == i);

    // A neighbour exactly at the radius is outside (strict, as FLANN).
    Matrix3X<S> two(3, 2);
    two << 1, S(1.5), 1, 1, 1, 1;
    REQUIRE(tree.build(make_point_span(two), on(be)) == Status::ok);
    CHECK(tree.radius(Vector3<S>(1, 1, 1), S(0.5), 8, buf.data()) == 1);
  }
}

TEMPLATE_TEST_CASE("kd-tree batch queries and stride-4 input", "[kdtree]", SURFGRASP_SCALARS) {
  using S = TestType;
  for (const NeighborBackend be : backends()) {
    INFO("backend " << name(be));
    const Matrix3X<S> pts = random_cloud<S>(1000, 9);
    // The same points in a padded xyzw buffer.
    std::vector<S> padded(4 * 1000);
    for (Index i = 0; i < 1000; ++i)
      for (int k = 0; k < 4; ++k) padded[4 * i + k] = k < 3 ? pts(k, i) : S(1);
    const PointSpan<S> span4 = make_point_span(padded.data(), 1000, 4);
    NeighborIndex<S> tree;
    REQUIRE(tree.build(span4, on(be)) == Status::ok);
    Neighborhoods<S> nb;
    REQUIRE(tree.radius_all(span4, S(0.2), 32, nb) == Status::ok);
    REQUIRE(nb.size() == 1000);
    std::vector<Neighbor<S>> buf(32);
    for (Index q = 0; q < 1000; q += 13) {
      const Index n = tree.radius(Vector3<S>(pts.col(q)), S(0.2), 32, buf.data());
      REQUIRE(nb.count(q) == n);
      CHECK(nb.saturated(q) == (n == 32));
      for (Index i = 0; i < n; ++i) CHECK(nb[q][i].index == buf[i].index);
    }
    REQUIRE(tree.knn_all(span4, 8, nb) == Status::ok);
    for (Index q = 0; q < 1000; ++q) CHECK(nb.count(q) == 8);
    CHECK(tree.knn_all(span4, 0, nb) == Status::invalid_argument);
    CHECK(tree.radius_all(span4, S(-1), 8, nb) == Status::invalid_argument);

    // A fixed-capacity Neighborhoods refuses to grow.
    Neighborhoods<S> fixed;
    fixed.reserve(1000, 100);
    fixed.growable = false;
    CHECK(tree.knn_all(span4, 8, fixed) == Status::capacity_exceeded);
    fixed.reserve(1000, 8000);
    CHECK(tree.knn_all(span4, 8, fixed) == Status::ok);
  }
}

TEMPLATE_TEST_CASE("spatial storage order changes nothing but speed", "[kdtree]", SURFGRASP_SCALARS) {
  using S = TestType;
  for (const NeighborBackend be : backends()) {
    INFO("backend " << name(be));
    const Matrix3X<S> pts = random_cloud<S>(2000, 21);
    NeighborIndex<S> ordered, plain;
    REQUIRE(ordered.build(make_point_span(pts), on(be)) == Status::ok);
    NeighborIndexParams p = on(be);
    p.spatial_order = false;
    REQUIRE(plain.build(make_point_span(pts), p) == Status::ok);
    // The storage order is a permutation of the finite points.
    std::vector<Index> order(ordered.storage_order().begin(), ordered.storage_order().end());
    std::sort(order.begin(), order.end());
    for (Index i = 0; i < 2000; ++i) REQUIRE(order[i] == i);
    std::vector<Neighbor<S>> a(64), b(64);
    for (Index q = 0; q < 2000; q += 7) {
      const Index na = ordered.radius(Vector3<S>(pts.col(q)), S(0.2), 64, a.data());
      const Index nb = plain.radius(Vector3<S>(pts.col(q)), S(0.2), 64, b.data());
      REQUIRE(na == nb);
      for (Index i = 0; i < na; ++i) CHECK(a[i].index == b[i].index);
      // Unsorted lists start with the nearest point: the query itself.
      CHECK(ordered.radius(Vector3<S>(pts.col(q)), S(0.2), 64, a.data(), false) == na);
      CHECK(a[0].index == q);
    }
  }
}

TEMPLATE_TEST_CASE("a moved kd-tree keeps answering", "[kdtree]", SURFGRASP_SCALARS) {
  using S = TestType;
  for (const NeighborBackend be : backends()) {
    INFO("backend " << name(be));
    const Matrix3X<S> pts = random_cloud<S>(500, 33);
    std::vector<Neighbor<S>> a(8), b(8);
    NeighborIndex<S> first;
    REQUIRE(first.build(make_point_span(pts), on(be)) == Status::ok);
    const Index na = first.knn(Vector3<S>(pts.col(10)), 8, a.data());
    NeighborIndex<S> moved(std::move(first));
    NeighborIndex<S> assigned;
    assigned = std::move(moved);
    std::vector<NeighborIndex<S>> many;
    many.push_back(std::move(assigned));
    many.emplace_back();  // may reallocate: the first tree moves again
    REQUIRE(many[0].knn(Vector3<S>(pts.col(10)), 8, b.data()) == na);
    for (Index i = 0; i < na; ++i) CHECK(a[i].index == b[i].index);
  }
}

TEMPLATE_TEST_CASE("kd-tree ties: equal distances resolve by index on every backend", "[kdtree]",
                   SURFGRASP_SCALARS) {
  using S = TestType;
  // An integer lattice: shells of many points at exactly the same distance from a lattice query.
  Matrix3X<S> pts(3, 9 * 9 * 9);
  Index n = 0;
  for (int x = -4; x <= 4; ++x)
    for (int y = -4; y <= 4; ++y)
      for (int z = -4; z <= 4; ++z)  // (off the origin, which is no point; the sums stay exact)
        pts.col(n++) = Vector3<S>(S(x), S(y), S(z)) * S(0.25) + Vector3<S>::Constant(S(2));
  // Reverse the order so that index and build order disagree.
  pts = pts.rowwise().reverse().eval();
  for (const NeighborBackend be : backends()) {
    INFO("backend " << name(be));
    for (const Index leaf : {1, 3, 24}) {
      NeighborIndex<S> tree;
      REQUIRE(tree.build(make_point_span(pts), on(be, leaf)) == Status::ok);
      CHECK(tree.backend() == be);
      std::vector<Neighbor<S>> buf(800);
      for (Index q = 0; q < n; q += 37) {
        const Vector3<S> query = pts.col(q);
        const auto all = test::brute_radius<S>(make_point_span(pts), query, std::numeric_limits<S>::infinity());
        for (const Index k : {1, 7, 10, 19, 24, 27, 30}) {  // 7, 19, 27 close a shell; 10, 24, 30 cut one
          const Index got = tree.knn(query, k, buf.data());
          INFO("leaf " << leaf << " query " << q << " k " << k);
          REQUIRE(got == k);
          for (Index i = 0; i < k; ++i) CHECK(buf[i].index == all[static_cast<std::size_t>(i)].index);
          // A capped radius search keeps the same k nearest.
          REQUIRE(tree.radius(query, S(0.8), k, buf.data()) == k);
          for (Index i = 0; i < k; ++i) CHECK(buf[i].index == all[static_cast<std::size_t>(i)].index);
        }
      }
    }
  }
}

TEMPLATE_TEST_CASE("kd-tree backends: the same neighbour sets on a real cloud", "[kdtree][data]",
                   SURFGRASP_SCALARS) {
  using S = TestType;
  io::Cloud file;
  if (!test::load_shared("table_scene_mug_stereo_textured.pcd", file)) return;
  const Matrix3X<S> cloud = file.xyz<S>();
  // Brute force on a sample, every backend, unsorted lists compared as sets.
  for (const NeighborBackend be : backends()) {
    INFO("backend " << name(be));
    NeighborIndex<S> tree;
    REQUIRE(tree.build(make_point_span(cloud), on(be, 24, 0.01)) == Status::ok);
    std::vector<Neighbor<S>> buf(4096);
    std::vector<Index> got;
    std::size_t checked = 0;
    for (Index q = 0; q < cloud.cols(); q += 997) {
      const Vector3<S> query = cloud.col(q);
      if (!is_finite_point(query)) continue;
      const auto truth = test::brute_radius<S>(make_point_span(cloud), query, S(0.02));
      const Index m = tree.radius(query, S(0.02), 4096, buf.data(), false);
      REQUIRE(m == static_cast<Index>(truth.size()));
      REQUIRE(buf[0].index == truth[0].index);  // unsorted lists start with the nearest
      got.clear();
      for (Index i = 0; i < m; ++i) got.push_back(buf[i].index);
      std::sort(got.begin(), got.end());
      std::vector<Index> want;
      for (const auto& t : truth) want.push_back(t.index);
      std::sort(want.begin(), want.end());
      REQUIRE(got == want);
      ++checked;
    }
    CHECK(checked > 100);
  }
}

TEMPLATE_TEST_CASE("cell grid: every cell edge gives brute force's answers", "[kdtree]", SURFGRASP_SCALARS) {
  using S = TestType;
  Matrix3X<S> pts = random_cloud<S>(1500, 41);
  pts.col(0).setConstant(S(-1));  // the box starts at -1: with 0.25 cells, the quarters are faces
  std::vector<Neighbor<S>> buf(1600);
  // 4 mm: 500 cells a side, more rows than the table may hold (the edge grows); 0.25: the
  // lattice of coordinates a quarter apart lies on cell faces; 5 m: one cell.
  for (const double edge : {0.004, 0.25, 0.3, 5.0}) {
    INFO("edge " << edge);
    NeighborIndex<S> tree;
    REQUIRE(tree.build(make_point_span(pts), on(NeighborBackend::cells, 24, edge)) == Status::ok);
    CHECK(tree.cell_edge() >= S(edge) * S(0.999));
    if (edge == 0.004) CHECK(tree.cell_edge() > S(0.005));  // 250k rows > max(4N, 65536)
    sim::Rng rng(5);
    for (int q = 0; q < 120; ++q) {
      // Inside the box, on a lattice of quarters (exactly on cell faces for 0.25), and outside.
      Vector3<S> query(S(rng.uniform(-1, 1)), S(rng.uniform(-1, 1)), S(rng.uniform(-1, 1)));
      if (q % 3 == 1) query = (query * S(4)).array().round().matrix() / S(4);
      if (q % 3 == 2) query *= S(3);
      const auto all = test::brute_radius<S>(make_point_span(pts), query, std::numeric_limits<S>::infinity());
      for (const Index k : {1, 12, 1500, 1600}) {
        const Index got = tree.knn(query, k, buf.data());
        REQUIRE(got == std::min<Index>(k, 1500));
        for (Index i = 0; i < got; ++i) {
          REQUIRE(buf[i].index == all[static_cast<std::size_t>(i)].index);
          REQUIRE(buf[i].sq_dist == all[static_cast<std::size_t>(i)].sq_dist);
        }
      }
      for (const S r : {S(0.05), S(0.25), S(1.5)}) {
        const auto truth = test::brute_radius<S>(make_point_span(pts), query, r);
        const Index got = tree.radius(query, r, 1600, buf.data());
        REQUIRE(got == static_cast<Index>(truth.size()));
        for (Index i = 0; i < got; ++i) REQUIRE(buf[i].index == truth[static_cast<std::size_t>(i)].index);
      }
    }
  }
  // Far outliers make a box of 10 km: the grid keeps about its edge over the bulk of the points
  // (its box would need too many rows), the outliers sit in face cells that reach to infinity, and
  // the answers stay brute force's, near the outliers, beyond them and in the bulk.
  Matrix3X<S> far = pts;
  far.col(0) = Vector3<S>(S(1e4), S(-1e4), S(1e4));
  far.col(1) = Vector3<S>(S(1e4), S(-1e4), S(1e4) + S(0.5));
  far.col(2) = Vector3<S>(S(-3e3), S(0.3), S(0.2));
  NeighborIndex<S> tree;
  REQUIRE(tree.build(make_point_span(far), on(NeighborBackend::cells, 24, 0.01)) == Status::ok);
  REQUIRE(tree.cell_index() != nullptr);
  CHECK(tree.cell_index()->open());
  CHECK(tree.cell_edge() < S(0.05));
  std::vector<Vector3<S>> queries;
  for (Index q = 0; q < 1500; q += 37) queries.push_back(far.col(q));
  for (const Vector3<S>& o : {Vector3<S>(S(1e4), S(-1e4), S(1e4) + S(0.2)), Vector3<S>(S(2e4), S(0), S(0)),
                              Vector3<S>(S(-3e3), S(0.3), S(0.25)), Vector3<S>(S(0.9), S(-4), S(1.2))})
    queries.push_back(o);
  for (const Vector3<S>& query : queries) {
    const auto all = test::brute_radius<S>(make_point_span(far), query, std::numeric_limits<S>::infinity());
    for (const Index k : {1, 2, 20}) {
      REQUIRE(tree.knn(query, k, buf.data()) == k);
      for (Index i = 0; i < k; ++i) {
        REQUIRE(buf[i].index == all[static_cast<std::size_t>(i)].index);
        REQUIRE(buf[i].sq_dist == all[static_cast<std::size_t>(i)].sq_dist);
      }
    }
    for (const S r : {S(0.05), S(0.6), S(3)}) {
      const auto truth = test::brute_radius<S>(make_point_span(far), query, r);
      const Index got = tree.radius(query, r, 1600, buf.data(), true);
      REQUIRE(got == static_cast<Index>(truth.size()));
      for (Index i = 0; i < got; ++i) REQUIRE(buf[i].index == truth[static_cast<std::size_t>(i)].index);
    }
  }
  // Without outliers the grid spans the points' own box.
  REQUIRE(tree.build(make_point_span(pts), on(NeighborBackend::cells, 24, 0.01)) == Status::ok);
  CHECK_FALSE(tree.cell_index()->open());
  // The edge must be positive and finite.
  for (const double bad : {-0.01, 1e-9, 1e4, std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN()})
    CHECK(tree.build(make_point_span(pts), on(NeighborBackend::cells, 24, bad)) == Status::invalid_argument);
  CHECK(tree.size() == 0);
  CHECK(tree.knn(Vector3<S>::Zero(), 3, buf.data()) == 0);
}

TEMPLATE_TEST_CASE("cell grid: the per-point lists equal the single queries'", "[kdtree]", SURFGRASP_SCALARS) {
  using S = TestType;
  // A box and a sphere at Kinect density (dense: the block of cells answers), plus a sparse
  // sprinkle in the volume around them (there it cannot: the grid is searched).
  const auto box = test::sample<S>(sim::Shape::box(0.2, 0.15, 0.1), 9000, 0.0005, 3);
  const auto ball = test::sample<S>(sim::Shape::sphere(0.06), 3000, 0.0005, 4);
  const Matrix3X<S> sprinkle = random_cloud<S>(300, 8).array() * S(0.3);
  // And 300 copies of box points: ties at equal distances, resolved by index.
  Matrix3X<S> pts(3, box.points.cols() + ball.points.cols() + sprinkle.cols() + 300);
  pts << box.points, (ball.points.colwise() + Vector3<S>(S(0.25), 0, 0)), sprinkle, box.points.leftCols(300);
  const auto span = make_point_span(pts);
  NeighborIndex<S> tree;
  REQUIRE(tree.build(span) == Status::ok);
  // 1 cm cells, and the automatic edge: ~16 points in a point's cell at about 7e4 points per
  // square metre on the faces, so about 1.5 cm.
  const double edge = GENERATE(0.01, 0.0);
  INFO("cell size " << edge);
  NeighborIndex<S> cells;
  REQUIRE(cells.build(span, on(NeighborBackend::cells, 24, edge)) == Status::ok);
  if (edge == 0.0) {
    CHECK(cells.cell_edge() > S(0.01));
    CHECK(cells.cell_edge() < S(0.02));
  }
  std::vector<Neighbor<S>> one(4096);
  // One assertion per list (a few million entries in all).
  const auto same = [&](Span<const Neighbor<S>> got, Index n) {
    bool equal = static_cast<Index>(got.size()) == n;
    for (Index j = 0; equal && j < n; ++j) equal = got[j].index == one[j].index && got[j].sq_dist == one[j].sq_dist;
    REQUIRE(equal);
  };
  for (const Index k : {1, 10, 30, 200}) {
    INFO("k " << k);
    Index visits = 0;
    REQUIRE(for_each_neighborhood(span, KnnSearch<S>{cells, k}, [&](Index i, Span<const Neighbor<S>> l) {
              ++visits;
              same(l, tree.knn(Vector3<S>(pts.col(i)), k, one.data()));
            }) == Status::ok);
    CHECK(visits == pts.cols());
    // A bound of zero or less admits nothing.
    CHECK(cells.knn(Vector3<S>(pts.col(0)), k, one.data(), S(0)) == 0);
    CHECK(cells.knn(Vector3<S>(pts.col(0)), k, one.data(), std::numeric_limits<S>::quiet_NaN()) == 0);
  }
  // 5 and 20 mm: blocks of one and two or more cells around; 70 mm: past kMaxBlockReach at 1 cm
  // (the grid's single queries), a block of five edges at the automatic one.
  // A cap of 12 cuts most lists, 4096 none.
  for (const S r : {S(0.005), S(0.02), S(0.07)})
    for (const Index cap : {12, 4096})
      for (const bool sorted : {true, false}) {
        if (r > S(0.05) && cap > 12) continue;  // lists of ~1000: the grid's path is checked capped
        INFO("r " << r << " cap " << cap << " sorted " << sorted);
        REQUIRE(for_each_neighborhood(span, RadiusSearch<S>{cells, r, cap, sorted},
                                      [&](Index i, Span<const Neighbor<S>> l) {
                                        const Index n = tree.radius(Vector3<S>(pts.col(i)), r, cap, one.data(), true);
                                        if (sorted) return same(l, n);
                                        REQUIRE(static_cast<Index>(l.size()) == n);
                                        REQUIRE(l[0].index == one[0].index);  // the nearest first
                                        std::vector<Neighbor<S>> got(l.begin(), l.end());
                                        std::sort(got.begin(), got.end(), [](const auto& a, const auto& b) {
                                          return a.sq_dist < b.sq_dist || (a.sq_dist == b.sq_dist && a.index < b.index);
                                        });
                                        same(Span<const Neighbor<S>>(got.data(), got.size()), n);
                                      }) == Status::ok);
      }
  // A source that does not fit the span is refused.
  const Matrix3X<S> fewer = pts.leftCols(100);
  CHECK(for_each_neighborhood(make_point_span(fewer), KnnSearch<S>{cells, 5}, [](Index, Span<const Neighbor<S>>) {}) ==
        Status::invalid_argument);
  CHECK(for_each_neighborhood(span, RadiusSearch<S>{cells, S(0), 8}, [](Index, Span<const Neighbor<S>>) {}) ==
        Status::invalid_argument);
}
