#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# README's second command (and what .ci/run runs): install the packages, then
#   1. release build + the whole suite (with the PCL parity tests when PCL is installed, and the
#      Python package's pytest suite), and the API reference without a Doxygen warning,
#   2. an install to a temporary prefix and the consumer project of tests/install_consumer, built
#      with CMake's find_package and again with pkg-config's surfgrasp.pc; the installed Python
#      package imported from the prefix,
#   3. a colcon workspace that builds surfgrasp as shared libraries and the consumer project as a
#      second package, which finds it (docs/ros.md),
#   4. the firmware profile (-fno-exceptions -fno-rtti, float only, the native kd-tree)
#      cross-built for aarch64 and for 32-bit ARM (armhf), its suite run under qemu-aarch64 and
#      qemu-arm (armhf leaves out the simulator's data-set tests and the golden scenes, which aarch64 runs),
#   5. the suite again under AddressSanitizer + UndefinedBehaviorSanitizer (built with clang: 5.7 min
#      on 2 cores where GCC took 9),
#   6. a short libFuzzer run of each parser.
# SURFGRASP_QUICK=1 stops after step 1; SURFGRASP_CROSS=0 skips step 4 (SURFGRASP_ARMHF=0 its armhf half); SURFGRASP_WITH_PCL=0 leaves
# PCL out (its parity suites then report skipped).
# SURFGRASP_CI=1 (.ci/run) requires everything: ../shared/data (SURFGRASP_REQUIRE_DATA) and every
# peer of the release build (SURFGRASP_REQUIRE_PEERS), and no test may report skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
jobs=2
pcl=ON
if [ "${SURFGRASP_WITH_PCL:-1}" = 0 ]; then pcl=OFF; fi
ci=${SURFGRASP_CI:-0}
require_data=OFF
require_peers=OFF
if [ "$ci" = 1 ]; then require_data=ON; require_peers=ON; fi

step() { printf '\n== %s ==\n' "$*"; }

# run_ctest PRESET [ctest options...]: the suite, then how many tests reported skipped (and which);
# in CI mode any skip fails the run.
run_ctest() {
  local preset=$1 log
  shift
  log=$(mktemp)
  local rc=0
  ctest --preset "$preset" "$@" 2>&1 | tee "$log" || rc=$?
  local skipped
  skipped=$(grep -cE '\*\*\*(Skipped|Not Run)' "$log" || true)
  echo "$preset: $skipped test(s) skipped"
  grep -E '\*\*\*(Skipped|Not Run)' "$log" | sed 's/^/  /' || true
  rm -f "$log"
  if [ "$rc" != 0 ]; then return "$rc"; fi
  if [ "$ci" = 1 ] && [ "$skipped" != 0 ]; then
    echo "CI mode: a skipped test is a failure (what it needs is missing)"
    return 1
  fi
}

step "release build (PCL parity: $pcl, data required: $require_data, peers required: $require_peers)"
cmake --preset release -DSURFGRASP_TEST_WITH_PCL=$pcl -DSURFGRASP_BENCH_WITH_PCL=$pcl \
  -DSURFGRASP_REQUIRE_DATA=$require_data -DSURFGRASP_REQUIRE_PEERS=$require_peers >/dev/null
cmake --build --preset release -j $jobs
step "release tests"
run_ctest release -j $jobs
step "API reference (Doxygen; a warning fails it)"
cmake --build --preset release --target docs
[ "${SURFGRASP_QUICK:-0}" = 1 ] && exit 0

step "install + consumer project"
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install build/release --prefix "$prefix" >/dev/null
openni2=OFF
if [ -f build/release/libsurfgrasp_openni2.a ]; then openni2=ON; fi
cmake -S tests/install_consumer -B build/consumer -G Ninja -DCMAKE_PREFIX_PATH="$prefix" \
  -DCONSUMER_WITH_OPENNI2=$openni2 >/dev/null
cmake --build build/consumer -j $jobs
build/consumer/consumer
# The openni2 component on the tests' synthetic OpenNI2 driver (its private driver folder).
oni_root=build/release/tests/capture/openni2/openni2_root
synthetic='surfgrasp-synthetic://pattern'
if [ $openni2 = ON ]; then LD_LIBRARY_PATH=$oni_root build/consumer/consumer_openni2 "$synthetic"; fi
# The same program through the installed surfgrasp-sim.pc (which requires surfgrasp.pc), for build
# systems without CMake.
pcdir=$(dirname "$(find "$prefix" -name surfgrasp.pc | head -n 1)")
# shellcheck disable=SC2046
c++ -std=c++17 -O1 tests/install_consumer/main.cpp $(PKG_CONFIG_PATH="$pcdir" pkg-config --cflags --libs surfgrasp-sim) \
  -o build/consumer/consumer_pkgconfig
