"""incline: 6-DoF Monte Carlo localization on non-planar terrain.

The pipeline is C++ (maps, Embree/OctoMap ray casting, the filter, the
evaluation harness); this package is a thin layer over it:

    import numpy as np, incline
    m = incline.Map.load("maps/house_uneven.yaml")
    caster = incline.RayCaster(m, backend="embree")
    ranges, statuses, voxels = caster.cast(origins, directions, max_range=30.0)
    metrics = incline.evaluate(sensors="2d", route="builtin")

Arrays are numpy; poses are 4x4 matrices or [x, y, z, qx, qy, qz, qw];
pose tables are (N, 8) rows of t, x, y, z, qx, qy, qz, qw (the TUM columns).
Bad arguments raise ValueError naming the argument; missing files raise
FileNotFoundError; bad file contents raise MapError / RunError (ValueErrors)
naming the file and the key or line.
"""

import enum as _enum
import json as _json
import os as _os

from . import _incline
from ._incline import (  # noqa: F401  (the public API)
    Bag,
    BagError,
    InputResult,
    Map,
    MapError,
    RayCaster,
    Run,
    RunError,
    backends,
    read_tum,
    simulate,
    write_tum,
)

__version__ = _incline.__version__

__all__ = [
    "Bag", "BagError", "InputResult", "Localizer", "Map", "MapError", "RayCaster", "RayStatus", "Run", "RunError",
    "backends", "evaluate", "localize", "read_tum", "simulate", "write_tum", "__version__",
]

RayStatus = _enum.IntEnum(
    "RayStatus", {name.upper(): value for value, name in enumerate(_incline._ray_status_names())})
RayStatus.__doc__ = "What happened to a ray: the values of RayCaster.cast's statuses."


class Localizer:
    """The 6-DoF particle filter, fed step by step.

    ``config`` is None (the defaults, which name no sensor), a dict with the
    keys of the localizer YAML (see the README), or the path of such a YAML.
    Unknown keys and wrong values raise MapError naming the key. The filter
    builds its own ray caster over ``map`` (``backend`` overrides the
    config's). Inputs carry timestamps in seconds; the filter predicts,
    corrects and reseeds at its configured rates.
    """

    def __init__(self, map, config=None, *, backend=None, threads=None, seed=None):
        if isinstance(config, dict):
            text, is_text = _json.dumps(config), True
        elif config is None or isinstance(config, (str, _os.PathLike)):
            text, is_text = config, False
        else:
            raise TypeError("config: expected a dict, a path or None, got "
                            + type(config).__name__)
        self._impl = _incline._Localizer(map, text, is_text, backend, threads, seed)
        self._map = map

    def reset(self, pose):
        """Starts over around ``pose`` with the configured initial spread."""
        self._impl.reset(pose)

    def reset_global(self):
        """Starts over knowing nothing: the first scans are searched for over
        the whole map (global localization, ``init: global``)."""
        self._impl.reset_global()

    @property
    def modes(self):
        """The hypotheses, heaviest first: dicts of weight, pose (4x4),
        covariance (6x6), quality and particles. ``estimate()`` is the first."""
        return self._impl.modes

    @property
    def recoveries(self):
        """Searches (kidnap recovery, global) that replaced the particles."""
        return self._impl.recoveries

    @property
    def odometry_scale(self):
        """The factor the odometry's distances are multiplied by, as the
        filter has calibrated it so far (``odom_calibration``; 1 when off)."""
        return self._impl.odometry_scale

    @property
    def odometry_heading(self):
        """``(turn_scale, drift)``: the odometry's turns are multiplied by
        ``turn_scale`` and ``drift`` rad per metre of forward travel is added,
        as the filter has calibrated them so far (``odom_heading_calibration``;
        ``(1, 0)`` when off)."""
        return self._impl.odometry_heading

    def add_odometry(self, t, pose):
        """Odometry: the pose of the base in the odom frame at time ``t``."""
        return self._impl.add_odometry(t, pose)

    def add_inclination(self, t, roll, pitch):
        """Roll and pitch of the base (an IMU), radians."""
        return self._impl.add_inclination(t, roll, pitch)

    def add_scan(self, t, sensor, ranges, angle_min, angle_increment, *, range_min=0.0,
                 range_max=30.0, base_to_sensor=None):
        """A 2D scan of the configured laser source ``sensor``.

        Beam i points at angle_min + i * angle_increment; NaN ranges are
        skipped, inf (or above range_max) means no return.
        """
        return self._impl.add_scan(t, sensor, ranges, angle_min, angle_increment, range_min,
                                   range_max, base_to_sensor)

    def add_cloud(self, t, sensor, points, *, base_to_sensor=None):
        """An (N, 3) point cloud of the configured pointcloud source ``sensor``."""
        return self._impl.add_cloud(t, sensor, points, base_to_sensor)

    @property
    def pose(self):
        """Weighted mean pose, 4x4."""
        return self._impl.estimate()[0]

    @property
    def covariance(self):
        """6x6 covariance over x, y, z, roll, pitch, yaw."""
        return self._impl.estimate()[1]

    @property
    def quality(self):
        """Quality of the last correction (paper Eq. 9), in [0, 1]."""
        return self._impl.estimate()[2]

    @property
    def confident(self):
        """Whether the filter claims its estimate: the quality and the quality of
        the readings with a return above good_quality_threshold, one mode holding
        90 % of the weight (a scan of "no return" fits anywhere in the open)."""
        return self._impl.confident()

    def estimate(self):
        """(pose 4x4, covariance 6x6, quality) in one pass."""
        return self._impl.estimate()

    @property
    def particles(self):
        """(N, 6) poses as x, y, z, roll, pitch, yaw (a copy)."""
        return self._impl.particles()[0]

    @property
    def weights(self):
        """(N,) normalised weights (a copy)."""
        return self._impl.particles()[1]

    @property
    def timings(self):
        """Per phase (predict, correct, reseed): count, total_s, last_s, mean_ms."""
        return self._impl.timings()

    @property
    def stamp(self):
        """Time (s) of the odometry the particles are at."""
        return self._impl.stamp()

    @property
    def last_correction_rays(self):
        """Rays cast by the last correction."""
        return self._impl.last_correction_rays()

    @property
    def backend(self):
        return self._impl.backend()

    def config_yaml(self):
        """The full configuration in effect, as YAML."""
        return self._impl.config_yaml()


