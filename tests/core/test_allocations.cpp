// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Allocation discipline: the caller-buffer forms allocate nothing per point; the on-demand
// searches allocate a fixed number of times per call, whatever the number of points.
#define SURFGRASP_ALLOC_GUARD_DEFINE
#include "support/alloc_guard.hpp"

#include "support/catch.hpp"

#include "support/surfaces.hpp"
#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/features/principal_curvature.hpp"
#include "surfgrasp/features/rsd.hpp"

using namespace surfgrasp;

namespace {
constexpr std::size_t kExactRsdWorkspaceAllocations = 1;  // RsdWorkspace::columns

template <class S>
std::size_t allocations_for(Index n_points) {
  const auto c = test::sample<S>(sim::Shape::sphere(0.05), n_points, 0.0002, 3);
  const PointSpan<S> span = make_point_span(c.points);
  NeighborIndex<S> tree;
  REQUIRE(tree.build(span) == Status::ok);
  Neighborhoods<S> nb;
  REQUIRE(tree.radius_all(span, S(0.015), 1024, nb) == Status::ok);
  Matrix3X<S> normals(3, n_points), dir(3, n_points);
  VectorX<S> curv(n_points), lo(n_points), hi(n_points), pc1(n_points), pc2(n_points),
      k1(n_points), k2(n_points);
  std::vector<PointStatus> st(static_cast<std::size_t>(n_points));
  RsdParams rp;
  rp.radius = S(0.015);

  // No Catch2 assertion inside the guarded region (Catch2 may allocate): record, then check.
  std::size_t after_normals, after_pc, after_pcl_rsd, after_exact_rsd, total, refill;
  BatchResult rn, rc;
  {
    test::AllocGuard guard;
    // Precomputed lists: nothing at all, except the exact RSD's one workspace.
    rn = estimate_normals(span, nb, NormalParams{}, make_mutable_point_span(normals), curv,
                          Span<PointStatus>(st));
    after_normals = guard.count();
    rc = estimate_principal_curvatures(
        span, make_point_span(normals), nb,
        PrincipalCurvatureOut<S>{pc1, pc2, make_mutable_point_span(dir), k1, k2, Span<PointStatus>(st)});
    after_pc = guard.count();
    rp.method = RsdMethod::pcl;
    (void)estimate_rsd(span, make_point_span(normals), nb, rp, lo, hi, Span<PointStatus>(st));
    after_pcl_rsd = guard.count();
    rp.method = RsdMethod::exact;
    (void)estimate_rsd(span, make_point_span(normals), nb, rp, lo, hi, Span<PointStatus>(st));
    after_exact_rsd = guard.count();
    // On-demand searches: a fixed number per call (below).
    (void)estimate_rsd(span, make_point_span(normals), RadiusSearch<S>{tree, S(0.015)}, rp, lo, hi,
                       Span<PointStatus>(st));
    (void)estimate_normals(span, KnnSearch<S>{tree, 20}, NormalParams{},
                           make_mutable_point_span(normals), curv, Span<PointStatus>(st));
    // Refilling a Neighborhoods of the same size: the buffers keep their capacity.
    const std::size_t before_refill = guard.count();
    (void)tree.radius_all(span, S(0.015), 1024, nb);
    refill = guard.count() - before_refill;
    total = guard.count();
  }
  CHECK(rn.valid == n_points);
  CHECK(rc.valid == n_points);
  CHECK(after_normals == 0);
  CHECK(after_pc == 0);
  CHECK(after_pcl_rsd == 0);
  // The exact RSD makes its workspace (the fit's columns) once per call, whatever the points.
  CHECK(after_exact_rsd - after_pcl_rsd == kExactRsdWorkspaceAllocations);
  CHECK(refill <= 1);  // the batch call's one scratch list
  return total;
}
}  // namespace

TEMPLATE_TEST_CASE("per-point estimators allocate nothing per point", "[alloc]", SURFGRASP_SCALARS) {
  SURFGRASP_CHECK_ALLOCATION_COUNTER();
  using S = TestType;
  const std::size_t small = allocations_for<S>(2000);
  const std::size_t large = allocations_for<S>(8000);
  INFO("allocations: " << small << " for 2000 points, " << large << " for 8000");
  CHECK(small == large);
  // The exact RSD's workspace; per on-demand search its list and, over the cell grid (the
  // default index), the block of cells' three buffers, reserved once for the largest block.
  CHECK(small <= 12);
}
