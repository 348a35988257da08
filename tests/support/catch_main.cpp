// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
// The one Catch2 main shared by every test executable (Catch2WithMain is amd64-only on Debian).
#define CATCH_CONFIG_MAIN
#include "catch.hpp"
