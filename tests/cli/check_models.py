#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""`surfgrasp train` with its defaults reproduces the shipped models/*.txt byte for byte."""
import os
import subprocess
import sys
import tempfile

tool, models = sys.argv[1], sys.argv[2]
with tempfile.TemporaryDirectory() as tmp:
    p = subprocess.run([tool, "train", "--out-dir", tmp], capture_output=True, text=True, timeout=1800)
    if p.returncode != 0:
        print("train failed:", p.stderr)
        sys.exit(1)
    bad = []
    for name in ("grsd.txt", "gpcsd.txt"):
        if open(os.path.join(tmp, name)).read() != open(os.path.join(models, name)).read():
            bad.append(name)
    if bad:
        print("not reproduced:", ", ".join(bad))
        sys.exit(1)
    print(p.stdout)
