// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// GPCSD, the global principal-curvature surface descriptor (Jain & Argall, Sec. IV-B): the 21
/// transition bins of GRSD computed over the principal-curvature voxel labels, followed by the
/// numbers of voxels labelled planar, cylindrical and spherical (raw counts).

#include "surfgrasp/descriptors/grsd.hpp"

namespace surfgrasp {

inline constexpr int kGpcsdBins = 24;
using GpcsdBins = std::array<float, kGpcsdBins>;

/// GPCSD of a labelled cluster (the PC labels of `labeler`'s last call).
template <class Scalar>
GpcsdBins gpcsd(const VoxelLabeler<Scalar>& labeler) {
  const auto& labels = labeler.labels().pc_label;
  const TransitionBins t = transition_histogram(labeler.grid(), Span<const SurfaceLabel>(labels));
  GpcsdBins out{};
  for (int b = 0; b < kGrsdBins; ++b) out[static_cast<std::size_t>(b)] = t[static_cast<std::size_t>(b)];
  for (const SurfaceLabel l : labels) {
    if (l == SurfaceLabel::planar) out[21] += 1.0f;
    if (l == SurfaceLabel::cylindrical) out[22] += 1.0f;
    if (l == SurfaceLabel::spherical) out[23] += 1.0f;
  }
  return out;
}

}  // namespace surfgrasp
