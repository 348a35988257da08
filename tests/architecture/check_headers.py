#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""Every installed front header compiles on its own, cleanly.

Each header under include/surfgrasp/ (but the template bodies of <module>/impl/, which their front
headers include) is included alone in an otherwise empty translation unit and
compiled with -fsyntax-only -std=c++17 -Wall -Wextra -pedantic -Werror by the given compiler; the
headers must also be portable C++17: no GCC vector types, builtins, always_inline, intrinsics
headers or mutable globals (std::atomic). Prints each header that fails and why; exits 1 if any
does.

    check_headers.py SOURCE_DIR COMPILER [-I DIR ...]
"""
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

NOT_PORTABLE = re.compile(
    r"__attribute__|__builtin_|vector_size|always_inline|#\s*include\s*<(immintrin|xmmintrin|emmintrin|arm_neon)\.h>"
    r"|std::atomic|__m128|__m256")


def main() -> int:
    if len(sys.argv) < 3:
        print(__doc__.strip().splitlines()[-1].strip())
        return 2
    root, compiler, extra = Path(sys.argv[1]).resolve(), sys.argv[2], sys.argv[3:]
    headers = sorted(h for h in (root / "include").rglob("*.hpp") if "impl" not in h.parts)
    if len(headers) < 40:
        print(f"only {len(headers)} headers under {root / 'include'}: wrong folder?")
        return 1
    failures = []
    for h in sorted((root / "include").rglob("*.hpp")):  # the impl/ bodies are installed too
        for number, line in enumerate(h.read_text(encoding="utf-8").splitlines(), 1):
            code = line.split("//")[0]
            if NOT_PORTABLE.search(code):
                failures.append(f"{h.relative_to(root)}:{number}: not portable C++17: {line.strip()}")

    def compile_one(h: Path):
        rel = h.relative_to(root / "include")
        with tempfile.NamedTemporaryFile("w", suffix=".cpp", delete=False) as tu:
            tu.write(f"#include <{rel.as_posix()}>\n")
            name = tu.name
        cmd = [compiler, "-std=c++17", "-fsyntax-only", "-Wall", "-Wextra", "-pedantic", "-Werror",
               f"-I{root / 'include'}", *extra, name]
        r = subprocess.run(cmd, capture_output=True, text=True)
        Path(name).unlink()
        return rel, r.returncode, r.stderr

    with ThreadPoolExecutor(max_workers=2) as pool:
        for rel, code, err in pool.map(compile_one, headers):
            if code != 0:
                first = "\n".join(err.strip().splitlines()[:6])
                failures.append(f"include/{rel}: does not compile on its own with {compiler}:\n{first}")
    for f in failures:
        print(f)
    print(f"{len(headers)} headers, {compiler}: {len(failures)} problem(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
