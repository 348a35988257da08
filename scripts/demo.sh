#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# README's first command: install the packages, build the release preset, run the main job
# (`surfgrasp demo`: a simulated table top rendered in-process, the whole pipeline, a summary and
# the picture surfgrasp_demo.png).
set -euo pipefail
cd "$(dirname "$0")/.."
SURFGRASP_WITH_PCL=0 scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release
build/release/src/cli/surfgrasp demo "$@"
if [ -d build/release/python/surfgrasp ]; then
  echo
  echo "Python: PYTHONPATH=$PWD/build/release/python /usr/bin/python3 -c 'import surfgrasp' (docs/python.md)"
fi
