#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# README's first command: install the packages, build the release preset, run the main job
# (`surfgrasp features` on a simulated Kinect frame made in-process; `surfgrasp demo` once the
# scene pipeline exists).
set -euo pipefail
cd "$(dirname "$0")/.."
SURFGRASP_WITH_PCL=0 scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release
exec build/release/src/cli/surfgrasp features "$@"
