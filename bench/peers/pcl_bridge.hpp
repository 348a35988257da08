// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// Hands the same points to PCL and to surfgrasp: shared by bench/peers/vs_pcl.cpp and
// tests/pcl/test_pcl_parity.cpp (both built only with PCL).

#include <vector>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "surfgrasp/core/point_span.hpp"

namespace surfgrasp::peer {

using PclCloud = pcl::PointCloud<pcl::PointXYZ>;

/// The finite points of `in` with z < max_z, then every stride-th of them (deterministic).
inline Matrix3Xf finite_subset(const Matrix3Xf& in, float max_z, Index stride = 1) {
  std::vector<Index> keep;
  for (Index i = 0; i < in.cols(); ++i)
    if (is_finite_point(in.col(i)) && in(2, i) < max_z) keep.push_back(i);
  Matrix3Xf out(3, (static_cast<Index>(keep.size()) + stride - 1) / stride);
  for (Index j = 0; j < out.cols(); ++j) out.col(j) = in.col(keep[static_cast<std::size_t>(j * stride)]);
  return out;
}

/// The same (finite) points as a dense PCL PointXYZ cloud, in the same order.
inline PclCloud::Ptr to_pcl(const Matrix3Xf& pts) {
  PclCloud::Ptr c(new PclCloud);
  c->resize(static_cast<std::size_t>(pts.cols()));
  for (Index i = 0; i < pts.cols(); ++i) {
    auto& p = (*c)[static_cast<std::size_t>(i)];
    p.x = pts(0, i);
    p.y = pts(1, i);
    p.z = pts(2, i);
  }
  c->width = static_cast<std::uint32_t>(pts.cols());
  c->height = 1;
  c->is_dense = true;
  return c;
}

}  // namespace surfgrasp::peer
