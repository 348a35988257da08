// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// Umbrella header of the simulator, target surfgrasp::sim: analytic, implicit and mesh shapes,
/// the simulated Kinect v1, household objects, table-top scenes and descriptor data sets.

#include "surfgrasp/sim/dataset.hpp"
#include "surfgrasp/sim/kinect.hpp"
#include "surfgrasp/sim/mesh.hpp"
#include "surfgrasp/sim/objects.hpp"
#include "surfgrasp/sim/random.hpp"
#include "surfgrasp/sim/scanned.hpp"
#include "surfgrasp/sim/scenes.hpp"
#include "surfgrasp/sim/shapes.hpp"