def override_assignments(overrides):
    """``{key: value}`` as the CLI's ``--set`` texts, ``["key=value", ...]``:
    each value written as YAML (JSON is YAML), so 0.05, True and "terrain"
    arrive as a number, a flag and a word."""
    if overrides is None:
        return []
    if not isinstance(overrides, dict):
        raise TypeError("overrides: expected a dict of key: value")
    out = []
    for key, value in overrides.items():
        if not isinstance(key, str) or not key:
            raise ValueError("overrides: keys must be non-empty strings")
        out.append(key + "=" + _json.dumps(value))
    return out


def _fspath_or_empty(value):
    return "" if value is None else _os.fspath(value)


def localize(map, run, *, config=None, backend=None, out=None, settle=5.0, progress=None):
    """Replays a run through the localizer, as ``incline localize``.

    ``map`` and ``run`` are both paths (a map YAML, a run folder) or both
    objects (Map, Run). Writes trajectory.tum, steps.csv, errors.csv,
    plots and summary.json into ``out`` when given. Returns the CLI's
    summary JSON as a dict. ``progress(fraction)`` is called now and then.
    """
    if isinstance(map, (str, _os.PathLike)):
        map = _os.fspath(map)
    if isinstance(run, (str, _os.PathLike)):
        run = _os.fspath(run)
    return _incline._localize(map, run, _fspath_or_empty(config), backend or "",
                              _fspath_or_empty(out), settle, progress)


def evaluate(*, world="builtin", route="builtin", map="auto", map_resolution=0.1,
             sensors="2d,3d", backend=None, init_offset=(0.3 * 0.7071067811865476,
                                                             0.3 * 0.7071067811865476, 0.1),
             config=None, preset="default", overrides=None, seed=1, speed=1.0, settle=5.0, kidnaps=(),
             start="route", global_localization=False, plots=None, report=None, progress=None):
    """Simulates, localizes and scores, as ``incline evaluate``.

    ``world`` is "builtin" or a mesh file; ``route`` "builtin", "auto:LENGTH_M"
    (planned for the world and seed), a CSV of x,y, or an (N, 2) array of
    waypoints (the first is the start); ``map`` "auto"
    (built from the world at ``map_resolution``) or a map YAML; ``backend``
    None takes the configuration's. Without ``config``, the localizer starts
    from ``preset`` ("default" or "paper", the paper's settings).
    ``overrides`` ({key: value}) sets localizer keys over either, as the
    CLI's ``--set KEY=VALUE`` ("correction_sources.NAME.KEY" for a source's).

    ``kidnaps`` is a sequence of (t, dx, dy, dyaw): at data time t the
    simulated robot is carried by (dx, dy) m and turned by dyaw rad while
    its odometry sees nothing (``--kidnap``); the result's "kidnaps" then
    says when the filter noticed and recovered. ``start`` "random" starts the
    robot at a seeded random pose (an auto route only); with
    ``global_localization`` the filter is not told where (``init: global``)
    and the result's "global_converged_s" says when it found it.

    Returns the CLI's JSON as a dict: translation_mean_m, translation_max_m,
    yaw_mean_rad, yaw_max_rad, correct_ms_mean, realtime_factor, ... With
    ``plots``, writes the PNGs, CSVs, TUM files and summary.json there; with
    ``report``, the report page (report.html, offline) there.
    """
    o = _incline._EvaluateOptions()
    o.world = _os.fspath(world)
    o.map = _os.fspath(map)
    o.map_resolution_m = float(map_resolution)
    o.sensors = sensors
    o.backend = backend or ""
    offset = [float(v) for v in init_offset]
    if len(offset) != 3:
        raise ValueError("init_offset: expected (dx, dy, dyaw)")
    o.init_offset = offset
    o.config = _fspath_or_empty(config)
    o.preset = preset
    o.overrides = override_assignments(overrides)
    o.seed = int(seed)
    o.speed_mps = float(speed)
    o.settle_s = float(settle)
    for kidnap in kidnaps:
        values = [float(v) for v in kidnap]
        if len(values) != 4:
            raise ValueError("kidnaps: expected (t, dx, dy, dyaw) each")
        o.add_kidnap("%r:%r,%r,%r" % tuple(values))
    o.start = start
    o.global_localization = bool(global_localization)
    o.plots = _fspath_or_empty(plots)
    o.report = _fspath_or_empty(report)
    return _incline._evaluate(o, route, progress)
