// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// The features chain for tests: tree -> radius lists -> normals, in one call.

#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/features/normals.hpp"

namespace surfgrasp::test {

template <class Scalar>
struct Features {
  NeighborIndex<Scalar> tree;
  Neighborhoods<Scalar> normal_nbrs;
  Normals<Scalar> normals;
};

/// Normals from radius neighbourhoods (cap 2048) facing `viewpoint`.
template <class Scalar>
void compute_normals(const Matrix3X<Scalar>& pts, Scalar radius, const Vector3<Scalar>& viewpoint,
                     Features<Scalar>& f) {
  const auto span = make_point_span(pts);
  if (f.tree.build(span) != Status::ok) return;
  if (f.tree.radius_all(span, radius, 2048, f.normal_nbrs) != Status::ok) return;
  NormalParams np;
  np.viewpoint = viewpoint.template cast<double>();
  f.normals = estimate_normals(span, f.normal_nbrs, np);
}

}  // namespace surfgrasp::test
