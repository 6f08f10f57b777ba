#!/usr/bin/env python3
"""Casting from Python against the same cast from C++ (issue: the binding
adds no per-ray work).

Both sides cast the same rays with the same caster in one process,
interleaved: Python calls RayCaster.cast on numpy columns; the baseline casts
the same rays as prebuilt C++ Ray structs (incline._incline._native_cast_seconds,
which builds them outside its timing). Prints a table and writes JSON.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_cast_bench.py \
        [--map MAP.yaml] [--rays 1000000] [--repeats 7] [--backend embree] [--json OUT]
"""

import argparse
import json
import pathlib
import statistics
import sys
import time

import numpy as np

import incline
from incline import _incline


def workload(m, rays, particles, seed):
    """Particles 0.5-1.0 m above traversable ground, each casting its share of
    the rays in random directions (a 3D lidar's worth per particle)."""
    rng = np.random.default_rng(seed)
    rows, cols = np.nonzero(m.traversable)
    pick = rng.integers(0, rows.size, size=particles)
    ox, oy, _ = m.origin
    x = ox + (cols[pick] + 0.5) * m.resolution
    y = oy + (rows[pick] + 0.5) * m.resolution
    z = m.height_at(np.stack([x, y], 1)) + rng.uniform(0.5, 1.0, particles)
    per = rays // particles
    origins = np.repeat(np.stack([x, y, z], 1), per, axis=0).astype(np.float32)
    directions = rng.normal(size=(per * particles, 3)).astype(np.float32)
    directions[:, 2] = np.abs(directions[:, 2]) * -0.3  # mostly level, some down
    return np.ascontiguousarray(origins), directions


def main():
    here = pathlib.Path(__file__).resolve().parent
    default_map = here.parent.parent / "shared" / "data" / "maps" / "house_uneven.yaml"
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--map", default=str(default_map) if default_map.exists() else "builtin",
                   help="map YAML, or 'builtin' (built at 0.1 m)")
    p.add_argument("--rays", type=int, default=1_000_000)
    p.add_argument("--particles", type=int, default=200)
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--backend", default="embree")
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--max-range", type=float, default=10.0)
    p.add_argument("--json", help="write the figures here")
    a = p.parse_args()

    if a.map == "builtin":
        m = incline.Map.build("builtin", resolution=0.1, seed=(-4.0, -13.0))
    else:
        m = incline.Map.load(a.map)
    caster = incline.RayCaster(m, backend=a.backend, threads=a.threads)
    origins, directions = workload(m, a.rays, a.particles, seed=1)
    n = origins.shape[0]

    caster.cast(origins, directions, a.max_range)  # warm up both paths
    _incline._native_cast_seconds(caster, origins, directions, a.max_range, 1)
    py_s, cpp_s = [], []
    for _ in range(a.repeats):  # interleaved, so drift hits both alike
        t0 = time.perf_counter()
        ranges, statuses, centres = caster.cast(origins, directions, a.max_range)
        py_s.append(time.perf_counter() - t0)
        cpp_s.append(_incline._native_cast_seconds(caster, origins, directions, a.max_range, 1)[0])
    py_med, cpp_med = statistics.median(py_s), statistics.median(cpp_s)
    result = {
        "map": a.map, "backend": a.backend, "threads": a.threads, "rays": n,
        "hit_fraction": float((statuses == incline.RayStatus.HIT).mean()),
        "python_s": py_s, "cpp_s": cpp_s,
        "python_median_s": py_med, "cpp_median_s": cpp_med,
        "python_over_cpp": py_med / cpp_med,
        "python_rays_per_s": n / py_med, "cpp_rays_per_s": n / cpp_med,
    }
    print(f"{n:,} rays, {a.backend}, map {a.map}, hits {result['hit_fraction']:.2f}")
    print(f"  python cast   median {1e3 * py_med:8.1f} ms  ({n / py_med / 1e6:.1f} M rays/s)")
    print(f"  C++ cast      median {1e3 * cpp_med:8.1f} ms  ({n / cpp_med / 1e6:.1f} M rays/s)")
    print(f"  python / C++  {result['python_over_cpp']:.3f}")
    if a.json:
        pathlib.Path(a.json).write_text(json.dumps(result, indent=2) + "\n")
        print("wrote", a.json, file=sys.stderr)


if __name__ == "__main__":
    main()
