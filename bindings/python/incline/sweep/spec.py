"""The sweep spec: a YAML file naming the runs of an evaluation grid.

A spec has these top-level keys (all but ``grid`` optional)::

    name: smoke                       # labels the report
    worlds:                           # worlds other than builtin, by name
      house: {path: house.dae, map_seed: [0, 0]}
    grid:                             # every combination of these lists
      world: [builtin]                # a name in worlds, or builtin
      route: [builtin, "auto:20", "../routes/house_*.csv"]   # globs expand
      sensors: ["2d", "2d,3d"]
      backend: [terrain]
      seed: [1, 2, 3]
      map_resolution: [0.2]
      keys:                           # localizer keys, each with its values
        max_particles: [100, 200]
    combinations:                     # optional: listed variants, each run
      - {label: planar, sensors: 2d, keys: {planar: true}}   # with every grid point
    run: {settle: 5, threads: 1, timeout_s: 3600, config: cfg.yaml, plots: false}
    report: {group_by: [sensors, backend], metrics: [translation_mean_m]}

A parameter is a scalar or a list; a parameter may be in the grid or in the
combinations, not both. Paths are relative to the spec's folder, after
``${VAR}`` and ``${VAR:-default}`` are replaced from the environment.
Every error is a SpecError naming the spec file and the key.
"""

import glob
import hashlib
import itertools
import json
import os
import re

import yaml

DEFAULT_OFFSET = [0.3 * 0.7071067811865476, 0.3 * 0.7071067811865476, 0.1]

# The parameters of one run, with their defaults (None: the CLI's own).
PARAMS = {
    "world": "builtin",
    "route": "builtin",
    "sensors": "2d,3d",
    "backend": None,
    "seed": 1,
    "map_resolution": 0.1,
    "init_offset": DEFAULT_OFFSET,
    "preset": "default",
    "speed": None,
    "imu_noise": None,
    "odometry_error": None,
    "start": "route",
    "global": False,
    "kidnap": None,
}
TOP_KEYS = ("name", "worlds", "grid", "combinations", "run", "report")
RUN_KEYS = {"settle": 5.0, "threads": 1, "timeout_s": 3600.0, "config": None, "plots": False}
REPORT_KEYS = ("group_by", "metrics")
DEFAULT_METRICS = ["translation_mean_m", "translation_max_m", "yaw_mean_rad", "realtime_factor"]
BACKENDS = ("embree", "octomap", "terrain", "mesh")


class SpecError(ValueError):
    """A spec that cannot be run: the message names the file and the key."""


class Spec:
    """A validated spec: its runs, map builds and report settings."""

    def __init__(self, path, name, runs, maps, run_settings, group_by, metrics, swept):
        self.path = path
        self.name = name
        self.runs = runs            # list of dicts: id, label, params, keys, map, ...
        self.maps = maps            # map key -> map job dict
        self.run_settings = run_settings
        self.group_by = group_by
        self.metrics = metrics
        self.swept = swept          # parameters (and keys) with more than one value


_VAR = re.compile(r"\$\{([A-Za-z_][A-Za-z0-9_]*)(?::-([^}]*))?\}")


def _expand_vars(text):
    return _VAR.sub(lambda m: os.environ.get(m.group(1), m.group(2) or ""), text)


