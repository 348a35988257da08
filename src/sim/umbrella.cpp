// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Proves that the simulator's umbrella header (and so each of its headers) compiles on its own.
#include "surfgrasp/sim.hpp"
