#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""The command line on hostile input (issue 28): it never aborts, a batch goes on past a bad file,
file names need not be UTF-8, an output that is the input is refused, every write is checked, and
options are finite and in range. Needs ../shared/data's milk frame: without it the script reports
skipped (support/shared_data.py), or fails with --require-data."""
import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from shared_data import SharedData  # noqa: E402

TOOL = sys.argv[1]
DATA = SharedData(sys.argv[2], sys.argv[3:])
# --sanitized: a sanitizer build, several times slower: the time limit that tells O(n) from
# O(n^2) on many copies of one point is the release build's to check; here only the answers.
SANITIZED = "--sanitized" in sys.argv[3:]
MILK = DATA.file("milk_cartoon_all_small_clorox.pcd")
if MILK is None:
    DATA.exit([])  # every part below reads the milk frame
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAILED:", what)


def utf8(b):
    """stdout as text: JSON is UTF-8, so bytes that are not fail the checks that read them."""
    try:
        return b.decode("utf-8")
    except UnicodeDecodeError:
        return "<not UTF-8>"


def run(*args, stdout=subprocess.PIPE):
    p = subprocess.run([TOOL, *args], stdout=stdout, stderr=subprocess.PIPE, timeout=600)
    out = utf8(p.stdout) if p.stdout is not None else ""
    return p.returncode, out, p.stderr.decode("utf-8", "replace")


def aborted(rc):
    return rc < 0 or rc >= 128  # killed by a signal (abort is -6 or 134)


def load(text):
    """The JSON object of `text`, or {} when it is not one (an aborted command's output)."""
    try:
        v = json.loads(text)
        return v if isinstance(v, dict) else {}
    except ValueError:
        return {}


def lines(out):
    return [load(l) for l in out.splitlines() if l.strip()]


def json_file(path):
    try:
        with open(path, "rb") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def write_pcd(path, pts, width=None, height=1):
    with open(path, "w") as f:
        w = width if width is not None else len(pts)
        f.write("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n")
        f.write(f"WIDTH {w}\nHEIGHT {height}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {len(pts)}\nDATA ascii\n")
        for p in pts:
            f.write(" ".join("nan" if math.isnan(v) else repr(v) for v in p) + "\n")


def sphere_cloud(n=1500, r=0.04, c=(0.05, -0.02, 0.9)):
    pts = []
    for i in range(n):
        z = 1 - 2 * (i + 0.5) / n
        t = math.pi * (1 + 5 ** 0.5) * i
        s = math.sqrt(1 - z * z)
        if c[2] + r * z > c[2]:  # the half the camera sees
            continue
        pts.append((c[0] + r * s * math.cos(t), c[1] + r * s * math.sin(t), c[2] + r * z))
    return pts


tmp = tempfile.mkdtemp(prefix="surfgrasp_hostile_")
try:
    good = os.path.join(tmp, "ball.pcd")
    write_pcd(good, sphere_cloud())

    # 2. A file name that is not UTF-8: every command goes on and prints valid JSON.
    bad_name = os.path.join(tmp.encode(), b"ball_\xff\xfe.pcd")
    shutil.copyfile(good, bad_name)
    p = subprocess.run([TOOL.encode(), b"classify", good.encode(), bad_name, good.encode()], capture_output=True,
                       timeout=300)
    check(not aborted(p.returncode) and p.returncode == 0, f"classify with a non-UTF-8 name: rc {p.returncode}")
    got = lines(utf8(p.stdout))
    check(len(got) == 3, f"classify with a non-UTF-8 name: {len(got)} lines, expected 3")
    check(len(got) == 3 and "\ufffd" in got[1].get("file", "") and got[1].get("class") is not None,
          "the non-UTF-8 name is escaped (U+FFFD) and the file classified")
    p = subprocess.run([TOOL.encode(), b"describe", bad_name], capture_output=True, timeout=300)
    check(p.returncode == 0 and len(lines(utf8(p.stdout))) == 1, f"describe, non-UTF-8 name: rc {p.returncode}")
    outdir = os.path.join(tmp.encode(), b"renders_\xff")
    truth = os.path.join(outdir, b"truth.json")
    p = subprocess.run([TOOL.encode(), b"render", b"--family", b"can", b"--out-dir", outdir], capture_output=True,
                       timeout=300)
    check(p.returncode == 0, f"render into a non-UTF-8 folder: rc {p.returncode}")
    check(isinstance(json_file(truth), list) and len(json_file(truth)) == 1, "render's truth.json is whole")

    # 2, 4. A batch goes on past a bad file and reports it in that file's own line.
    missing = os.path.join(tmp, "missing.pcd")
    claims = os.path.join(tmp, "claims.pcd")
    with open(claims, "wb") as f:  # 3 MB of LZF literals that claim 20 M points (240 MB)
        block = (bytes([31]) + b"\x7f" * 32) * 90000
        f.write(b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 20000000\nHEIGHT 1\n"
                b"VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 20000000\nDATA binary_compressed\n")
        f.write(len(block).to_bytes(4, "little") + (20000000 * 12).to_bytes(4, "little") + block)
    rc, out, err = run("classify", good, missing, claims, good)
    got = lines(out)
    check(rc == 1 and not aborted(rc), f"classify batch with bad files: rc {rc}")
    check([g.get("file") for g in got] == [good, missing, claims, good], "one line per file, in order")
    check(len(got) == 4 and got[1].get("class") is None and "cannot open" in got[1].get("error", ""), "the missing file's line")
    check(len(got) == 4 and got[2].get("class") is None and "bad LZF block" in got[2].get("error", ""), "the lying file's line")
    check(len(got) == 4 and got[3].get("class") == got[0].get("class"), "the file after them is classified")

    # 6. An output that is the input is refused before anything is written.
    victim = os.path.join(tmp, "victim.pcd")
    shutil.copyfile(good, victim)
    before = digest(victim)
    rc, out, err = run("features", victim, "--out", victim)
    check(rc != 0 and "refusing to overwrite" in err, f"features --out onto its input: rc {rc}, {err.strip()}")
    link = os.path.join(tmp, "alias.csv")
    os.link(victim, link)
    rc, out, err = run("features", victim, "--out", link)
    check(rc != 0 and "refusing" in err, "features --out onto a hard link of its input")
    rc, out, err = run("scene", victim, "--png", victim)
    check(rc != 0 and "refusing" in err, f"scene --png onto its input: rc {rc}")
    check(digest(victim) == before, "the input is unchanged")

    # 7. Every write is checked: a full device fails the command.
    if os.path.exists("/dev/full"):
        rc, out, err = run("features", good, "--out", "/dev/full")
        check(rc != 0 and "write failed" in err, f"features --out /dev/full: rc {rc}")
        rc, out, err = run("scene", MILK, "--png", "/dev/full")
        check(rc != 0 and "/dev/full" in err, f"scene --png /dev/full: rc {rc}")
        for args in (["classify", good], ["scene", MILK], ["demo", "--png", ""], ["describe", good]):
            with open("/dev/full", "w") as full:
                p = subprocess.run([TOOL, *args], stdout=full, stderr=subprocess.PIPE, timeout=600)
            check(p.returncode != 0 and b"stdout" in p.stderr, f"{args[0]} > /dev/full: rc {p.returncode}")

    # 10. Options: finite, in range, named.
    for args, name in ((["features", good, "--radius", "nan"], "--radius"),
                       (["scene", MILK, "--tolerance", "nan"], "--tolerance"),
                       (["render", "--distance", "nan", "--out-dir", tmp], "--distance"),
                       (["describe", good, "--voxel", "inf"], "--voxel"),
                       (["scene", MILK, "--seed", "-1"], "--seed"),
                       (["fit", good, "--model", "sphere", "--threshold", "-nan"], "--threshold")):
        rc, out, err = run(*args)
        check(rc != 0 and not aborted(rc) and name in err, f"{' '.join(args[:1] + args[2:])}: rc {rc}, {err.strip()}")
    rc, out, err = run("scene", MILK, "--camera-pose", "0,0,0,1e200,0,0,0")
    check(rc == 0, f"a quaternion of 1e200 is the identity scaled, not an error: rc {rc}")
    rc, out2, err = run("scene", MILK, "--camera-pose", "0,0,0,1,0,0,0")
    if rc == 0 and out:
        a, b = load(out), load(out2)
        check(a.get("camera_pose") == b.get("camera_pose"), "1e200,0,0,0 is 1,0,0,0")
    rc, out, err = run("scene", MILK, "--camera-pose", "0,0,0,1e200,1e200,0,0")
    check(rc == 0 and abs(load(out).get("camera_pose", {}).get("orientation", [0])[0] - math.sqrt(0.5)) < 1e-9 if rc == 0 else False,
          f"1e200,1e200,0,0 is a 90 degree turn, not the identity: rc {rc}")
    rc, out, err = run("scene", MILK, "--camera-pose", "0,0,0,0,0,0,0")
    check(rc != 0 and "zero" in err, "a zero quaternion is refused")

    # 10. A model whose weights overflow: no scores, no class, no grasp on what it could not class.
    model = os.path.join(tmp, "huge.txt")
    src = open(os.path.join(os.path.dirname(__file__), "..", "..", "models", "grsd.txt")).read().splitlines()
    outl, in_w2 = [], False
    for line in src:
        if line.startswith("w2"):
            in_w2 = True
        elif in_w2 and line.startswith(" "):
            line = " " + " ".join("3e38" for _ in line.split())
        elif line.startswith("b2"):
            in_w2 = False
            line = "b2 " + " ".join("3e38" for _ in line.split()[1:])
        outl.append(line)
    open(model, "w").write("\n".join(outl) + "\n")
    rc, out, err = run("scene", MILK, "--model", model)
    check(rc == 0, f"scene with an overflowing model: rc {rc}, {err.strip()}")
    if rc == 0:
        s = load(out)
        unclassed = [o for o in s.get("objects", []) if o.get("scores") is None]
        check(len(unclassed) > 0, "some objects' scores overflow")
        check(all(o["class"] is None and not o["grasps"] for o in unclassed), "they get no class and no grasp")
        sel = s.get("selected")
        check(sel is None or all(o["id"] != sel["object"] for o in unclassed), "none of them is selected")

    # 3. intent with a pose beyond ~1e154: every line names a real object or null.
    rc, out, err = run("scene", MILK)
    ids = {o["id"] for o in load(out).get("objects", [])} if rc == 0 else set()
    traj = os.path.join(tmp, "far.csv")
    with open(traj, "w") as f:
        f.write("t,x,y,z,qw,qx,qy,qz\n0,1e155,1e155,1e155,1,0,0,0\n0.1,0.0,0.0,0.8,1,0,0,0\n0.2,1e300,-1e300,1e300,1,0,0,0\n")
    rc, out, err = run("intent", MILK, "--trajectory", traj)
    check(rc == 0 and not aborted(rc), f"intent with far poses: rc {rc}, {err.strip()}")
    for l in lines(out):
        check(l.get("object") is None or l.get("object") in ids, f"intent object {l.get('object')} is a real id or null")
        near = l.get("nearest", {}).get("object")
        check(near is None or near in ids, f"intent nearest {near} is a real id or null")

    # 1. No return as (0, 0, 0): the milk frame with its NaN pixels zeroed gives the same scene.
    # Only the CSV's x, y, z are read, so the features are made as cheap as the command allows
    # (3 s under ASan where the default radii took 78 s).
    csvp = os.path.join(tmp, "milk.csv")
    rc, out, err = run("features", MILK, "--k", "3", "--rsd-radius", "0.001", "--pc-k", "3", "--out", csvp)
    check(rc == 0, f"features on milk: rc {rc}")
    pts = []
    with open(csvp) as f:
        next(f)
        for row in f:
            x, y, z = (float(v) for v in row.split(",")[:3])
            pts.append((0.0, 0.0, 0.0) if math.isnan(x) else (x, y, z))
    zeros = os.path.join(tmp, "milk_zeros.pcd")
    write_pcd(zeros, pts, 640, 480)
    rc1, out1, _ = run("scene", MILK)
    rc2, out2, err2 = run("scene", zeros)
    check(rc1 == 0 and rc2 == 0, f"scene on the zeroed frame: rc {rc2}, {err2.strip()}")
    if rc1 == 0 and rc2 == 0:
        a, b = load(out1), load(out2)
        pa, pb = a.get("plane", {}).get("inliers"), b.get("plane", {}).get("inliers")
        oa, ob = a.get("objects", []), b.get("objects", [])
        check(pa == pb, f"plane inliers {pb} == {pa}")
        check(len(oa) == len(ob) and len(ob) >= 5, f"{len(ob)} objects")
        check([o["class"] for o in oa] == [o["class"] for o in ob], "the same classes")
        check(b.get("selected") is not None, "a grasp is selected")

    # 5. 200 000 copies of one point: bounded work per point. O(n^2) took > 20 s for 100 000 (and
    # four times that for these); the bound gives a few seconds, so a minute fails only a
    # quadratic search.
    dup = os.path.join(tmp, "copies.pcd")
    n = 20000 if SANITIZED else 200000
    with open(dup, "w") as f:
        f.write("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n")
        f.write(f"WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA ascii\n")
        f.write("0.1 0.2 1\n" * n)
    for args in (["features", dup], ["classify", dup], ["describe", dup]):
        try:
            p = subprocess.run([TOOL, *args], capture_output=True, timeout=600 if SANITIZED else 60)
            rc, err = p.returncode, p.stderr.decode()
        except subprocess.TimeoutExpired:
            rc, err = None, "timed out"
        check(rc is not None and not aborted(rc), f"{args[0]} on {n} copies of one point: {err.strip()[:200]}")
        if args[0] != "features":
            check(rc == 1 and "degenerate" in err, f"{args[0]} on copies: a degenerate cluster, no class ({err.strip()[:120]})")

    # 9. Units: the frame in millimetres is refused with the likely unit, and --units mm converts it.
    mmf = os.path.join(tmp, "milk_mm.pcd")
    write_pcd(mmf, [(x * 1000, y * 1000, z * 1000) if (x, y, z) != (0.0, 0.0, 0.0) else (math.nan,) * 3
                    for (x, y, z) in pts], 640, 480)
    rc, out, err = run("scene", mmf)
    check(rc != 0 and "millimetres" in err and "--units mm" in err, f"scene in millimetres is refused: {err.strip()}")
    rc, out, err = run("scene", mmf, "--units", "mm")
    check(rc == 0 and len(load(out).get("objects", [])) == len(load(out1).get("objects", [])),
          f"scene --units mm finds the frame's objects: rc {rc}")
    rc, out, err = run("classify", good, "--units", "m")
    check(rc == 0, "--units m takes a cloud as it is")

    # 9. Layout: a wrong width x height is analysed as unorganized, and said so.
    swapped = os.path.join(tmp, "milk_480x640.pcd")
    write_pcd(swapped, pts, 480, 640)
    rc, out, err = run("scene", swapped)
    check(rc == 0, f"scene on a transposed frame: rc {rc}")
    if rc == 0 and rc1 == 0:
        s = load(out)
        check(s.get("organized") is False and "pinhole grid" in s.get("warning", ""), "organized false, with a warning")
        check(len(s.get("objects", [])) >= 5, f"the transposed frame's objects are found: {len(s.get('objects', []))}")
        check(load(out1).get("organized") is True and "warning" not in load(out1), "the real frame is organized")
finally:
    shutil.rmtree(tmp, ignore_errors=True)

DATA.exit(failures)
