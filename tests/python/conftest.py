# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""Fixtures of the Python package's tests: the CLI they compare with, ../shared/data, analytic clouds.

ctest sets PYTHONPATH to <build>/python, SURFGRASP_CLI to the surfgrasp tool, and
SURFGRASP_SHARED_DATA_DIR; with SURFGRASP_REQUIRE_DATA=1 (CI) a missing data file fails the test
instead of skipping it.
"""
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest


def need(module):
    """Import `module`, or skip the test file when it is missing (fail in CI: SURFGRASP_REQUIRE_PEERS=1)."""
    if os.environ.get("SURFGRASP_REQUIRE_PEERS", "0") in ("1", "ON", "TRUE", "true"):
        return __import__(module)
    return pytest.importorskip(module)


def _data_dir():
    return Path(os.environ.get("SURFGRASP_SHARED_DATA_DIR", Path(__file__).resolve().parents[3] / "shared" / "data"))


@pytest.fixture
def data_file():
    def get(name):
        path = _data_dir() / name
        if not path.is_file():
            if os.environ.get("SURFGRASP_REQUIRE_DATA", "0") in ("1", "ON", "TRUE", "true"):
                pytest.fail(f"{path}: missing (SURFGRASP_REQUIRE_DATA)")
            pytest.skip(f"{path}: missing")
        return str(path)
    return get


@pytest.fixture
def cli():
    tool = os.environ.get("SURFGRASP_CLI")
    if not tool:
        pytest.skip("SURFGRASP_CLI is not set")

    def run(*args):
        p = subprocess.run([tool, *args], capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
        return json.loads(p.stdout.splitlines()[0])
    return run


def sphere_points(n=3000, r=0.05, centre=(0.02, -0.03, 0.8), seed=1, dtype=np.float64):
    """n points on the half of a sphere of radius r that faces the origin (the sensor)."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(4 * n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    c = np.asarray(centre)
    d = d[(d @ -c) > 0][:n]
    return (c + r * d).astype(dtype)


def cylinder_points(n=3000, r=0.04, height=0.15, seed=2, dtype=np.float64):
    """n points on a cylinder of radius r along z, 0.8 m in front of the sensor."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(0, 2 * np.pi, n)
    z = rng.uniform(-height / 2, height / 2, n)
    return np.stack([r * np.cos(a), r * np.sin(a) + 0.0, z + 0.8], axis=1).astype(dtype)
