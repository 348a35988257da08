#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""The command-line contract of docs/cli.md, end to end: JSON keys, CSV rows, exit codes."""
import csv
import json
import math
import os
import random
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from shared_data import SharedData  # noqa: E402

TOOL = sys.argv[1]
DATA = SharedData(sys.argv[2] if len(sys.argv) > 2 else "", sys.argv[3:])
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAILED:", what)


CLI_DOC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "docs", "cli.md")


def json_keys(value):
    """Every key of a JSON value, at any depth (into lists of objects too)."""
    if isinstance(value, dict):
        for k, v in value.items():
            yield k
            yield from json_keys(v)
    elif isinstance(value, list):
        for v in value:
            yield from json_keys(v)


def check_documented(output, command):
    """Each key `command` printed is named in docs/cli.md (as `key`): the contract lists it."""
    with open(CLI_DOC, encoding="utf-8") as f:
        doc = f.read()
    missing = sorted({k for k in json_keys(output) if f"`{k}`" not in doc})
    check(not missing, f"{command}: keys not in docs/cli.md: {missing}")


def run(*args):
    p = subprocess.run([TOOL, *args], capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


def write_pcd(path, pts):
    with open(path, "w") as f:
        f.write("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n")
        f.write(f"WIDTH {len(pts)}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {len(pts)}\nDATA ascii\n")
        for p in pts:
            f.write(" ".join("nan" if math.isnan(v) else repr(v) for v in p) + "\n")


def sphere(c, r, n, rng):
    out = []
    for _ in range(n):
        z = rng.uniform(-1, 1)
        phi = rng.uniform(0, 2 * math.pi)
        s = math.sqrt(1 - z * z)
        out.append((c[0] + r * s * math.cos(phi), c[1] + r * s * math.sin(phi), c[2] + r * z))
    return out


rng = random.Random(5)
with tempfile.TemporaryDirectory() as tmp:
    cloud = os.path.join(tmp, "two_spheres.pcd")
    pts = sphere((0, 0, 1), 0.05, 3000, rng) + sphere((0.2, 0, 1), 0.03, 1200, rng)
    pts.append((float("nan"),) * 3)
    write_pcd(cloud, pts)

    # features: keys, counts, CSV rows in input order with the NaN row kept.
    out_csv = os.path.join(tmp, "f.csv")
    rc, out, err = run("features", cloud, "--radius", "0.012", "--out", out_csv)
    check(rc == 0, f"features exits 0 (stderr: {err})")
    j = json.loads(out)
    for key in ("points", "normals", "rsd", "pc", "timing_ms"):
        check(key in j, f"features prints {key}")
    check_documented(j, "features")
    check(j["points"] == len(pts), "features counts every input point")
    check(set(j["rsd"]) >= {"r_min_median", "r_max_median"}, "rsd medians")
    check(set(j["pc"]) >= {"pc1_mean", "pc2_mean"}, "pc means")
    check(set(j["timing_ms"]) >= {"search_build", "normals", "rsd", "pc"}, "timing keys")
    # The big sphere dominates the medians: 4.91 and 5.03 cm measured.
    check(abs(j["rsd"]["r_min_median"] / 0.05 - 1) < 0.03, f"r_min median {j['rsd']['r_min_median']}")
    check(abs(j["rsd"]["r_max_median"] / 0.05 - 1) < 0.03, f"r_max median {j['rsd']['r_max_median']}")
    with open(out_csv) as f:
        rows = list(csv.reader(f))
    # Each sphere's points (about 45 neighbours in 1.2 cm): r_min and r_max within 1.3 % of its radius
    # at the median and 3.9 % for 95 % of them, measured; asserted at 2 % and 5 %.
    for first, count, radius in ((1, 3000, 0.05), (3001, 1200, 0.03)):
        for col in (7, 8):
            err = sorted(abs(float(r[col]) / radius - 1) for r in rows[first:first + count] if r[col] != "nan")
            med, p95 = err[len(err) // 2], err[int(0.95 * (len(err) - 1))]
            check(len(err) == count and med < 0.02 and p95 < 0.05,
                  f"sphere r={radius}: {rows[0][col]} median error {med:.4f}, p95 {p95:.4f} of {len(err)}")
    check(rows[0] == "x,y,z,nx,ny,nz,curvature,r_min,r_max,pc1,pc2".split(","), "CSV header")
    check(len(rows) == len(pts) + 1, "one CSV row per input point")
    check(all(v == "nan" for v in rows[-1]), "the NaN point is a NaN row")
    check(abs(float(rows[1][0]) - pts[0][0]) < 1e-6, "rows in input order")

    rc, out, err = run("features", cloud, "--rsd-method", "pcl", "--k", "20", "--pc-k", "15")
    check(rc == 0 and json.loads(out)["rsd"]["method"] == "pcl", "features --rsd-method pcl")

    # --threads: the per-point stages on two threads give the same JSON (but the times) and the
    # same CSV, byte for byte; a negative count is refused.
    out_csv2 = os.path.join(tmp, "f2.csv")
    rc, out2, err = run("features", cloud, "--radius", "0.012", "--out", out_csv2, "--threads", "2")
    j2 = json.loads(out2) if rc == 0 else {}
    check(rc == 0 and j2.get("threads") == 2, f"features --threads 2 runs on two threads ({err})")
    for d in (j, j2):
        d.pop("timing_ms", None)
        d.pop("threads", None)
    check(j == j2, "features --threads 2: the same summary")
    with open(out_csv, "rb") as a, open(out_csv2, "rb") as b:
        check(a.read() == b.read(), "features --threads 2: the same CSV, byte for byte")
    rc, out, err = run("features", cloud, "--threads", "-1")
    check(rc != 0 and "--threads" in err, "features: a negative thread count")

    # clusters: two spheres 12 cm apart at a 1 cm tolerance, largest first.
    rc, out, err = run("clusters", cloud, "--tolerance", "0.01")
    check(rc == 0, f"clusters exits 0 ({err})")
    check_documented(json.loads(out), "clusters")
    cl = json.loads(out)["clusters"]
    check([c["size"] for c in cl] == [3000, 1200], f"cluster sizes {[c['size'] for c in cl]}")
    check(cl[1]["indices"][0] == 3000 and cl[1]["indices"] == sorted(cl[1]["indices"]), "indices")
    rc, out, err = run("clusters", cloud, "--tolerance", "0.01", "--min-size", "2000")
    check(rc == 0 and len(json.loads(out)["clusters"]) == 1, "clusters --min-size")

    # Errors: non-zero exit, a message naming the file and the reason, nothing on stdout.
    missing = os.path.join(tmp, "missing.pcd")
    rc, out, err = run("features", missing)
    check(rc != 0 and "missing.pcd" in err and out == "", f"missing file: {err!r}")
    bad = os.path.join(tmp, "bad.pcd")
    with open(bad, "w") as f:
        f.write("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\n")
    rc, out, err = run("clusters", bad, "--tolerance", "0.1")
    check(rc != 0 and "bad.pcd" in err and out == "", f"truncated file: {err!r}")
    rc, out, err = run("features", cloud, "--viewpoint", "1,2")
    check(rc != 0 and "viewpoint" in err, "bad --viewpoint")
    rc, out, err = run("clusters", cloud)
    check(rc != 0, "clusters without --tolerance")

    # Real data, when present: milk.pcd is one cluster at 1 cm.
    milk = DATA.file("milk.pcd")
    if milk:
        rc, out, err = run("clusters", milk, "--tolerance", "0.01", "--min-size", "100")
        check(rc == 0 and json.loads(out)["clusters"][0]["size"] > 12000, "milk.pcd clusters")

    # render: one capture per named family, PCD files and truth.json.
    rdir = os.path.join(tmp, "render")
    rc, out, err = run("render", "--family", "carton", "--family", "ball", "--family", "can", "--count", "2",
                       "--seed", "3", "--out-dir", rdir)
    check(rc == 0 and json.loads(out)["captures"] == 6, f"render exits 0 with 6 captures ({err})")
    truth = json.load(open(os.path.join(rdir, "truth.json")))
    check(len(truth) == 6 and all(t["status"] == "ok" and os.path.exists(t["file"]) for t in truth), "render truth")
    check({t["class"] for t in truth} == {"box", "sphere", "cylinder"}, "render classes")
    rc, out, err = run("render", "--family", "teapot", "--out-dir", rdir)
    check(rc != 0 and "teapot" in err and "carton" in err, "render: unknown family names the choices")

    # describe: keys and bin counts, raw counts summing to 26 V + the diagonal.
    for desc, nbins in (("grsd", 21), ("gpcsd", 24)):
        rc, out, err = run("describe", truth[0]["file"], "--descriptor", desc)
        check(rc == 0, f"describe {desc} exits 0 ({err})")
        j = json.loads(out)
        check(j["descriptor"] == desc and len(j["bins"]) == nbins, f"describe {desc}: keys and size")
        check_documented(j, "describe")
        diag = sum(j["bins"][b] / 2 for b in (0, 6, 11, 15, 18))
        check(abs(sum(j["bins"][:21]) - (26 * j["voxels"] + diag)) < 1e-3, f"describe {desc}: bin sum")
    rc, out, err = run("describe", truth[0]["file"], "--voxel", "0.03", "--radius", "0.03", "--rsd-method", "pcl")
    check(rc == 0 and json.loads(out)["settings"]["rsd_method"] == "pcl", "describe with PCL's settings")
    rc, out, err = run("describe", os.path.join(tmp, "missing.pcd"))
    check(rc != 0 and "missing.pcd" in err and out == "", "describe: missing file")

    # classify: one JSON line per file, in order; a bad file is reported and the rest still run.
    files = [t["file"] for t in truth]
    rc, out, err = run("classify", *files)
    lines = [json.loads(l) for l in out.splitlines()]
    check(rc == 0 and [l["file"] for l in lines] == files, f"classify: one line per file ({err})")
    check(all(set(l) >= {"file", "class", "scores"} for l in lines), "classify keys")
    check_documented(lines, "classify")
    check(all(abs(sum(l["scores"].values()) - 1) < 1e-5 for l in lines), "classify: scores sum to 1")
    right = sum(l["class"] == t["class"] for l, t in zip(lines, truth))
    check(right >= 5, f"classify: {right}/6 simulated captures right")
    rc, out, err = run("classify", "--descriptor", "gpcsd", files[0], os.path.join(tmp, "missing.pcd"), files[1])
    got = [json.loads(l) for l in out.splitlines()]
    check(rc != 0 and len(got) == 3 and "missing.pcd" in err and got[1]["class"] is None and "error" in got[1]
          and got[2]["class"] is not None, "classify: bad file among good ones (its own line, class null, error)")

    # train: a small run (2 objects of each family, 2 views each) writes both models and is
    # deterministic, on one capture thread or two; classify takes the file.
    mdir = os.path.join(tmp, "models")
    rc, out, err = run("train", "--objects", "2", "--views", "2", "--threads", "1", "--out-dir", mdir,
                       "--report", os.path.join(tmp, "rep", "report.md"))
    j = json.loads(out) if rc == 0 else {}
    check(rc == 0 and set(j) >= {"grsd", "gpcsd", "samples"}, f"train exits 0 ({err})")
    check(err == "", "train is quiet when stderr is not a terminal")
    first = open(os.path.join(mdir, "grsd.txt")).read()
    check(os.path.exists(os.path.join(tmp, "rep", "confusion_gpcsd.png")), "train writes the confusion PNGs")
    rc, out, err = run("train", "--objects", "2", "--views", "2", "--threads", "2", "--descriptor", "grsd",
                       "--out-dir", mdir)
    check(rc == 0 and open(os.path.join(mdir, "grsd.txt")).read() == first,
          "train is deterministic, on any number of threads")
    rc, out, err = run("classify", "--model", os.path.join(mdir, "gpcsd.txt"), files[0])
    check(rc == 0 and json.loads(out)["descriptor"] == "gpcsd", "classify --model")
    rc, out, err = run("classify", "--model", os.path.join(mdir, "gpcsd.txt"), "--descriptor", "grsd", files[0])
    check(rc != 0 and "gpcsd.txt" in err, "classify: model and --descriptor disagree")
    bad_model = os.path.join(tmp, "bad_model.txt")
    open(bad_model, "w").write(first.replace("inputs 21", "inputs 20"))
    rc, out, err = run("classify", "--model", bad_model, files[0])
    check(rc != 0 and "bad_model.txt" in err and "inputs 20" in err, f"classify: malformed model ({err!r})")

    # fit: a sphere on the rendered ball, a cylinder on the rendered can, a plane; keys and bounds.
    ball = next(t for t in truth if t["family"] == "ball")
    rc, out, err = run("fit", ball["file"], "--model", "sphere", "--radius-limits", "0.02,0.2")
    j = json.loads(out) if rc == 0 else {}
    check(rc == 0 and set(j) >= {"model", "coefficients", "center", "radius", "inliers", "rms"}, f"fit sphere ({err})")
    if rc == 0:
        d = math.dist(j["center"], ball["object_position"])
        check(d < 0.01, f"fit sphere: centre {d * 1000:.1f} mm from the truth")
        check(0.02 <= j["radius"] <= 0.2 and len(j["coefficients"]) == 4, "fit sphere: radius within limits")
    check_documented(j, "fit sphere")
    can = next(t for t in truth if t["family"] == "can")
    rc, out, err = run("fit", can["file"], "--model", "cylinder")
    j = json.loads(out) if rc == 0 else {}
    check_documented(j, "fit cylinder")
    check(rc == 0 and set(j) >= {"center", "axis", "radius", "height"} and len(j.get("coefficients", [])) == 7,
          f"fit cylinder ({err})")
    if rc == 0:
        check(0.03 < j["radius"] < 0.045, f"fit cylinder: can radius {j['radius']}")
    rc, out, err = run("fit", cloud, "--model", "plane", "--threshold", "0.002")
    check(rc == 0 and len(json.loads(out)["coefficients"]) == 4, f"fit plane ({err})")
    rc, out, err = run("fit", cloud, "--model", "cone")
    check(rc != 0, "fit: unknown model")
    rc, out, err = run("fit", cloud, "--model", "sphere", "--radius-limits", "0.2,0.1")
    check(rc != 0 and "radius-limits" in err, "fit: bad radius limits")

    # fit --model box: the milk carton (no support given: its largest face stands in).
    if milk:
        rc, out, err = run("fit", milk, "--model", "box")
        j = json.loads(out) if rc == 0 else {}
        check(rc == 0 and set(j) >= {"center", "axes", "extents", "orientation", "faces_seen", "inliers", "rms"},
              f"fit box ({err})")
        if rc == 0:
            e = sorted(j["extents"])
            check(0.07 < e[0] < 0.12 and 0.07 < e[1] < 0.12 and 0.2 < e[2] < 0.28, f"fit box: carton sides {e}")
    rc, out, err = run("fit", cloud, "--model", "box", "--plane", "0,0,1")
    check(rc != 0 and "--plane" in err, "fit box: a malformed --plane")

    # render --scene and scene: simulated table tops with truth; every object found, classes right.
    sdir = os.path.join(tmp, "scenes")
    rc, out, err = run("render", "--scene", "--count", "2", "--seed", "3", "--out-dir", sdir)
    check(rc == 0 and json.loads(out)["scenes"] == 2, f"render --scene ({err})")
    struth = json.load(open(os.path.join(sdir, "truth.json"))) if rc == 0 else []
    # --artefacts: the same scenes with the real sensor's artefacts: other frames, still analysed.
    adir = os.path.join(tmp, "scenes_artefacts")
    rc, out, err = run("render", "--scene", "--count", "1", "--seed", "3", "--artefacts", "--out-dir", adir)
    check(rc == 0, f"render --scene --artefacts ({err})")
    if rc == 0 and struth:
        with open(struth[0]["file"], "rb") as a, open(os.path.join(adir, os.path.basename(struth[0]["file"])), "rb") as b:
            check(a.read() != b.read(), "render --artefacts changes the frame")
        rc, out, err = run("scene", os.path.join(adir, os.path.basename(struth[0]["file"])))
        check(rc == 0 and len(json.loads(out)["objects"]) >= 3, f"scene on a frame with artefacts ({err})")
    for t in struth:
        check(set(t) >= {"file", "camera_in_world", "plane", "objects"}, "scene truth keys")
        png = os.path.join(tmp, "scene.png")
        rc, out, err = run("scene", t["file"], "--png", png)
        j = json.loads(out) if rc == 0 else {}
        check(rc == 0 and set(j) >= {"plane", "objects", "selected", "timing_ms"}, f"scene exits 0 ({err})")
        if rc != 0:
            continue
        check_documented(j, "scene")
        check(set(j["timing_ms"]) >= {"support_plane", "clusters", "features", "classify", "fit", "total"},
              "scene timing keys")
        check(os.path.getsize(png) > 1000, "scene --png writes a picture")
        n = j["plane"]["coefficients"]
        check(sum(a * b for a, b in zip(n[:3], t["plane"][:3])) > 0.999 and abs(n[3] - t["plane"][3]) < 0.005,
              "scene: the table plane")
        seen = [o for o in t["objects"] if o["visible_points"] >= 1000]
        for o in seen:
            near = [ob for ob in j["objects"] if ob["primitive"] and math.dist(ob["pose"]["position"], o["center"]) < 0.01]
            check(len(near) == 1, f"scene: the {o['family']} found once")
            if len(near) == 1:
                ob = near[0]
                check(ob["class"] == o["class"], f"scene: the {o['family']} is a {o['class']}, not {ob['class']}")
                check(set(ob) >= {"id", "points", "centroid", "class", "scores", "primitive", "pose", "grasps"},
                      "scene object keys")
                keys = {"sphere": {"center", "radius"}, "cylinder": {"center", "axis", "radius", "height"},
                        "box": {"center", "axes", "extents"}}[ob["class"]]
                check(set(ob["primitive"]) >= keys | {"type"}, f"scene: {ob['class']} primitive keys")
                # An object wider than the gripper opens (15 cm, less 2 cm clearance) every way has none.
                narrowest = min(o["dimensions"][:2]) if o["class"] == "box" else 2 * o.get("radius", 0)
                if o["class"] != "cylinder" and narrowest + 0.02 > 0.15:
                    continue
                check(len(ob["grasps"]) > 0, f"scene: the {o['family']} has grasps")
                for g in ob["grasps"]:
                    check(set(g) >= {"type", "position", "orientation", "approach", "width", "kappa", "reachable",
                                     "collision_free", "base_position", "base_orientation"}, "grasp keys")
                    check(g["type"] in ("top", "side", "pinch") and len(g["orientation"]) == 4, "grasp type, quaternion")
                    check(0.0 <= g["kappa"] <= 1.0, "grasp kappa in [0, 1]")
                free = [g for g in ob["grasps"] if g["collision_free"]]
                check(len(free) > 0 and ob["grasps"][0]["collision_free"], f"scene: the {o['family']} has a free grasp first")
                ks = [g["kappa"] for g in free]
                check(ks == sorted(ks, reverse=True), "grasps ranked best first")
        check(j["selected"] is not None and set(j["selected"]) == {"object", "grasp"}, "scene: a grasp is selected")
        if j["selected"]:
            sel = next(ob for ob in j["objects"] if ob["id"] == j["selected"]["object"])
            g = sel["grasps"][j["selected"]["grasp"]]
            check(g["collision_free"] and g["reachable"], "scene: the selected grasp is reachable and free")
        rc, out, err = run("scene", t["file"], "--arm", "ur5", "--camera-pose", "0,0,1,1,0,0,0")
        check(rc == 0 and json.loads(out)["arm"] == "ur5" and not json.loads(out)["camera_pose"]["default"],
              f"scene --arm ur5 --camera-pose ({err})")
    if struth:
        rc, out, err = run("scene", struth[0]["file"], "--camera-pose", "0,0,1,0,0,0,0")
        check(rc != 0 and "--camera-pose" in err, "scene: a zero quaternion")
        rc, out, err = run("scene", struth[0]["file"], "--camera-pose", "0,0,1")
        check(rc != 0 and "--camera-pose" in err, "scene: a short camera pose")
        # The strided normals: the same objects and classes on this frame; a stride of 0 refused.
        rc, out, err = run("scene", struth[0]["file"])
        rc2, out2, err2 = run("scene", struth[0]["file"], "--normal-stride", "2")
        check(rc == 0 and rc2 == 0 and [o["class"] for o in json.loads(out)["objects"]] ==
              [o["class"] for o in json.loads(out2)["objects"]], f"scene --normal-stride 2 ({err2})")
        rc, out, err = run("scene", struth[0]["file"], "--normal-stride", "0")
        check(rc != 0 and "--normal-stride" in err, "scene: a stride of 0")
        # --threads: each object's normals on two threads, the same scene (but the times).
        rc, out, err = run("scene", struth[0]["file"])
        rc2, out2, err2 = run("scene", struth[0]["file"], "--threads", "2")
        a, b = json.loads(out) if rc == 0 else {}, json.loads(out2) if rc2 == 0 else {}
        for d in (a, b):
            d.pop("timing_ms", None)
        check(rc2 == 0 and a == b, f"scene --threads 2: the same objects, fits and grasps ({err2})")
    # intent: a trajectory that heads for the selected grasp ends on it, one line per row.
    if struth:
        rc, out, err = run("scene", struth[0]["file"])
        j = json.loads(out) if rc == 0 else {}
        if j.get("selected"):
            sel = j["selected"]
            g = next(o for o in j["objects"] if o["id"] == sel["object"])["grasps"][sel["grasp"]]
            start = [g["position"][0] + 0.25, g["position"][1] - 0.3, g["position"][2] - 0.1]
            traj = os.path.join(tmp, "traj.csv")
            with open(traj, "w") as f:
                f.write("t,x,y,z,qw,qx,qy,qz\n")
                for k in range(41):
                    t = k / 40
                    p = [start[i] + t * (g["position"][i] - start[i]) for i in range(3)]
                    f.write(",".join(str(v) for v in [t] + p + g["orientation"]) + "\n")
            rc, out, err = run("intent", struth[0]["file"], "--trajectory", traj)
            lines = [json.loads(l) for l in out.splitlines()] if rc == 0 else []
            check(rc == 0 and len(lines) == 41, f"intent: one line per pose ({err})")
            check(all(set(l) >= {"t", "object", "grasp", "confidence"} for l in lines), "intent keys")
            if lines:
                check(lines[-1]["object"] == sel["object"] and lines[-1]["grasp"] == sel["grasp"],
                      "intent: the operator's goal is found")
                check(lines[-1]["confidence"] > 0.5, f"intent: confident at the end ({lines[-1]['confidence']:.2f})")
            bad = os.path.join(tmp, "bad_traj.csv")
            open(bad, "w").write("t,x,y,z,qw,qx,qy,qz\n0,0,0,0.5,1,0,0,0\n0.1,0,0,0.5,1,0\n")
            rc, out, err = run("intent", struth[0]["file"], "--trajectory", bad)
            check(rc != 0 and "bad_traj.csv:3" in err and out == "", f"intent: a malformed row ({err.strip()})")
    rc, out, err = run("scene", os.path.join(tmp, "missing.pcd"))
    check(rc != 0 and "missing.pcd" in err and out == "", "scene: missing file")
    rc, out, err = run("render", "--scene", "--family", "teapot", "--out-dir", sdir)
    check(rc != 0 and "teapot" in err, "render --scene: unknown family")

    # demo: the built-in scene end to end; a summary naming every stage, the selection, a picture.
    png = os.path.join(tmp, "demo.png")
    rc, out, err = run("demo", "--png", png)
    check(rc == 0, f"demo exits 0 ({err})")
    for word in ("table:", "objects", "truth:", "grasps:", "selected for the jaco2", "support plane", "picture:"):
        check(word in out, f"demo prints '{word}'")
    check(out.count("centre off by") >= 3, "demo: its objects matched to the truth")
    with open(png, "rb") as f:
        check(f.read(8) == b"\x89PNG\r\n\x1a\n", "demo writes a PNG")
    rc, out, err = run("demo", "--png", "", "--arm", "ur5", "--seed", "3")
    check(rc == 0 and "selected for the ur5" in out and "picture:" not in out, f"demo --png '' --arm ur5 ({err})")
    rc, out, err = run("demo", "--arm", "kuka")
    check(rc != 0, "demo: unknown arm rejected")
    # --threads: the same summary but the stage times.
    rc, out1, err = run("demo", "--png", "")
    rc2, out2, err2 = run("demo", "--png", "", "--threads", "2")
    timeless = lambda text: [l for l in text.splitlines() if not l.startswith("time (ms")]
    check(rc == 0 and rc2 == 0 and timeless(out1) == timeless(out2), f"demo --threads 2: the same summary ({err2})")

    if milk:
        rc, out, err = run("classify", milk, "--descriptor", "grsd")
        check(rc == 0 and json.loads(out)["class"] == "box", "milk.pcd is a box (GRSD)")
        rc, out, err = run("classify", milk, "--descriptor", "gpcsd")
        check(rc == 0 and json.loads(out)["class"] == "box", "milk.pcd is a box (GPCSD)")

DATA.exit(failures)
