# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""Normals, RSD, principal curvatures, descriptors and classes: analytic answers, NaN and status,
float32 against float64, and the CLI's answers on the same files."""
import numpy as np
import pytest

import surfgrasp as sg
from conftest import sphere_points


def test_sphere_normals_are_radial_and_face_the_sensor():
    c = np.array([0.02, -0.03, 0.8])
    pts = sphere_points(centre=c)
    n = sg.estimate_normals(pts, k=30)
    assert n.status == "ok" and n.valid == len(pts)
    radial = (pts - c) / np.linalg.norm(pts - c, axis=1, keepdims=True)
    assert np.median(np.abs(np.sum(n.normals * radial, axis=1))) > 0.999
    assert np.all(np.sum(n.normals * -pts, axis=1) > 0)  # towards the viewpoint at the origin
    assert n.normals.shape == (len(pts), 3) and n.curvature.shape == (len(pts),)


def test_sphere_rsd_radii_are_its_radius():
    pts = sphere_points(6000, r=0.05)
    n = sg.estimate_normals(pts, radius=0.02)
    r = sg.estimate_rsd(pts, n.normals, radius=0.02)
    assert r.status == "ok"
    assert abs(np.nanmedian(r.r_min) - 0.05) < 0.005
    assert abs(np.nanmedian(r.r_max) - 0.05) < 0.01
    pc = sg.principal_curvatures(pts, n.normals, radius=0.02)
    assert pc.status == "ok"
    assert abs(np.nanmedian(pc.k1) - 20) < 3 and abs(np.nanmedian(pc.k2) - 20) < 3  # 1 / 0.05 m


def test_float32_and_float64_agree():
    pts = sphere_points(2000)
    a = sg.estimate_normals(pts, k=20)
    b = sg.estimate_normals(pts.astype(np.float32), k=20)
    assert a.normals.dtype == np.float64 and b.normals.dtype == np.float32
    assert np.max(np.abs(a.normals - b.normals)) < 1e-3


def test_nan_points_get_nan_and_a_status():
    pts = sphere_points(1000)
    pts[::10] = np.nan
    n = sg.estimate_normals(pts, k=20)
    assert np.isnan(n.normals[::10]).all() and np.isnan(n.curvature[::10]).all()
    assert (n.point_status[::10] == 1).all()  # invalid_point
    assert n.valid == 900
    empty = sg.estimate_normals(np.full((5, 3), np.nan, np.float32))
    assert empty.status == "empty_input" and np.isnan(empty.normals).all()


def test_bad_parameters_raise():
    pts = sphere_points(100)
    with pytest.raises(ValueError, match="not both"):
        sg.estimate_normals(pts, k=5, radius=0.01)
    with pytest.raises(ValueError, match="k"):
        sg.estimate_normals(pts, k=0)
    with pytest.raises(ValueError, match="radius"):
        sg.estimate_normals(pts, radius=float("nan"))
    with pytest.raises(ValueError, match="viewpoint"):
        sg.estimate_normals(pts, viewpoint=(0, 0))
    with pytest.raises(ValueError, match="normals: 99 rows for 100 points"):
        sg.estimate_rsd(pts, pts[:99])
    with pytest.raises(ValueError, match="method"):
        sg.estimate_rsd(pts, pts, method="fast")
    with pytest.raises(ValueError, match="descriptor"):
        sg.classify(pts, descriptor="fpfh")


def test_describe_and_classify_equal_the_cli(cli, data_file):
    path = data_file("milk.pcd")
    pts = sg.read_cloud(path).xyz
    for kind in ("grsd", "gpcsd"):
        d = sg.describe(pts, descriptor=kind)
        j = cli("describe", path, "--descriptor", kind)
        assert d.status == "ok" and d.kind == kind
        assert d.bins.tolist() == [np.float32(v) for v in j["bins"]]
        assert d.voxels == j["voxels"]
        c = sg.classify(pts, descriptor=kind)
        j = cli("classify", path, "--descriptor", kind)
        assert c.cls == j["class"]
        assert c.scores.tolist() == [np.float32(j["scores"][k]) for k in sg.CLASSES]


def test_a_cluster_too_small_to_describe_has_a_status_and_no_class():
    c = sg.classify(sphere_points(20, dtype=np.float32))
    assert c.status in ("too_few_points", "degenerate") and c.cls is None and np.isnan(c.scores).all()


def test_fits_recover_the_shapes():
    s = sg.fit_sphere(sphere_points(2000, r=0.05, centre=(0.0, 0.0, 0.7)), threshold=0.002)
    assert s.status == "ok" and abs(s.model.radius - 0.05) < 1e-3
    assert np.allclose(s.model.center, (0.0, 0.0, 0.7), atol=1e-3)
    rng = np.random.default_rng(3)
    plane = np.c_[rng.uniform(-0.3, 0.3, (500, 2)), np.full(500, 0.9)]
    p = sg.fit_plane(plane, threshold=0.002)
    assert p.status == "ok" and abs(abs(p.model.normal[2]) - 1) < 1e-9 and len(p.inliers) == 500
    from conftest import cylinder_points
    cyl = sg.fit_cylinder(cylinder_points(r=0.04), threshold=0.002)
    assert cyl.status == "ok" and abs(cyl.model.radius - 0.04) < 1e-3
    assert abs(abs(cyl.model.axis[2]) - 1) < 1e-3
    few = sg.fit_sphere(sphere_points(3))
    assert few.status == "too_few_points"
