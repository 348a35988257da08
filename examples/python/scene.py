#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""Load a table-top frame, run the Pipeline, print what it found and show it in 3-D (docs/python.md).

    PYTHONPATH=build/release/python python3 examples/python/scene.py FRAME.pcd [--arm ur5]
        [--ply scene.ply] [--show] [--png scene.png]

--ply writes the scene file (SceneResult.to_ply); --show opens it in Open3D's viewer; --png
renders it off screen with Open3D from the sensor's viewpoint (it needs a display: run it under
xvfb-run on a machine without one).
"""
import argparse

import numpy as np

import surfgrasp as sg


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("frame")
    ap.add_argument("--arm", default="jaco2", choices=["jaco2", "ur5"])
    ap.add_argument("--ply", help="write the scene in 3-D here")
    ap.add_argument("--show", action="store_true", help="open it in Open3D's viewer")
    ap.add_argument("--png", help="render it to this picture with Open3D")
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

    if args.ply or args.show or args.png:
        ply = args.ply or "surfgrasp_scene.ply"
        result.to_ply(ply)
        print("3-D scene:", ply)
        if args.show or args.png:
            show(ply, args.png, [o.centroid for o in result.objects])


def show(ply, png, centroids):
    """Open3D: the points as a cloud, the primitives, the table's patch and the grippers as a mesh,
    seen from the sensor (the origin, looking along +z, image y down)."""
    import open3d as o3d
    mesh = o3d.io.read_triangle_mesh(ply)
    mesh.compute_vertex_normals()
    cloud = o3d.io.read_point_cloud(ply)  # every vertex: the points, and the meshes' corners
    target = np.mean(centroids, axis=0) if len(centroids) else np.array([0.0, 0.0, 1.0])
    vis = o3d.visualization.Visualizer()
    vis.create_window("surfgrasp scene", width=1024, height=768, visible=png is None)
    vis.add_geometry(cloud)
    vis.add_geometry(mesh)
    opt = vis.get_render_option()
    opt.point_size = 2.0
    opt.mesh_show_back_face = True
    view = vis.get_view_control()
    view.set_lookat(target)
    view.set_front(-target / np.linalg.norm(target))  # towards the sensor
    view.set_up([0.0, -1.0, 0.0])
    view.set_zoom(0.22)
    if png:
        vis.poll_events()
        vis.update_renderer()
        vis.capture_screen_image(png, do_render=True)
        print("picture:", png)
    else:
        vis.run()
    vis.destroy_window()


if __name__ == "__main__":
    main()
