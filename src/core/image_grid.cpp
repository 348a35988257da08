// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#include "surfgrasp/core/image_grid.hpp"

#include <algorithm>

#include "../simd/grid_kernels.hpp"

namespace surfgrasp {

template <class Scalar>
void ImageGrid<Scalar>::moments(const Vector3<Scalar>& query, Scalar radius, GridMoments& out) const {
  out = GridMoments{};
  if (order_.empty() || !(radius > Scalar(0)) || !is_finite_point(query)) return;
  const detail::GridWindow w = window(query, radius);
  const Scalar q[3] = {query.x(), query.y(), query.z()};
  double sum[10];
  simd::grid_moments(cells(), w, q, radius * radius, sum);
  out.n = static_cast<Index>(sum[0]);
  std::copy(sum + 1, sum + 4, out.s.begin());
  std::copy(sum + 4, sum + 10, out.ss.begin());
}

template void ImageGrid<float>::moments(const Vector3<float>&, float, GridMoments&) const;
#if SURFGRASP_WITH_DOUBLE
template void ImageGrid<double>::moments(const Vector3<double>&, double, GridMoments&) const;
#endif

}  // namespace surfgrasp
