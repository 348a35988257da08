// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Umbrella header: every core module of surfgrasp. The simulator (surfgrasp::sim, its own
/// target) has its own, surfgrasp/sim.hpp.

#include "surfgrasp/version.hpp"

#include "surfgrasp/core/assert.hpp"
#include "surfgrasp/core/neighbor_index.hpp"
#include "surfgrasp/core/memory.hpp"
#include "surfgrasp/core/neighbors.hpp"
#include "surfgrasp/core/point_span.hpp"
#include "surfgrasp/core/types.hpp"
#include "surfgrasp/core/units.hpp"

#include "surfgrasp/features/normals.hpp"
#include "surfgrasp/features/principal_curvature.hpp"
#include "surfgrasp/features/rsd.hpp"
#include "surfgrasp/labels/voxel_grid.hpp"
#include "surfgrasp/labels/surface_labels.hpp"
#include "surfgrasp/descriptors/grsd.hpp"
#include "surfgrasp/descriptors/gpcsd.hpp"
#include "surfgrasp/descriptors/descriptor.hpp"

#include "surfgrasp/segment/euclidean_clusters.hpp"
#include "surfgrasp/segment/support_plane.hpp"
#include "surfgrasp/core/primitive.hpp"
#include "surfgrasp/classify/mlp.hpp"
#include "surfgrasp/classify/model_io.hpp"
#include "surfgrasp/descriptors/cluster_describer.hpp"
#include "surfgrasp/fit/ransac.hpp"
#include "surfgrasp/fit/primitives.hpp"
#include "surfgrasp/fit/box.hpp"
#include "surfgrasp/scene/table_top.hpp"
#include "surfgrasp/grasp/kinematics.hpp"
#include "surfgrasp/grasp/candidates.hpp"
#include "surfgrasp/grasp/ranking.hpp"
#include "surfgrasp/grasp/intent.hpp"
#include "surfgrasp/grasp/planner.hpp"
#include "surfgrasp/scene_grasps.hpp"
#include "surfgrasp/pipeline.hpp"
#include "surfgrasp/helpers.hpp"
#include "surfgrasp/capture/depth_image.hpp"
#include "surfgrasp/core/random.hpp"

#include "surfgrasp/io/cloud.hpp"
#include "surfgrasp/io/pcd.hpp"
#include "surfgrasp/io/ply.hpp"
