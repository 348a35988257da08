#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""Load a table-top frame, run the Pipeline, print what it found (docs/python.md).

    PYTHONPATH=build/release/python python3 examples/python/scene.py FRAME.pcd [--arm ur5]
"""
import argparse

import numpy as np

import surfgrasp as sg


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("frame")
    ap.add_argument("--arm", default="jaco2", choices=["jaco2", "ur5"])
    args = ap.parse_args()

    # The frame: its points are viewed in place (no copy), its width x height kept.
    cloud = sg.read_cloud(args.frame)
    print(f"{args.frame}: {cloud.width} x {cloud.height}, {np.isfinite(cloud.xyz).all(axis=1).sum()} finite points")

    # The whole chain, as `surfgrasp scene` runs it.
    result = sg.Pipeline(arm=args.arm).process(cloud)
    if result.status != "ok":
        print("no support plane:", result.status)
        return
    n, d = result.plane.normal, result.plane.d
    print(f"table: {n[0]:+.3f} x {n[1]:+.3f} y {n[2]:+.3f} z {d:+.3f} = 0, {len(result.plane_inliers)} points")
    for o in result.objects:
        scores = "" if o.scores is None else " ".join(f"{c} {s:.2f}" for c, s in zip(sg.CLASSES, o.scores))
        pose = "" if o.pose is None else f" at {np.round(o.pose.position, 3)}, size {np.round(o.pose.dimensions, 3)}"
        print(f"object {o.id}: {len(o.indices)} points, {o.cls} ({scores}){pose}, {len(o.grasps)} grasps")
    g = result.selected
    if g is None:
        print("no grasp can be reached")
    else:
        print(f"selected: a {g.type} grasp of object {result.selected_object.id} at {np.round(g.position, 3)}, "
              f"kappa {g.kappa:.3f}")
    print("timing (ms):", {k: round(v, 1) for k, v in result.timing.items()})


if __name__ == "__main__":
    main()
