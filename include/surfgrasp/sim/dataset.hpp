// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Data sets of object descriptors from the simulator: every object family seen from many
/// random viewpoints at several distances, each capture segmented and described (GRSD and
/// GPCSD). The classifier is trained on the families that are not held out and tested on
/// those that are (docs/classification.md).

#include <functional>
#include <vector>

#include "surfgrasp/descriptors/cluster_describer.hpp"
#include "surfgrasp/sim/objects.hpp"

namespace surfgrasp::sim {

struct DatasetParams {
  std::vector<double> distances{1.0, 1.25, 1.5};  ///< camera to object centre (m), the paper's
  int views = 40;                 ///< captures per family and distance
  double min_elevation = 0.35;    ///< camera elevation above the table (rad), ~20 deg
  double max_elevation = 1.05;    ///< ~60 deg
  std::uint64_t seed = 1;
  CaptureParams capture{};
};

struct DatasetSample {
  Index family = -1;
  PrimitiveClass cls = PrimitiveClass::box;
  bool held_out = false;
  double distance = 0.0;
  View view{};
  std::uint64_t seed = 0;  ///< capture seed: capture_object(family, view, seed) gives the cluster again
  Index points = 0;        ///< cluster size
  Descriptor grsd{}, gpcsd{};
};

/// Capture and describe every family at every distance `views` times. Captures that fail
/// (too few points) are left out and counted in `failed`.
/// `progress`, when given, is called after each capture with (done, total).
std::vector<DatasetSample> make_dataset(const DatasetParams& params, const DescriptorSettings& settings,
                                        Index& failed,
                                        const std::function<void(Index, Index)>& progress = nullptr);

}  // namespace surfgrasp::sim
