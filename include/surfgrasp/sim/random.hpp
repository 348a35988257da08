// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// The simulator's name for the seeded engine, which lives in core/random.hpp.

#include "surfgrasp/core/random.hpp"

namespace surfgrasp::sim {
using surfgrasp::Rng;
}  // namespace surfgrasp::sim
