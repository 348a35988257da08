// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Many copies of one point: the searches still give brute force's lists (ties by index), the
// estimators report the degenerate neighbourhoods, and the describer refuses the cluster. (The
// work per query is bounded by the cap, not the copies: tests/robustness/test_cli_hostile.py runs
// 200 000 copies through the command line under a time limit that O(n^2) cannot meet.)

#include <algorithm>
#include <limits>
#include <random>
#include <vector>

#include "support/catch.hpp"
#include "support/surfaces.hpp"
#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/descriptors/cluster_describer.hpp"
#include "surfgrasp/features/normals.hpp"

using namespace surfgrasp;

TEMPLATE_TEST_CASE("duplicates: kNN and capped radius lists are brute force's", "[robustness][duplicates]",
                   SURFGRASP_SCALARS) {
  using S = TestType;
  // 5000 copies of one point amid 600 scattered ones, the copies interleaved in index order.
  const Vector3<S> c(S(0.3), S(-0.1), S(1.2));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  Matrix3X<S> pts(3, 5600);
  for (Index i = 0; i < 5600; ++i)
    pts.col(i) = i % 28 == 5 ? Vector3<S>(c + Vector3<S>(S(u(rng)), S(u(rng)), S(u(rng)))) : c;
  for (const NeighborBackend be : {NeighborBackend::cells, NeighborBackend::native}) {
    NeighborIndexParams tp;
    tp.backend = be;
    NeighborIndex<S> tree;
    REQUIRE(tree.build(make_point_span(pts), tp) == Status::ok);
    std::vector<Neighbor<S>> buf(3000);
    for (const Index q : {0, 5, 33, 2801, 5599}) {
      const Vector3<S> query = pts.col(q);
      const auto all = test::brute_radius<S>(make_point_span(pts), query, std::numeric_limits<S>::infinity());
      const auto within = test::brute_radius<S>(make_point_span(pts), query, S(0.02));
      for (const Index k : {1, 30, 1500}) {
        INFO("backend " << int(be) << " query " << q << " k " << k);
        REQUIRE(tree.knn(query, k, buf.data()) == k);
        for (Index i = 0; i < k; ++i) CHECK(buf[static_cast<std::size_t>(i)].index == all[static_cast<std::size_t>(i)].index);
        const Index m = std::min<Index>(k, static_cast<Index>(within.size()));
        REQUIRE(tree.radius(query, S(0.02), k, buf.data()) == m);
        for (Index i = 0; i < m; ++i) CHECK(buf[static_cast<std::size_t>(i)].index == within[static_cast<std::size_t>(i)].index);
      }
    }
  }
}

TEST_CASE("duplicates and tiny clusters: the describer gives a status, never a descriptor", "[robustness][duplicates]") {
  ClusterDescriber<float> describer;
  Descriptor d;
  const DescriptorSettings s;
  for (const Index n : {1, 2, 3, 19}) {
    Matrix3Xf few(3, n);
    for (Index i = 0; i < n; ++i) few.col(i) = Vector3<float>(0.01f * float(i), 0.002f * float(i * i), 1.0f);
    CHECK(describer.describe(make_point_span(few), s, DescriptorKind::grsd, d) == Status::too_few_points);
  }
  Matrix3Xf copies(3, 20000);
  copies.colwise() = Vector3<float>(0.1f, 0.2f, 1.0f);
  CHECK(describer.describe(make_point_span(copies), s, DescriptorKind::grsd, d) == Status::degenerate);
  CHECK(describer.describe(make_point_span(copies), s, DescriptorKind::gpcsd, d) == Status::degenerate);
  // A line of points: no normal anywhere.
  Matrix3Xf line(3, 500);
  for (Index i = 0; i < 500; ++i) line.col(i) = Vector3<float>(0.001f * float(i), 0.1f, 1.0f);
  CHECK(describer.describe(make_point_span(line), s, DescriptorKind::grsd, d) == Status::degenerate);
  // A sphere of 5 cm in millimetres: every point is alone within the 2 cm normals' radius.
  Matrix3Xf mm(3, 2000);
  for (Index i = 0; i < 2000; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / 2000.0, t = 2.399963 * i, r = std::sqrt(1.0 - z * z);
    mm.col(i) = Vector3<float>(float(50.0 * r * std::cos(t)), float(50.0 * r * std::sin(t)), float(900.0 + 50.0 * z));
  }
  CHECK(describer.describe(make_point_span(mm), s, DescriptorKind::grsd, d) == Status::degenerate);
  // The same sphere in metres is described.
  const Matrix3Xf m = mm / 1000.0f;
  CHECK(describer.describe(make_point_span(m), s, DescriptorKind::grsd, d) == Status::ok);
  CHECK(d.voxels > 10);
}
