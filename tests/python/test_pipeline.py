# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""Pipeline and IntentFilter: the CLI's scene on the same frames, two Pipelines on two threads with
the GIL released, bad input."""
import threading

import numpy as np
import pytest

import surfgrasp as sg

FRAMES = ["table_scene_mug_stereo_textured.pcd", "milk_cartoon_all_small_clorox.pcd"]


def same_scene(r, j):
    assert np.allclose([*r.plane.normal, r.plane.d], j["plane"]["coefficients"], rtol=0, atol=1e-12)
    assert len(r.plane_inliers) == j["plane"]["inliers"]
    assert r.organized == j["organized"]
    assert len(r.objects) == len(j["objects"])
    for o, jo in zip(r.objects, j["objects"]):
        assert (o.id, len(o.indices), o.cls, o.mlp_cls, o.veto, o.fit_status) == \
            (jo["id"], jo["points"], jo["class"], jo["mlp_class"], jo["veto"], jo["fit_status"])
        if jo["scores"] is not None:
            assert o.scores.tolist() == [np.float32(jo["scores"][k]) for k in sg.CLASSES]
        assert len(o.grasps) == len(jo["grasps"])
        for g, jg in zip(o.grasps, jo["grasps"]):
            assert g.type == jg["type"] and g.kappa == jg["kappa"]
            assert g.position.tolist() == jg["position"]
        if jo["primitive"] is not None:
            assert o.pose.position.tolist() == jo["pose"]["position"]
    sel = j["selected"]
    if sel is None:
        assert r.selected is None
    else:
        assert r.selected_object.id == sel["object"]
        assert r.selected.position.tolist() == r.selected_object.grasps[sel["grasp"]].position.tolist()


@pytest.mark.parametrize("frame", FRAMES)
def test_the_pipeline_gives_the_cli_scene(cli, data_file, frame):
    path = data_file(frame)
    r = sg.Pipeline().process(sg.read_cloud(path))
    assert r.status == "ok"
    same_scene(r, cli("scene", path))


def test_a_frame_as_an_array_and_as_a_cloud_agree(data_file):
    c = sg.read_cloud(data_file(FRAMES[0]))
    a = sg.Pipeline().process(c)
    b = sg.Pipeline().process(c.xyz.reshape(c.height, c.width, 3))
    assert a.organized and b.organized
    assert [o.indices.tolist() for o in a.objects] == [o.indices.tolist() for o in b.objects]
    u = sg.Pipeline().process(c.xyz)  # (N, 3): unorganized, the kd-tree's clusters
    assert not u.organized and len(u.objects) >= 1


def test_two_pipelines_on_two_threads(data_file):
    frames = [sg.read_cloud(data_file(f)) for f in FRAMES]
    serial = [sg.Pipeline().process(f) for f in frames]
    out = [None, None]

    def work(k):
        p = sg.Pipeline()
        out[k] = [p.process(frames[k]) for _ in range(3)]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    ticks = 0
    for t in threads:
        t.start()
    while any(t.is_alive() for t in threads):
        ticks += 1  # runs only while process() has released the GIL
        threading.Event().wait(0.0005)
    for k in range(2):
        for r in out[k]:
            assert [o.indices.tolist() for o in r.objects] == [o.indices.tolist() for o in serial[k].objects]
            assert [o.scores.tolist() for o in r.objects] == [o.scores.tolist() for o in serial[k].objects]
    assert ticks > 20


def test_results_outlive_the_next_frame(data_file):
    c = sg.read_cloud(data_file(FRAMES[0]))
    p = sg.Pipeline()
    first = p.process(c)
    ids = [o.indices.tolist() for o in first.objects]
    p.process(sg.read_cloud(data_file(FRAMES[1])))
    assert [o.indices.tolist() for o in first.objects] == ids


def test_no_table_is_a_status_not_an_error():
    t = np.linspace(0, 1, 500)
    line = np.c_[0.3 * t, 0 * t, 0.8 + 0.1 * t].astype(np.float32)
    for points, status in ((line, "degenerate"), (line[:5], "too_few_points")):
        r = sg.Pipeline().process(points)
        assert r.status == status and r.objects == [] and r.selected is None


def test_bad_pipeline_input():
    with pytest.raises(ValueError, match="unknown arm"):
        sg.Pipeline(arm="ur10")
    for pose in ((0, 0, 0, 0, 0, 0, 0), np.eye(3), (0, 0, np.inf, 1, 0, 0, 0), np.diag([2.0, 1, 1, 1])):
        with pytest.raises(ValueError, match="camera_pose"):
            sg.Pipeline(camera_pose=pose)
    p = sg.Pipeline()
    with pytest.raises(ValueError, match="width x height"):
        p.process(np.zeros((100, 3), np.float32), width=7, height=7)
    with pytest.raises(ValueError, match="float32 or float64"):
        p.process(np.zeros((100, 3), np.int32))


def test_intent_follows_the_hand_to_a_grasp(data_file):
    r = sg.Pipeline().process(sg.read_cloud(data_file(FRAMES[0])))
    goals = [g for o in r.objects for g in o.grasps][:4]
    assert len(goals) >= 2
    f = sg.IntentFilter(goals)
    assert len(f) == len(goals)
    target = goals[1].matrix
    start = target.copy()
    start[:3, 3] += np.array([0.3, 0.2, -0.2])
    for t in np.linspace(0, 1, 40):
        pose = target.copy()
        pose[:3, 3] = (1 - t) * start[:3, 3] + t * target[:3, 3]
        e = f.update(pose)
    assert e.goal == 1 and e.nearest == 1 and e.confidence > 0.5
    assert abs(sum(f.belief) - 1) < 1e-9
    with pytest.raises(ValueError, match="goals"):
        sg.IntentFilter([])