def _file_digest(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


class _Checker:
    def __init__(self, path):
        self.path = path
        self.base = os.path.dirname(os.path.abspath(path))

    def fail(self, key, what):
        raise SpecError(f"{self.path}: key '{key}' {what}")

    def path_of(self, text, key, must_exist=True):
        if not isinstance(text, str) or not text:
            self.fail(key, "must be a path")
        p = _expand_vars(text)
        p = p if os.path.isabs(p) else os.path.normpath(os.path.join(self.base, p))
        if must_exist and not os.path.exists(p):
            self.fail(key, f"names {p}, which does not exist")
        return p

    def keys_of(self, node, key, known):
        if not isinstance(node, dict):
            self.fail(key, "must be a map of key: value")
        for k in node:
            if k not in known:
                self.fail(f"{key}.{k}" if key else k,
                          "is unknown (known: " + ", ".join(known) + ")")

    def value(self, name, v, key):
        """One parameter value, checked and normalised."""
        if name in ("world", "route", "sensors", "preset"):
            if not isinstance(v, str) or not v:
                self.fail(key, "must be a non-empty string")
            return v
        if name == "backend":
            if v is not None and v not in BACKENDS:
                self.fail(key, "must be one of " + ", ".join(BACKENDS) + f" (got {v!r})")
            return v
        if name == "seed":
            if isinstance(v, bool) or not isinstance(v, int) or v < 0:
                self.fail(key, f"must be an integer >= 0 (got {v!r})")
            return v
        if name in ("map_resolution", "speed", "imu_noise", "odometry_error"):
            if v is None and name != "map_resolution":
                return None
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (v == v) \
                    or v in (float("inf"), float("-inf")):
                self.fail(key, f"must be a number (got {v!r})")
            if v < 0 or (v == 0 and name in ("map_resolution", "speed")):
                self.fail(key, f"must be > 0 (got {v!r})")
            return float(v)
        if name == "init_offset":
            if (not isinstance(v, (list, tuple)) or len(v) != 3
                    or not all(isinstance(x, (int, float)) and not isinstance(x, bool)
                               for x in v)):
                self.fail(key, f"must be [dx, dy, dyaw] (got {v!r})")
            return [float(x) for x in v]
        if name == "start":
            if v not in ("route", "random"):
                self.fail(key, f"must be route or random (got {v!r})")
            return v
        if name == "global":
            if not isinstance(v, bool):
                self.fail(key, f"must be true or false (got {v!r})")
            return v
        if name == "kidnap":
            if v is None:
                return None
            items = [v] if isinstance(v, str) else v
            if not isinstance(items, list) or not all(isinstance(x, str) for x in items):
                self.fail(key, "must be T:DX,DY,DYAW or a list of them")
            return list(items)
        raise AssertionError(name)

    def key_value(self, v, key):
        """A localizer key's value: a scalar or a map (checked by the CLI)."""
        if isinstance(v, list):
            self.fail(key, "must be one value (a list is a list of values only in grid.keys)")
        if v is None:
            self.fail(key, "must have a value")
        return v


def _values(node):
    """A grid entry: a list of values, or one value. (init_offset's own list
    of three numbers is one value unless it is a list of lists.)"""
    return node if isinstance(node, list) else [node]


def _grid_values(c, name, node, key):
    if name == "init_offset" and isinstance(node, list) and node and \
            not isinstance(node[0], list):
        node = [node]
    values = _values(node)
    if not values:
        c.fail(key, "must list at least one value")
    return [c.value(name, v, f"{key}[{i}]") for i, v in enumerate(values)]


def _expand_routes(c, values, key):
    out = []
    for i, r in enumerate(values):
        if r == "builtin" or r.startswith("auto:"):
            out.append(r)
            continue
        pattern = c.path_of(r, f"{key}[{i}]", must_exist=False)
        matches = sorted(glob.glob(pattern))
        if not matches:
            c.fail(f"{key}[{i}]", f"matches no file ({pattern})")
        out.extend(matches)
    return out


def _check_keys(c, runs, config):
    """The localizer keys of every run, checked now as ``incline evaluate
    --set`` would check them (a wrong key fails here, not in every run)."""
    try:
        from .. import _incline
    except ImportError:  # the package's files without the compiled module
        return
    seen = set()
    for r in runs:
        p = r["params"]
        assignments = [f"{k}={json.dumps(v)}" for k, v in sorted(r["keys"].items())]
        key = (tuple(assignments), p["sensors"], p["preset"])
        if key in seen or not assignments:
            continue
        seen.add(key)
        try:
            _incline._check_overrides(assignments, p["sensors"], p["preset"], config or "")
        except ValueError as e:
            c.fail("keys", f"({', '.join(assignments)}; sensors {p['sensors']}): {e}")


def _canonical(obj):
    return json.dumps(obj, sort_keys=True, separators=(",", ":"))


def _short_hash(obj):
    return hashlib.sha1(_canonical(obj).encode()).hexdigest()[:16]


def _package_version():
    try:
        from .. import __version__
        return __version__
    except ImportError:  # the package's files without the compiled module
        return ""


def load(path, version=None):
    """Reads and checks the spec at ``path``; returns a Spec. ``version``
    (default: the incline package's) is part of every run's and map's
    identity, so a new release does not reuse an old one's results."""
    path = os.fspath(path)
    if version is None:
        version = _package_version()
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise SpecError(f"{path}: cannot read: {e.strerror}") from None
    try:
        root = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise SpecError(f"{path}: invalid YAML: {e}") from None
    c = _Checker(path)
    if root is None:
        c.fail("grid", "is missing (an empty spec)")
    c.keys_of(root, "", TOP_KEYS)
    name = root.get("name", os.path.splitext(os.path.basename(path))[0])
    if not isinstance(name, str):
        c.fail("name", "must be a string")

    # Worlds: builtin, plus the named ones.
    worlds = {"builtin": {"input": "builtin", "digest": "builtin", "map_seed": None}}
    for wname, w in (root.get("worlds") or {}).items():
        key = f"worlds.{wname}"
        c.keys_of(w, key, ("path", "map_seed"))
        if "path" not in w:
            c.fail(key + ".path", "is missing")
        generated = isinstance(w["path"], str) and (w["path"] == "builtin"
                                                    or w["path"].startswith("outdoor:"))
        wpath = w["path"] if generated else c.path_of(w["path"], key + ".path")
        seed = w.get("map_seed")
        if seed is None and wpath != "builtin":
            c.fail(key + ".map_seed", "is missing: where the map's flood fill starts, [x, y]")
        if seed is not None and (not isinstance(seed, list) or len(seed) not in (2, 3) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in seed)):
            c.fail(key + ".map_seed", f"must be [x, y] or [x, y, z] (got {seed!r})")
        worlds[wname] = {"input": wpath, "map_seed": [float(v) for v in seed] if seed else None,
                         "digest": wpath if generated else _file_digest(wpath)}

    # Grid and combinations.
    grid = root.get("grid")
    if grid is None:
        c.fail("grid", "is missing")
    c.keys_of(grid, "grid", tuple(PARAMS) + ("keys",))
    axes = {}
    for pname, node in grid.items():
        if pname == "keys":
            continue
        axes[pname] = _grid_values(c, pname, node, f"grid.{pname}")
    key_axes = {}
    if "keys" in grid:
        if not isinstance(grid["keys"], dict):
            c.fail("grid.keys", "must be a map of localizer key: values")
        for k, node in grid["keys"].items():
            values = _values(node)
            if not values:
                c.fail(f"grid.keys.{k}", "must list at least one value")
            key_axes[k] = [c.key_value(v, f"grid.keys.{k}[{i}]") for i, v in enumerate(values)]
    combos = root.get("combinations")
    if combos is None:
        combos = [{}]
    elif not isinstance(combos, list) or not combos:
        c.fail("combinations", "must be a list of parameter maps")
    checked_combos = []
    for i, combo in enumerate(combos):
        key = f"combinations[{i}]"
        c.keys_of(combo, key, tuple(PARAMS) + ("keys", "label"))
        params, keys = {}, {}
        for pname, v in combo.items():
            if pname == "label":
                if not isinstance(v, str) or not v:
                    c.fail(f"{key}.label", "must be a non-empty string")
                continue
            if pname == "keys":
                if not isinstance(v, dict):
                    c.fail(f"{key}.keys", "must be a map of key: value")
                for k, kv in v.items():
                    if k in key_axes:
                        c.fail(f"{key}.keys.{k}", "is also in grid.keys (give it in one place)")
                    keys[k] = c.key_value(kv, f"{key}.keys.{k}")
                continue
            if pname in axes:
                c.fail(f"{key}.{pname}", "is also in the grid (give it in one place)")
            params[pname] = c.value(pname, v, f"{key}.{pname}")
        checked_combos.append((combo.get("label", ""), params, keys))
    for i, w in enumerate(axes.get("world", [])):
        if w not in worlds:
            c.fail(f"grid.world[{i}]", f"names no world ({w!r}; builtin or a key of worlds)")
    for i, (_, params, _) in enumerate(checked_combos):
        if "world" in params and params["world"] not in worlds:
            c.fail(f"combinations[{i}].world", f"names no world ({params['world']!r})")
    if "route" in axes:
        axes["route"] = _expand_routes(c, axes["route"], "grid.route")
    for i, (_, params, _) in enumerate(checked_combos):
        if "route" in params:
            routes = _expand_routes(c, [params["route"]], f"combinations[{i}].route")
            if len(routes) != 1:
                c.fail(f"combinations[{i}].route", "must name one route (a glob matched several)")
            params["route"] = routes[0]

    # Run settings.
    run = dict(RUN_KEYS)
    if "run" in root:
        c.keys_of(root["run"], "run", tuple(RUN_KEYS))
        run.update(root["run"])
    for k in ("settle", "timeout_s"):
        if isinstance(run[k], bool) or not isinstance(run[k], (int, float)) or run[k] < 0:
            c.fail(f"run.{k}", f"must be a number >= 0 (got {run[k]!r})")
    if isinstance(run["threads"], bool) or not isinstance(run["threads"], int) \
            or run["threads"] < 0:
        c.fail("run.threads", f"must be an integer >= 0 (got {run['threads']!r})")
    if not isinstance(run["plots"], bool):
        c.fail("run.plots", "must be true or false")
    config_digest = None
    if run["config"] is not None:
        run["config"] = c.path_of(run["config"], "run.config")
        config_digest = _file_digest(run["config"])

    # Expand: the grid's product times the combinations.
    names = list(axes)
    knames = list(key_axes)
    runs, maps = [], {}
    for point in itertools.product(*[axes[n] for n in names], *[key_axes[k] for k in knames]):
        for label, cparams, ckeys in checked_combos:
            params = {n: v for n, v in PARAMS.items()}
            params.update(dict(zip(names, point[:len(names)])))
            params.update(cparams)
            keys = dict(zip(knames, point[len(names):]))
            keys.update(ckeys)
            if params["preset"] != "default" and run["config"] is not None:
                c.fail("preset", "a preset other than default with run.config: the config "
                       "names its own ('preset: NAME')")
            world = worlds[params["world"]]
            map_job = {"input": world["input"], "digest": world["digest"],
                       "resolution": params["map_resolution"], "map_seed": world["map_seed"],
                       "version": version}
            map_key = _short_hash(map_job)
            map_job["key"] = map_key
            maps.setdefault(map_key, map_job)
            route = params["route"]
            route_digest = route if route == "builtin" or route.startswith("auto:") \
                else _file_digest(route)
            identity = {"params": params, "keys": keys, "map": map_key, "route": route_digest,
                        "config": config_digest, "settle": run["settle"], "version": version}
            runs.append({"id": _short_hash(identity), "label": label, "params": params,
                         "keys": keys, "map": map_key, "world_input": world["input"]})
    _check_keys(c, runs, run["config"])
    ids = [r["id"] for r in runs]
    if len(set(ids)) != len(ids):
        c.fail("combinations", "name the same run twice (two identical combinations)")

    # What varies, and the report.
    swept = [n for n in PARAMS if len({_canonical(r["params"][n]) for r in runs}) > 1]
    swept += [k for k in sorted({k for r in runs for k in r["keys"]})
              if len({_canonical(r["keys"].get(k)) for r in runs}) > 1]
    if len({r["label"] for r in runs}) > 1:
        swept.append("label")
    report = root.get("report") or {}
    c.keys_of(report, "report", REPORT_KEYS)
    group_by = report.get("group_by", [s for s in swept if s != "seed"])
    if not isinstance(group_by, list) or not all(isinstance(g, str) for g in group_by):
        c.fail("report.group_by", "must be a list of parameter names")
    known_columns = set(PARAMS) | {k for r in runs for k in r["keys"]} | {"label"}
    for i, g in enumerate(group_by):
        if g not in known_columns:
            c.fail(f"report.group_by[{i}]", f"names no parameter of the runs ({g!r})")
    metrics = report.get("metrics", DEFAULT_METRICS)
    if not isinstance(metrics, list) or not metrics or not all(isinstance(m, str)
                                                               for m in metrics):
        c.fail("report.metrics", "must be a list of metric names (keys of the evaluate JSON)")
    return Spec(path, name, runs, maps, run, group_by, metrics, swept)
