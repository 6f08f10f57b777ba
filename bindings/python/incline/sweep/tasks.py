"""What a worker does: build a map (once, cached on disk) and run one
``incline evaluate`` as a child process, returning its JSON.

These functions run in Dask workers, possibly on other machines; they use
the standard library only and touch nothing but the map cache and a
scratch folder. A run's failure is returned as its status, never raised,
so that the sweep records it and goes on.
"""

import ctypes
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

_PR_SET_PDEATHSIG = 1
try:  # looked up here, not in the child: after a fork only the forking thread runs
    _prctl = ctypes.CDLL(None, use_errno=True).prctl
except (OSError, AttributeError):  # not Linux
    _prctl = None


def find_cli(hint=None):
    """The incline CLI: $INCLINE_CLI, else ``hint`` (the client's), else the
    build tree's (next to this package), else ``incline`` on PATH."""
    candidates = [os.environ.get("INCLINE_CLI"), hint]
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # .../python/incline
    candidates.append(os.path.join(os.path.dirname(os.path.dirname(here)), "bindings", "incline"))
    candidates.append(shutil.which("incline"))
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.abspath(c)
    raise FileNotFoundError("the incline CLI was not found: set INCLINE_CLI, or put incline on "
                            "PATH (it is build/bindings/incline in a build tree)")


def _die_with_parent():
    """In the child, before exec: killed when the worker that waits for it
    dies (a killed worker leaves no orphan run behind)."""
    if _prctl is not None:
        _prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL))


def _run(cmd, timeout_s, cwd=None):
    """(returncode, stderr tail, seconds); returncode None on a timeout."""
    t0 = time.monotonic()
    try:
        done = subprocess.run(cmd, cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True, errors="replace",
                              timeout=timeout_s or None, preexec_fn=_die_with_parent)
    except subprocess.TimeoutExpired as e:
        tail = (e.stderr or b"")
        tail = tail.decode(errors="replace") if isinstance(tail, bytes) else tail
        return None, tail[-2000:], time.monotonic() - t0
    return done.returncode, done.stderr[-2000:], time.monotonic() - t0


def _last_error(stderr):
    """The CLI's error line (``incline: error: ...``), else the last line."""
    lines = [line.strip() for line in stderr.splitlines() if line.strip()]
    for line in reversed(lines):
        if "error" in line.lower():
            return line
    return lines[-1] if lines else "(no message)"


def ensure_map(job, cache_dir, cli_hint=None, threads=0):
    """The map of ``job`` (world, resolution, flood-fill seed) under
    ``cache_dir/<key>/map.yaml``, built if it is not there. Built into a
    scratch folder and renamed into place, so a reader never sees half a
    map and two builders do not clash (the second one's copy is dropped).
    Returns the map YAML's path; raises RuntimeError when the build fails."""
    final = os.path.join(cache_dir, job["key"])
    yaml_path = os.path.join(final, "map.yaml")
    if os.path.isfile(yaml_path):
        return yaml_path
    os.makedirs(cache_dir, exist_ok=True)
    scratch = tempfile.mkdtemp(prefix=f".{job['key']}.", dir=cache_dir)
    try:
        cmd = [find_cli(cli_hint)]
        if threads:
            cmd += [f"--threads={threads}"]
        cmd += ["map", "build", f"--input={job['input']}", f"--resolution={job['resolution']!r}",
                f"--out={os.path.join(scratch, 'map.yaml')}"]
        if job["map_seed"]:
            cmd.append("--seed=" + ",".join(repr(v) for v in job["map_seed"]))
        rc, stderr, _ = _run(cmd, 3600)
        if rc != 0:
            raise RuntimeError(f"map build of {job['input']} at {job['resolution']} m failed: "
                               + _last_error(stderr))
        with open(os.path.join(scratch, "job.json"), "w", encoding="utf-8") as f:
            json.dump(job, f, indent=1)
        try:
            os.rename(scratch, final)
        except OSError:
            if not os.path.isfile(yaml_path):
                raise
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return yaml_path


