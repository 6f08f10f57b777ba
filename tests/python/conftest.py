"""Shared helpers of the Python tests: the CLI, the shared data, small scenes."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

CLI = os.environ.get("INCLINE_CLI", "")
SHARED = pathlib.Path(os.environ.get("INCLINE_SHARED_DATA_DIR", "/nonexistent"))
SOURCE = pathlib.Path(os.environ.get("INCLINE_SOURCE_DIR", pathlib.Path(__file__).parents[2]))


def run_cli(*args):
    """Runs the incline CLI; returns the completed process (never raises)."""
    if not CLI:
        pytest.skip("the incline CLI was not built (INCLINE_BUILD_CLI=OFF)")
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, timeout=600)


def cli_json(tmp_path, *args):
    """Runs the CLI with --json and returns what it wrote."""
    out = tmp_path / "cli.json"
    done = run_cli(*args, "--json", out)
    assert done.returncode == 0, done.stderr
    return json.loads(out.read_text())


def shared_map(name):
    path = SHARED / "maps" / f"{name}.yaml"
    if not path.exists():
        pytest.skip(f"shared data absent: {path} (the tests that need it skip)")
    return path


def box_points(lo, hi, spacing=0.05):
    """Points filling the box [lo, hi) on a grid (cell centres of `spacing`)."""
    axes = [np.arange(a + spacing / 2, b, spacing) for a, b in zip(lo, hi)]
    g = np.meshgrid(*axes, indexing="ij")
    return np.stack([a.ravel() for a in g], axis=1)


def room_points():
    """A 6 x 6 m room: floor voxels z in [-0.1, 0), walls 1.5 m high, and two
    boxes that break its symmetry."""
    parts = [
        box_points((-3.0, -3.0, -0.1), (3.0, 3.0, 0.0)),   # floor
        box_points((-3.0, -3.0, 0.0), (-2.9, 3.0, 1.5)),   # walls
        box_points((2.9, -3.0, 0.0), (3.0, 3.0, 1.5)),
        box_points((-3.0, -3.0, 0.0), (3.0, -2.9, 1.5)),
        box_points((-3.0, 2.9, 0.0), (3.0, 3.0, 1.5)),
        box_points((1.0, 1.0, 0.0), (1.6, 1.4, 0.8)),      # boxes
        box_points((-2.0, -1.5, 0.0), (-1.7, -0.5, 1.2)),
    ]
    return np.concatenate(parts).astype(np.float32)


@pytest.fixture(scope="session")
def room():
    import incline
    return incline.Map.build(room_points(), resolution=0.1, seed=(0.0, 0.0))


def write_yard_obj(path):
    """A mesh world: 20 x 20 m ground, a ramp, two boxes (OBJ, z up)."""
    verts, faces = [], []

    def quad(a, b, c, d):
        base = len(verts) + 1
        verts.extend([a, b, c, d])
        faces.append((base, base + 1, base + 2))
        faces.append((base, base + 2, base + 3))

    def box(lo, hi):
        (x0, y0, z0), (x1, y1, z1) = lo, hi
        quad((x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1))
        quad((x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1))
        quad((x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1))
        quad((x1, y1, z0), (x0, y1, z0), (x0, y1, z1), (x1, y1, z1))
        quad((x0, y1, z0), (x0, y0, z0), (x0, y0, z1), (x0, y1, z1))

    quad((-10, -10, 0), (10, -10, 0), (10, 10, 0), (-10, 10, 0))
    quad((2, -2, 0.0), (6, -2, 0.8), (6, 2, 0.8), (2, 2, 0.0))  # a ramp up along +x
    box((-6, 3, 0), (-4, 5, 1.5))
    box((-3, -6, 0), (-2, -4, 2.0))
    box((7, 4, 0), (8, 9, 1.0))
    with open(path, "w") as f:
        for v in verts:
            f.write("v %g %g %g\n" % v)
        for t in faces:
            f.write("f %d %d %d\n" % t)
    return path
