# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""Run classify, describe or scene over many files on dask.distributed (docs/python.md, "Batch").

    python3 -m surfgrasp.batch classify|describe|scene FILES... [--workers N] [--scheduler ADDR]

Each file is one task, run in a worker process by the surfgrasp package (no process per file).
The lines printed are the command line's, one per file in input order: the same JSON, key for key
and number for number (scene's timing_ms is the worker's own time). A file that cannot be read or
analysed gets a line with its "error", as `surfgrasp classify` gives one, and the run goes on; the
exit code is then 1. Without --scheduler a LocalCluster of --workers processes runs the tasks; with
it, the scheduler of an existing cluster (whose workers have surfgrasp importable) does.
"""
import argparse
import os
import sys

COMMANDS = ("classify", "describe", "scene")
CLASSES = ("box", "cylinder", "sphere")


def _dump(obj):
    """One JSON line, byte for byte as the CLI prints it (the CLI's own JSON writer)."""
    from surfgrasp import json_line
    return json_line(obj)


def _floats(a):
    return [float(v) for v in a]


def _points_in_metres(sg, path):
    """The file's points, or the CLI's error when they are clearly not in metres."""
    cloud = sg.read_cloud(path)
    units = sg.check_units(cloud.xyz)
    if units.status == "invalid_argument":
        mm = units.likely == "millimetres"
        raise ValueError(f"{path}: not in metres: the points' median distance from the origin is "
                         f"{units.median_range:.4g} (a scene in metres has at most {int(units.max_median_range)}); "
                         f"likely {units.likely}: --units {'mm' if mm else 'cm'} converts it (--units m takes it as it is)")
    return cloud


def _check_described(status, path):
    """The CLI's error when a cluster could not be described."""
    if status == "empty_input":
        raise ValueError(f"{path}: no finite points")
    if status != "ok":
        raise ValueError(f"{path}: descriptor: {status}")


def classify_line(sg, path, descriptor):
    pts = _points_in_metres(sg, path).xyz
    c = sg.classify(pts, descriptor=descriptor)
    _check_described(c.status, path)
    return {"file": path, "class": c.cls, "scores": dict(zip(sg.CLASSES, _floats(c.scores))),
            "descriptor": descriptor, "points": sg.valid_points(pts), "voxels": c.voxels}


def describe_line(sg, path, descriptor):
    pts = _points_in_metres(sg, path).xyz
    d = sg.describe(pts, descriptor=descriptor)
    _check_described(d.status, path)
    return {"file": path, "descriptor": descriptor, "bins": _floats(d.bins), "voxels": d.voxels,
            "points": sg.valid_points(pts), "settings": dict(d.settings)}


def _primitive(o):
    p = o.primitive
    j = {"type": o.cls, "inliers": o.inliers, "rms": o.rms}
    if o.cls == "sphere":
        j.update(center=_floats(p.center), radius=p.radius)
    elif o.cls == "cylinder":
        j.update(center=_floats(p.center), axis=_floats(p.axis), radius=p.radius, height=p.height)
    else:
        j.update(center=_floats(p.center), axes=[_floats(p.axes[:, k]) for k in range(3)], extents=_floats(p.extents))
    return j


def _grasp(g):
    return {"type": g.type, "position": _floats(g.position), "orientation": _floats(g.orientation),
            "approach": _floats(g.approach), "closing": _floats(g.closing), "width": g.width,
            "pregrasp": _floats(g.pregrasp), "kappa": g.kappa, "reachable": g.reachable,
            "collision_free": g.collision_free, "ik_solutions": g.ik_solutions,
            "base_position": _floats(g.base_position), "base_orientation": _floats(g.base_orientation)}


def _object(o):
    j = {"id": o.id, "points": len(o.indices), "centroid": _floats(o.centroid), "class": o.cls,
         "mlp_class": o.mlp_cls, "scores": None if o.scores is None else dict(zip(CLASSES, _floats(o.scores))),
         "veto": o.veto, "plausible": o.plausible, "confident": o.confident, "fit_status": o.fit_status,
         "primitive": None, "pose": None, "grasps": [_grasp(g) for g in o.grasps]}
    if o.fit_status == "ok":
        j["primitive"] = _primitive(o)
        j["pose"] = {"position": _floats(o.pose.position), "orientation": _floats(o.pose.orientation),
                     "dimensions": _floats(o.pose.dimensions)}
    return j


def scene_json(r, path, width, height):
    """The line `surfgrasp scene` prints for the result `r` of the file `path` (width x height)."""
    j = {"file": path, "organized": r.organized}
    if r.layout != "ok":
        j["warning"] = (f"{width}x{height}: the points do not sit on a pinhole grid of this width x height; "
                        "analysed as an unorganized cloud")
    j["plane"] = {"coefficients": [*_floats(r.plane.normal), r.plane.d], "inliers": len(r.plane_inliers),
                  "rms": r.plane_rms, "above": r.plane_above}
    j["objects"] = [_object(o) for o in r.objects]
    j["selected"] = None if r.selection is None else {"object": r.selection[0], "grasp": r.selection[1]}
    j["arm"] = r.arm
    j["camera_pose"] = {"position": _floats(r.camera_pose[:3, 3]), "orientation": _floats(r.camera_orientation),
                        "default": r.camera_pose_default}
    j["timing_ms"] = {**r.timing, "first_frame": True}
    return j


def scene_line(sg, path, arm):
    cloud = _points_in_metres(sg, path)
    r = sg.Pipeline(arm=arm).process(cloud)
    if r.status != "ok":
        raise ValueError(f"{path}: no supporting plane found ({r.status})")
    return scene_json(r, path, cloud.width, cloud.height)


def run_file(command, path, option):
    """One file's line (a dict), or its error line: what a worker runs."""
    import surfgrasp as sg
    try:
        if command == "classify":
            return classify_line(sg, path, option)
        if command == "describe":
            return describe_line(sg, path, option)
        return scene_line(sg, path, option)
    except (ValueError, OSError) as e:
        why = e.strerror if isinstance(e, OSError) and e.strerror else str(e)  # the reader's message
        if command == "classify":
            return {"file": path, "class": None, "scores": None, "error": why}
        return {"file": path, "error": why}


def _client(args):
    from distributed import Client, LocalCluster
    if args.scheduler:
        return Client(args.scheduler), None
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=40)
    return Client(cluster), cluster


