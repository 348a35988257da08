#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
# Instruction counts (callgrind's Ir) per stage of one steady-state Pipeline frame, as a markdown
# table for docs/benchmarks.md. Usage: scripts/callgrind_stages.sh [BUILD_DIR] [FRAME...]
# (default build/release, frames mug milk sim1 sim2 sim3). About a minute per frame.
set -euo pipefail
build=${1:-build/release}
shift || true
frames=("$@")
[ ${#frames[@]} -gt 0 ] || frames=(mug milk sim1 sim2 sim3)
tool="$build/bench/callgrind_stages"
[ -x "$tool" ] || { echo "no $tool (configure with SURFGRASP_BUILD_BENCH and valgrind installed)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "| frame | support plane | clusters | features | classify | fits and poses | grasps | frame |"
echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
for f in "${frames[@]}"; do
  mkdir -p "$tmp/$f"
  valgrind --tool=callgrind --collect-atstart=no --callgrind-out-file="$tmp/$f/cg.out" "$tool" "$f" \
    > "$tmp/$f/stdout" 2> "$tmp/$f/stderr" || { cat "$tmp/$f/stderr" >&2; exit 1; }
  python3 - "$tmp/$f" "$f" <<'PY'
import glob, sys
d, name = sys.argv[1], sys.argv[2]
ir = {}
for path in glob.glob(d + "/cg.out*"):
    stage, total = None, None
    for line in open(path, errors="replace"):
        if line.startswith("desc: Trigger: Client Request: "):
            stage = line[len("desc: Trigger: Client Request: "):].strip()
        elif line.startswith("totals:") or line.startswith("summary:"):
            total = int(line.split()[1])
    if stage:
        ir[stage] = total
need = ["support_plane", "clusters", "features", "classify", "scene", "grasps", "frame"]
missing = [s for s in need if s not in ir]
if missing:
    sys.exit("missing dumps: " + ", ".join(missing))
fits = ir["scene"] - ir["support_plane"] - ir["clusters"] - ir["features"] - ir["classify"]
m = lambda v: "%.1f M" % (v / 1e6)
print("| %s | %s | %s | %s | %s | %s | %s | %s |" % (name, m(ir["support_plane"]), m(ir["clusters"]), m(ir["features"]),
      "%.3f M" % (ir["classify"] / 1e6), m(fits), m(ir["grasps"]), m(ir["frame"])))
PY
done
