# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""Points in (views, copies, bad shapes and dtypes) and files in and out."""
import os

import numpy as np
import pytest

import surfgrasp as sg
from conftest import sphere_points


def test_float32_c_contiguous_is_viewed_in_place():
    pts = sphere_points(dtype=np.float32)
    view, in_place = sg.points_view(pts)
    assert in_place
    assert view.ctypes.data == pts.ctypes.data
    assert np.array_equal(view, pts)


def test_organized_and_strided_layouts_are_viewed_in_place():
    frame = np.zeros((4, 5, 3), np.float32)
    view, in_place = sg.points_view(frame)
    assert in_place and view.shape == (20, 3)
    padded = np.zeros((100, 4), np.float64)  # xyzw records, PCL's PointXYZ layout
    padded[:, :3] = sphere_points(100)
    view, in_place = sg.points_view(padded[:, :3])
    assert in_place and view.ctypes.data == padded.ctypes.data
    assert np.array_equal(view, padded[:, :3])


def test_layouts_a_span_cannot_view_are_copied():
    pts = sphere_points(200, dtype=np.float32)
    for other in (np.asfortranarray(pts), pts[::-1], pts[:, ::-1], pts.tolist()):
        view, in_place = sg.points_view(other)
        assert not in_place
        assert np.array_equal(view, np.asarray(other, dtype=view.dtype))


@pytest.mark.parametrize("bad, reason", [
    (np.zeros((10, 3), np.int64), "float32 or float64"),
    (np.zeros((10, 2), np.float32), "(N, 3) or (H, W, 3)"),
    (np.zeros(9, np.float32), "(N, 3) or (H, W, 3)"),
    (np.zeros((2, 2, 2, 3), np.float32), "(N, 3) or (H, W, 3)"),
    ("points", "float32 or float64"),
])
def test_bad_points_raise_value_error(bad, reason):
    for call in (sg.points_view, sg.estimate_normals, sg.describe, sg.classify, sg.fit_plane):
        with pytest.raises(ValueError, match=reason.replace("(", r"\(").replace(")", r"\)")):
            call(bad)


def test_read_cloud_views_the_records(data_file):
    path = data_file("milk.pcd")
    c = sg.read_cloud(path)
    assert (c.width, c.height, len(c)) == (13704, 1, 13704)
    assert c.fields[:3] == ["x", "y", "z"]
    view, in_place = sg.points_view(c.xyz)
    assert in_place and np.shares_memory(view, c.xyz)
    assert c.xyz.dtype == np.float32 and np.isfinite(c.xyz).all()


def test_read_cloud_organized_frame(data_file):
    c = sg.read_cloud(data_file("table_scene_mug_stereo_textured.pcd"))
    assert (c.width, c.height, c.organized) == (640, 480, True)
    assert c.xyz.shape == (640 * 480, 3)
    assert np.isnan(c.xyz).any()  # no return is NaN in this frame


def test_write_and_read_back_every_encoding(tmp_path):
    pts = sphere_points(500, dtype=np.float32)
    for enc in ("ascii", "binary", "binary_compressed"):
        path = tmp_path / f"s_{enc}.pcd"
        sg.write_cloud(path, pts, encoding=enc)
        back = sg.read_cloud(path)
        assert np.array_equal(back.xyz, pts), enc
    frame = pts[:480].reshape(24, 20, 3)
    sg.write_cloud(tmp_path / "f.pcd", frame)
    back = sg.read_cloud(tmp_path / "f.pcd")
    assert (back.width, back.height) == (20, 24)
    with pytest.raises(ValueError, match="width x height"):
        sg.write_cloud(tmp_path / "g.pcd", pts, width=7, height=3)
    with pytest.raises(ValueError, match="encoding"):
        sg.write_cloud(tmp_path / "g.pcd", pts, encoding="zip")


def test_a_file_name_that_is_not_utf8(tmp_path):
    name = os.fsencode(tmp_path) + b"/caf\xe9.pcd"  # Latin-1: not UTF-8
    pts = sphere_points(300, dtype=np.float32)
    sg.write_cloud(name, pts)
    assert np.array_equal(sg.read_cloud(name).xyz, pts)
    bad = os.fsencode(tmp_path) + b"/bad\xff.pcd"
    with open(bad, "wb") as f:
        f.write(b"VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 5\nHEIGHT 1\nPOINTS 5\nDATA ascii\n1 2 3\n")
    with pytest.raises(ValueError) as e:
        sg.read_cloud(bad)
    assert os.fsdecode(bad) in str(e.value)  # the name, as the file system spells it


def test_bad_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        sg.read_cloud(tmp_path / "missing.pcd")
    trunc = tmp_path / "trunc.pcd"
    trunc.write_bytes(b"VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100\nHEIGHT 1\nPOINTS 100\nDATA binary\n" + b"\0" * 40)
    with pytest.raises(ValueError, match="trunc.pcd"):
        sg.read_cloud(trunc)
    garbage = tmp_path / "garbage.ply"
    garbage.write_bytes(b"ply\nformat nonsense\n")
    with pytest.raises(ValueError, match="garbage.ply"):
        sg.read_cloud(garbage)