def run(args, out=sys.stdout):
    """Print each file's line in input order as soon as it and those before it are done; a
    progress bar on stderr when it is a terminal. Returns how many files failed."""
    from distributed import as_completed
    option = {"classify": args.descriptor, "describe": args.descriptor, "scene": args.arm}[args.command]
    client, cluster = _client(args)
    try:
        futures = client.map(run_file, [args.command] * len(args.files), args.files,
                             [option] * len(args.files), pure=False)
        order = {f.key: k for k, f in enumerate(futures)}
        done, printed, failed = {}, 0, 0
        bar = _progress(len(futures))
        for f in as_completed(futures):
            done[order[f.key]] = f.result()
            bar.update(1)
            while printed in done:
                line = done.pop(printed)
                failed += "error" in line
                print(_dump(line), file=out, flush=True)
                printed += 1
        bar.close()
        return failed
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


class _NoBar:
    def update(self, n):
        pass

    def close(self):
        pass


def _progress(total):
    if not sys.stderr.isatty():
        return _NoBar()
    from tqdm import tqdm
    return tqdm(total=total, unit="file", file=sys.stderr)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m surfgrasp.batch", description=__doc__.splitlines()[0])
    ap.add_argument("command", choices=COMMANDS)
    ap.add_argument("files", nargs="+")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="LocalCluster processes (default: the cores)")
    ap.add_argument("--scheduler", help="address of an existing dask scheduler, e.g. tcp://10.0.0.5:8786")
    ap.add_argument("--descriptor", default="grsd", choices=["grsd", "gpcsd"], help="classify, describe")
    ap.add_argument("--arm", default="jaco2", choices=["jaco2", "ur5"], help="scene")
    args = ap.parse_args(argv)
    if args.workers < 1:
        ap.error("--workers: at least 1")
    return 1 if run(args) else 0


if __name__ == "__main__":
    sys.exit(main())
