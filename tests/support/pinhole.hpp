// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// The pinhole check of an organized frame, shared by the depth-image and OpenNI2 tests: pixel
// (u, v) with depth z must be the point ((u - cx) z / fx, (v - cy) z / fy, z), and a pixel with
// no return must be NaN.

#include <cmath>

#include "surfgrasp/capture/depth_image.hpp"

namespace surfgrasp::test {

struct PinholeCheck {
  Index wrong = 0;   ///< pixels whose point is not the pinhole point of their depth (or not NaN)
  Index finite = 0;  ///< pixels with a return
};

/// Checks the k.width x k.height points of `points` (column u + v * width) against the depth that
/// `depth_m(u, v)` gives in metres (0 or NaN: no return), within `tolerance` metres.
template <class Points, class DepthOf>
PinholeCheck check_pinhole(const Points& points, const CameraIntrinsics& k, DepthOf depth_m, double tolerance) {
  PinholeCheck c;
  for (Index v = 0; v < k.height; ++v)
    for (Index u = 0; u < k.width; ++u) {
      const Index i = u + v * k.width;
      const Eigen::Vector3d p = points.col(i).template cast<double>();
      const double z = depth_m(u, v);
      if (!(z > 0.0)) {
        if (!p.array().isNaN().all()) ++c.wrong;
        continue;
      }
      ++c.finite;
      const Eigen::Vector3d expected((double(u) - k.cx) / k.fx * z, (double(v) - k.cy) / k.fy * z, z);
      if (!((p - expected).norm() <= tolerance)) ++c.wrong;
    }
  return c;
}

}  // namespace surfgrasp::test