# The installed Python package, imported from the prefix's site directory (docs/python.md).
if [ -d build/release/python/surfgrasp ]; then
  site=$(cd "$prefix" && find . -type d -name surfgrasp -path "*dist-packages*" | head -n 1)
  [ -n "$site" ] || { echo "the Python package was not installed under $prefix"; exit 1; }
  (cd /tmp && PYTHONPATH="$prefix/$(dirname "$site")" /usr/bin/python3 -c \
    "import surfgrasp, numpy; c = surfgrasp.classify(numpy.zeros((0, 3), numpy.float32)); print('installed surfgrasp', surfgrasp.__version__, 'imports:', c.status)")
fi
build/consumer/consumer_pkgconfig

step "colcon workspace: surfgrasp (shared libraries) + the consumer project as a second package"
# A throw-away workspace of two packages, as a ROS 2 user builds it (docs/ros.md): colcon orders
# them by the consumer's find_package(surfgrasp), and the consumer links libsurfgrasp.so.
ws=$(mktemp -d)
trap 'rm -rf "$prefix" "$ws"' EXIT
(cd "$ws" && colcon build --paths "$OLDPWD" "$OLDPWD/tests/install_consumer" --merge-install \
   --event-handlers console_direct- --cmake-args -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=ON -DSURFGRASP_BUILD_TESTS=OFF \
     -DSURFGRASP_BUILD_BENCH=OFF -DSURFGRASP_BUILD_EXAMPLES=OFF -DSURFGRASP_BUILD_CLI=OFF -DSURFGRASP_PYTHON=OFF \
     -DCONSUMER_WITH_OPENNI2=$openni2 --no-warn-unused-cli >/dev/null)
consumer_bin="$ws/build/surfgrasp_consumer/consumer"
ldd "$consumer_bin" | grep -q "$ws/install/lib/libsurfgrasp.so" || { echo "the consumer did not link the workspace's libsurfgrasp.so"; exit 1; }
"$consumer_bin"
if [ $openni2 = ON ]; then LD_LIBRARY_PATH=$oni_root "$ws/build/surfgrasp_consumer/consumer_openni2" "$synthetic"; fi

if [ "${SURFGRASP_CROSS:-1}" != 0 ]; then
  step "firmware profile, cross-built for aarch64"
  cmake --preset aarch64 -DSURFGRASP_REQUIRE_DATA=$require_data >/dev/null
  cmake --build --preset aarch64 -j $jobs
  step "firmware tests under qemu-aarch64"
  run_ctest aarch64 -j $jobs
  if [ "${SURFGRASP_ARMHF:-1}" != 0 ]; then
    step "firmware profile, cross-built for armhf (32-bit ARM)"
    cmake --preset armhf -DSURFGRASP_REQUIRE_DATA=$require_data >/dev/null
    cmake --build --preset armhf -j $jobs
    step "firmware tests under qemu-arm"
    run_ctest armhf -j $jobs -E "^test_sim:data sets|^test_golden:"
  fi
fi

step "sanitizer build (ASan + UBSan)"
cmake --preset sanitize -DSURFGRASP_REQUIRE_DATA=$require_data >/dev/null
cmake --build --preset sanitize -j $jobs
step "sanitizer tests"
# Left to the release and aarch64 suites (CI time): cli:contract (the JSON keys against docs/cli.md;
# the commands' memory under hostile input is cli:hostile_input's, which runs here), the simulator's
# data-set tests (its scenes run here in the scene tests) and the serial = parallel check on PCL's
# mug scene (the sphere-with-holes ones run the same threads here), the golden scenes' figures (62 s;
# the pipeline on real frames runs here in the pipeline, scene and robustness tests), and the two
# long allocation counts, 300 OpenNI2 frames (53 s) and the pipeline's steady state (43 s): their
# frames run here in the adapter's and the pipeline's other tests.
sanitize_left_out="^cli:contract$|^test_sim:data sets|^test_parallel:.*PCL's mug scene|^test_golden:"
sanitize_left_out+="|^test_openni2:openni2: 300 frames allocate nothing|^test_pipeline:pipeline: no allocation in steady state"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  run_ctest sanitize -j $jobs -E "$sanitize_left_out"


step "fuzz the parsers: PCD, PLY, model and OBJ files (short run)"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j $jobs --target fuzzers
# One fuzzer per core: the four run in two pairs, each for SURFGRASP_FUZZ_SECONDS (20 s).
fuzz_one() {
  local f=$1 corpus log
  corpus=$(mktemp -d)
  log=$(mktemp)
  cp tests/fuzz/corpus/$f/* "$corpus"/
  if ! build/fuzz/tests/fuzz/fuzz_$f "$corpus" -max_total_time="${SURFGRASP_FUZZ_SECONDS:-20}" \
      -max_len=65536 -timeout=5 -rss_limit_mb=1024 -print_final_stats=1 >"$log" 2>&1; then
    tail -n 60 "$log"
    echo "fuzz_$f failed"
    rm -rf "$corpus" "$log"
    return 1
  fi
  echo "fuzz_$f: $(grep -E '^Done' "$log")"
  rm -rf "$corpus" "$log"
}
for pair in "pcd ply" "model obj"; do
  pids=()
  for f in $pair; do fuzz_one "$f" & pids+=($!); done
  for pid in "${pids[@]}"; do wait "$pid"; done
done
step "all passed"
