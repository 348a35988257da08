# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""The scene in 3-D: SceneResult.to_ply and `surfgrasp scene --ply` write the same file, which
Open3D reads back with every part in its colour. (The scanned meshes of the simulator are not
used here.)"""
import numpy as np
import pytest

import surfgrasp as sg

from conftest import need

o3d = need("open3d")
MUG = "table_scene_mug_stereo_textured.pcd"


def colour_count(colours, rgb):
    return int(np.all(colours == np.asarray(rgb), axis=1).sum())


def test_open3d_reads_every_part_in_its_colour(data_file, tmp_path):
    cloud = sg.read_cloud(data_file(MUG))
    r = sg.Pipeline().process(cloud)
    assert r.status == "ok" and r.selected is not None
    path = tmp_path / "mug.ply"
    r.to_ply(path)
    mesh = o3d.io.read_triangle_mesh(str(path))
    v = np.asarray(mesh.vertices)
    c = np.rint(np.asarray(mesh.vertex_colors) * 255).astype(int)
    assert len(v) == len(c) and len(mesh.triangles) > 0
    pts = cloud.xyz
    valid = np.isfinite(pts).all(axis=1) & np.any(pts != 0, axis=1)
    K = sg.SCENE_COLOURS
    assert colour_count(c, K["table"]) == int(valid[r.plane_inliers].sum())
    for cls in sg.CLASSES:
        idx = np.concatenate([o.indices for o in r.objects if o.cls == cls] or [np.zeros(0, int)])
        assert colour_count(c, K[cls + "_points"]) == int(valid[idx].sum()), cls
    fitted = {o.cls for o in r.objects if o.primitive is not None}
    for cls in fitted:
        assert colour_count(c, K[cls]) > 0, cls  # its primitive's mesh
    assert colour_count(c, K["plane_patch"]) == 4
    assert colour_count(c, K["selected_gripper"]) == 24  # palm and two fingers
    feasible = sum(g.collision_free and g.reachable for o in r.objects for g in o.grasps)
    assert colour_count(c, K["other_gripper"]) == 24 * (feasible - 1)
    # The selected gripper sits at the selected grasp.
    grip = v[np.all(c == K["selected_gripper"], axis=1)]
    assert np.linalg.norm(grip.mean(axis=0) - r.selected.position) < 0.1


def test_the_cli_writes_the_same_file(cli, data_file, tmp_path):
    path = data_file(MUG)
    cli_ply, py_ply = tmp_path / "cli.ply", tmp_path / "py.ply"
    j = cli("scene", path, "--ply", str(cli_ply))
    assert j["ply"] == str(cli_ply)
    sg.Pipeline().process(sg.read_cloud(path)).to_ply(py_ply)
    assert cli_ply.read_bytes() == py_ply.read_bytes()


def test_an_unwritable_path_raises_naming_it(data_file):
    r = sg.Pipeline().process(sg.read_cloud(data_file(MUG)))
    with pytest.raises(ValueError, match="/nonexistent-dir/s.ply: cannot open for writing"):
        r.to_ply("/nonexistent-dir/s.ply")
