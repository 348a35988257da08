#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""The module arrows of docs/architecture.md, checked on the sources.

Every file under include/surfgrasp/<module>/ and src/<module>/ may include the surfgrasp headers of
the modules ALLOWED lists for it, and no other. Prints each include that breaks the rule (file,
line, the module it reaches) and exits 1; exits 0 when there is none.

    check_arrows.py SOURCE_DIR
"""
import re
import sys
from pathlib import Path

# module -> the modules its headers and sources may include (itself always). The order is the
# pipeline's: a module reaches only back along the chain, never forward, and nothing but the
# simulator, the command line and the umbrella headers reaches sim/.
ALLOWED = {
    "core": set(),
    # src/simd/: the hand-vectorised kernels, included by the stages' sources (never installed).
    "simd": {"core"},
    "io": {"core"},
    "capture": {"core"},
    "features": {"core"},
    "labels": {"core", "features"},
    "descriptors": {"core", "features", "labels"},
    "classify": {"core", "descriptors"},
    "fit": {"core"},
    "segment": {"core", "fit"},
    "scene": {"core", "features", "labels", "descriptors", "classify", "segment", "fit"},
    # grasp plans from core's Primitive: the scene hands its objects over (scene_grasps.hpp).
    "grasp": {"core"},
    "sim": {"core", "io", "features", "labels", "descriptors", "classify", "segment", "fit"},
}
# Directories of src/ that are not modules of the library (the front ends and shared geometry).
NOT_MODULES = {"cli", "python", "geometry"}
# A module's internals (fit_detail::, fit_internal::) are for that module alone: another module uses
# its public API.
INTERNAL = re.compile(r"\b(fit)_(detail|internal)::")
INCLUDE = re.compile(r'^\s*#\s*include\s+"surfgrasp/([A-Za-z0-9_]+)(/|\.hpp")')


def module_of(path: Path, root: Path):
    rel = path.relative_to(root).parts
    if rel[0] == "include" and len(rel) > 3:
        return rel[2]
    if rel[0] == "src" and len(rel) > 2 and rel[1] not in NOT_MODULES:
        return rel[1]
    return None


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__.strip().splitlines()[-1].strip())
        return 2
    root = Path(sys.argv[1]).resolve()
    files = sorted(p for d in ("include/surfgrasp", "src") for p in (root / d).rglob("*")
                   if p.suffix in (".hpp", ".cpp", ".h"))
    broken, checked = [], 0
    for path in files:
        module = module_of(path, root)
        if module is None:
            continue
        if module not in ALLOWED:
            broken.append(f"{path.relative_to(root)}: module '{module}' is not in docs/architecture.md")
            continue
        checked += 1
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            code = line.split("//")[0]
            internal = INTERNAL.search(code)
            if internal and internal.group(1) != module:
                broken.append(f"{path.relative_to(root)}:{number}: {module}/ uses {internal.group(0)} internals")
            m = INCLUDE.match(line)
            if not m:
                continue
            target = m.group(1)
            if m.group(2) != "/":  # a top-level header: the umbrella, pipeline.hpp, sim.hpp, version.hpp
                target = {"version": "core"}.get(target, target)
            if target != module and target not in ALLOWED[module]:
                broken.append(f"{path.relative_to(root)}:{number}: {module}/ includes {target}/")
    for b in broken:
        print(b)
    if checked < 50:
        print(f"only {checked} module files found under {root}: wrong folder?")
        return 1
    print(f"{checked} files of {len(ALLOWED)} modules: {len(broken)} include(s) against the arrows")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
