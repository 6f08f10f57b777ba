#!/usr/bin/python3
"""A point-cloud map of a world, surveyed as a robot would: the 3D lidar
scans of simulated runs (`incline simulate` run folders) placed at their
ground-truth poses and written as one binary PCD, which `incline map build
--input` reads like any other point cloud. The survey's noise is the
simulated lidar's (its range noise), its coverage what the routes saw.

    bench/survey/survey_cloud.py OUT.pcd RUN [RUN ...] [--every N] [--max-range M]
"""

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np


def quaternion_matrix(qx, qy, qz, qw):
    """The rotation matrix of a unit quaternion."""
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if not n > 0.0:
        raise ValueError("a ground-truth quaternion of zero length")
    x, y, z, w = qx / n, qy / n, qz / n, qw / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def rpy_matrix(roll, pitch, yaw):
    """R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def read_truth(path):
    """t and the 7 pose numbers of each line of a TUM file."""
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            rows.append([float(v) for v in line.split()])
    truth = np.array(rows)
    if truth.ndim != 2 or truth.shape[1] != 8 or len(truth) < 2:
        raise ValueError(f"{path}: expected lines of 't x y z qx qy qz qw'")
    return truth


def read_extrinsics(run_yaml):
    """The extrinsic of each point-cloud sensor named in run.yaml (the
    simulator's own layout: one `extrinsic: {x: .., ...}` line per sensor)."""
    sensors = {}
    name = kind = None
    for line in run_yaml.read_text().splitlines():
        s = line.strip()
        if s.startswith("- name:"):
            name = s.split(":", 1)[1].strip()
        elif s.startswith("type:"):
            kind = s.split(":", 1)[1].strip()
        elif s.startswith("extrinsic:") and name is not None:
            body = s.split("{", 1)[1].rsplit("}", 1)[0]
            e = {k.strip(): float(v) for k, v in (kv.split(":") for kv in body.split(","))}
            if kind == "pointcloud":
                sensors[name] = e
    return sensors


def survey(run, every, max_range):
    """The world-frame points of one run's point-cloud scans."""
    run = Path(run)
    truth = read_truth(run / "ground_truth.tum")
    sensors = read_extrinsics(run / "run.yaml")
    if not sensors:
        raise ValueError(f"{run}: no pointcloud sensor in run.yaml")
    out = []
    with open(run / "scans.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["sensor"] in sensors]
    for r in rows[::every]:
        t = float(r["t"])
        i = int(np.clip(np.searchsorted(truth[:, 0], t), 0, len(truth) - 1))
        if i > 0 and abs(truth[i - 1, 0] - t) < abs(truth[i, 0] - t):
            i -= 1
        _, x, y, z, qx, qy, qz, qw = truth[i]
        e = sensors[r["sensor"]]
        body = quaternion_matrix(qx, qy, qz, qw)
        mount = rpy_matrix(e["roll"], e["pitch"], e["yaw"])
        xyzi = np.fromfile(run / r["file"], dtype="<f4").reshape(-1, 4)
        p = xyzi[:, :3].astype(np.float64)
        p = p[np.isfinite(p).all(axis=1)]
        if max_range > 0:
            p = p[np.linalg.norm(p, axis=1) <= max_range]
        p = p @ mount.T + np.array([e["x"], e["y"], e["z"]])
        p = p @ body.T + np.array([x, y, z])
        out.append(p.astype(np.float32))
    return np.concatenate(out) if out else np.zeros((0, 3), np.float32)


def write_pcd(path, points):
    with open(path, "wb") as f:
        n = len(points)
        f.write((
            "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
            f"WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA binary\n"
        ).encode())
        f.write(np.ascontiguousarray(points, dtype="<f4").tobytes())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", help="the PCD to write")
    ap.add_argument("runs", nargs="+", help="run folders written by `incline simulate`")
    ap.add_argument("--every", type=int, default=1, help="use every Nth scan")
    ap.add_argument("--max-range", type=float, default=0.0,
                    help="leave out returns beyond this range, m (0: keep all)")
    a = ap.parse_args()
    if a.every < 1:
        sys.exit("--every must be >= 1")
    clouds = []
    for run in a.runs:
        try:
            clouds.append(survey(run, a.every, a.max_range))
        except (OSError, ValueError, KeyError) as e:
            sys.exit(f"{run}: {e}")
        print(f"{run}: {len(clouds[-1])} points", file=sys.stderr)
    points = np.concatenate(clouds)
    if len(points) == 0:
        sys.exit("no points: the runs hold no point-cloud returns")
    write_pcd(a.out, points)
    print(f"wrote {a.out}: {len(points)} points", file=sys.stderr)


if __name__ == "__main__":
    main()
