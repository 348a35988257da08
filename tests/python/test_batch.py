# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""python3 -m surfgrasp.batch: the CLI's lines, in input order, past bad files, on dask."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import surfgrasp as sg
from conftest import need, sphere_points

need("distributed")


def batch(*args):
    p = subprocess.run([sys.executable, "-m", "surfgrasp.batch", *args], capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout.splitlines(), p.stderr


def cli_lines(*args):
    p = subprocess.run([os.environ["SURFGRASP_CLI"], *args], capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout.splitlines(), p.stderr


@pytest.fixture
def files(data_file, tmp_path):
    sphere = tmp_path / "sphere.pcd"
    sg.write_cloud(sphere, sphere_points(3000, r=0.06, dtype=np.float32))
    mm = tmp_path / "millimetres.pcd"
    sg.write_cloud(mm, sphere_points(3000, r=0.06, dtype=np.float32) * 1000)
    broken = tmp_path / "broken.pcd"
    broken.write_bytes(b"VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 9\nHEIGHT 1\nPOINTS 9\nDATA binary\n\0\0")
    return [data_file("milk.pcd"), str(sphere), str(tmp_path / "missing.pcd"), str(broken), str(mm),
            data_file("milk.pcd")]


@pytest.mark.parametrize("command", ["classify", "describe"])
def test_the_cli_lines_in_input_order(cli, files, command):
    rc, lines, err = batch(command, *files, "--workers", "2")
    if command == "classify":
        crc, want, _ = cli_lines("classify", *files)
    else:  # describe takes one file per call
        want = []
        for f in files:
            c, out, e = cli_lines("describe", f)
            want.append(out[0] if c == 0 else json.dumps({"error": e.strip().removeprefix("surfgrasp: "), "file": f},
                                                          sort_keys=True, separators=(",", ":")))
    assert rc == 1, err  # some files failed, and the run went on
    assert lines == want
    assert [json.loads(l)["file"] for l in lines] == files


def test_scene_lines_equal_the_cli_but_the_timing(cli, data_file):
    frames = [data_file("table_scene_mug_stereo_textured.pcd"), data_file("milk_cartoon_all_small_clorox.pcd")]
    rc, lines, err = batch("scene", *frames, "--workers", "2", "--arm", "ur5")
    assert rc == 0, err
    for f, line in zip(frames, lines):
        got, want = json.loads(line), cli("scene", f, "--arm", "ur5")
        got.pop("timing_ms"), want.pop("timing_ms")
        assert got == want


def test_an_existing_scheduler(files):
    from distributed import LocalCluster
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        rc, lines, err = batch("classify", files[0], "--scheduler", cluster.scheduler_address)
    assert rc == 0, err
    assert json.loads(lines[0])["class"] == "box"
