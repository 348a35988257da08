// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// GRSD, the global radius-based surface descriptor (Marton et al. 2011; PCL's GRSDEstimation):
/// for every occupied voxel and each of its 26 neighbour cells, T[label][neighbour label, or 5
/// for an empty cell] += 1; the 21 bins are the upper triangle of the symmetric T + T^T,
/// row-major: bin(i, j) = T[i][j] + T[j][i] for i <= j. Raw counts: the bins sum to
/// 26 V + trace(T) for V voxels (a diagonal bin counts each of its transitions twice), and the
/// last bin (empty, empty) is always 0.

#include <array>

#include "surfgrasp/labels/surface_labels.hpp"

namespace surfgrasp {

/// Number of GRSD bins: the upper triangle of a 6x6 matrix.
inline constexpr int kGrsdBins = 21;
using TransitionBins = std::array<float, kGrsdBins>;

/// Bin of the transition between labels `a` and `b` (0..5, 5 = empty cell).
constexpr int transition_bin(int a, int b) noexcept {
  const int i = a < b ? a : b;
  const int j = a < b ? b : a;
  return i * 6 - i * (i - 1) / 2 + (j - i);  // row i of the upper triangle starts at 6i - i(i-1)/2
}

/// The transition histogram of voxel labels over a grid (labels[v] belongs to grid voxel v).
template <class Scalar>
TransitionBins transition_histogram(const VoxelGrid<Scalar>& grid, Span<const SurfaceLabel> labels) {
  int T[6][6] = {};
  for (Index v = 0; v < grid.size(); ++v) {
    const int a = static_cast<int>(labels[static_cast<std::size_t>(v)]);
    const Cell& c = grid.cell(v);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Index u = grid.find(c + Cell(dx, dy, dz));
          ++T[a][u < 0 ? kEmptyCell : static_cast<int>(labels[static_cast<std::size_t>(u)])];
        }
  }
  TransitionBins bins{};
  for (int i = 0; i < 6; ++i)
    for (int j = i; j < 6; ++j) bins[static_cast<std::size_t>(transition_bin(i, j))] = float(T[i][j] + T[j][i]);
  return bins;
}

/// GRSD of a labelled cluster (the RSD labels of `labeler`'s last call).
template <class Scalar>
TransitionBins grsd(const VoxelLabeler<Scalar>& labeler) {
  return transition_histogram(labeler.grid(), Span<const SurfaceLabel>(labeler.labels().rsd_label));
}

}  // namespace surfgrasp
