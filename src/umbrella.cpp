// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// Proves that the umbrella header (and so every public header) compiles on its own.
#include "surfgrasp/surfgrasp.hpp"