def evaluate_command(cli, run, map_yaml, settings, json_out, plots_dir=None):
    """The ``incline evaluate`` command line of ``run``."""
    p = run["params"]
    cmd = [cli]
    if settings["threads"]:
        cmd.append(f"--threads={settings['threads']}")
    cmd += ["evaluate", f"--world={run['world_input']}", f"--route={p['route']}",
            f"--sensors={p['sensors']}", f"--map={map_yaml}", f"--seed={p['seed']}",
            "--init-offset=" + ",".join(repr(v) for v in p["init_offset"]),
            f"--settle={settings['settle']!r}", "--quiet", f"--json={json_out}"]
    if p["backend"]:
        cmd.append(f"--backend={p['backend']}")
    if settings["config"]:
        cmd.append(f"--config={settings['config']}")
    elif p["preset"] != "default":
        cmd.append(f"--preset={p['preset']}")
    for name, flag in (("speed", "--speed"), ("imu_noise", "--imu-noise"),
                       ("odometry_error", "--odometry-error")):
        if p[name] is not None:
            cmd.append(f"{flag}={p[name]!r}")
    if p["start"] != "route":
        cmd.append(f"--start={p['start']}")
    if p["global"]:
        cmd.append("--global")
    for k in p["kidnap"] or []:
        cmd.append(f"--kidnap={k}")
    for key, value in sorted(run["keys"].items()):
        cmd.append(f"--set={key}={json.dumps(value)}")
    if plots_dir:
        cmd.append(f"--plots={plots_dir}")
    return cmd


def evaluate_run(run, map_job, cache_dir, settings, cli_hint=None, plots_root=None):
    """Runs one evaluation; returns its record: id, status ("ok" or the
    error), the evaluate JSON as ``metrics`` (when ok), wall_s, worker."""
    record = {"id": run["id"], "label": run["label"], "params": run["params"],
              "keys": run["keys"], "worker": f"{socket.gethostname()}:{os.getpid()}",
              "started": time.time()}
    t0 = time.monotonic()
    try:
        cli = find_cli(cli_hint)
        map_yaml = ensure_map(map_job, cache_dir, cli_hint, settings["threads"])
    except (RuntimeError, OSError) as e:
        record.update(status=f"error: {e}", wall_s=time.monotonic() - t0)
        return record
    scratch = tempfile.mkdtemp(prefix="incline-sweep-")
    try:
        out = os.path.join(scratch, "evaluate.json")
        plots = os.path.join(plots_root, run["id"]) if plots_root else None
        cmd = evaluate_command(cli, run, map_yaml, settings, out, plots)
        record["command"] = cmd
        rc, stderr, seconds = _run(cmd, settings["timeout_s"], cwd=scratch)
        record["wall_s"] = seconds
        if rc is None:
            record["status"] = f"error: timed out after {settings['timeout_s']} s"
        elif rc != 0:
            record["status"] = f"error: exit {rc}: {_last_error(stderr)}"
        else:
            try:
                with open(out, encoding="utf-8") as f:
                    record["metrics"] = json.load(f)
                record["status"] = "ok"
            except (OSError, ValueError) as e:
                record["status"] = f"error: unreadable evaluate JSON: {e}"
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    record["finished"] = time.time()
    return record


def write_atomically(path, obj):
    """Writes JSON to ``path`` through a temporary file and a rename: a
    reader (or a resumed sweep) sees the whole file or none of it."""
    folder = os.path.dirname(path)
    # Not named *.json: a reader listing the records (pathlib globs match
    # dot files) must never see a half-written one.
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".part", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            json.dump(obj, f, indent=1, sort_keys=True)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


if __name__ == "__main__":  # pragma: no cover
    sys.exit("incline.sweep.tasks is a library; run python3 -m incline.sweep")
