"""Evaluation sweeps on Dask: a grid of ``incline evaluate`` runs.

    python3 -m incline.sweep bench/sweeps/smoke.yaml --out out/smoke [--workers 2]
    python3 -m incline.sweep SPEC --out DIR --scheduler tcp://HOST:8786

or from Python::

    from incline import sweep
    table = sweep.run("bench/sweeps/smoke.yaml", "out/smoke", workers=2)

One Dask task per run, each the CLI's ``incline evaluate`` as a child
process; one task per map (world, resolution), built once into a cache on
disk keyed by the world's content and shared by the runs that need it.
Each finished run's record is written atomically as ``DIR/runs/<id>.json``
(the id is a hash of everything that decides its numbers), so a rerun of
the same spec skips what is done and runs what is missing or failed; a run
that fails is recorded with its error and the sweep goes on; a worker that
dies mid-run has its task rerun on another (Dask's scheduler). At the end:
``DIR/results.csv`` (one row per run: parameters, status, metrics), a
summary grouped as the spec says, and plots (incline.sweep.results).

With ``--scheduler`` the workers may be on other machines: each needs the
incline package and CLI (``INCLINE_CLI``), the spec's files at the same
paths, and ``DIR`` (for the map cache) on a shared file system, or a map
cache of its own (``--map-cache``), where it then builds the map once.
"""

import json
import logging
import os
import sys
import time

from . import results as _results
from . import tasks as _tasks
from .spec import Spec, SpecError, load  # noqa: F401  (the public API)

__all__ = ["Spec", "SpecError", "load", "run", "pending", "records", "report"]


def _spec(spec):
    return spec if isinstance(spec, Spec) else load(spec)


def _record_path(out, run_id):
    return os.path.join(out, "runs", run_id + ".json")


def _read_record(out, run_id):
    try:
        with open(_record_path(out, run_id), encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def records(spec, out):
    """The records under ``out`` of the spec's runs, in the spec's order
    (runs without one left out)."""
    spec = _spec(spec)
    found = (_read_record(out, r["id"]) for r in spec.runs)
    return [r for r in found if r is not None]


def pending(spec, out):
    """The spec's runs that have no successful record under ``out`` yet."""
    spec = _spec(spec)
    todo = []
    for r in spec.runs:
        rec = _read_record(out, r["id"])
        if rec is None or rec.get("status") != "ok":
            todo.append(r)
    return todo


class _Progress:
    """Counts and an ETA on stderr: a bar redrawn in place on a terminal,
    a line per finished run otherwise."""

    def __init__(self, total, skipped, quiet=False, stream=None):
        self.total, self.skipped, self.quiet = total, skipped, quiet
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.done = self.failed = 0
        self.t0 = time.monotonic()

    def update(self, record):
        self.done += 1
        if record.get("status") != "ok":
            self.failed += 1
        if self.quiet:
            return
        n = self.skipped + self.done
        elapsed = time.monotonic() - self.t0
        left = self.total - n
        eta = elapsed / self.done * left
        width = 30
        filled = int(width * n / max(self.total, 1))
        bar = "#" * filled + "." * (width - filled)
        text = (f"[{bar}] {n}/{self.total} runs ({self.failed} failed"
                f"{f', {self.skipped} done before' if self.skipped else ''}) "
                f"{_clock(elapsed)} elapsed, ETA {_clock(eta)}")
        if self.tty:
            self.stream.write("\r" + text + ("\n" if left == 0 else ""))
        else:
            self.stream.write(f"sweep: {text}  [{record['id']} {record.get('status')[:60]}]\n")
        self.stream.flush()


def _clock(seconds):
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


# A sweep's tasks are long child processes the worker only waits for: the
# stack profiler (every 10 ms), the event-loop tick check (20 ms) and the
# monitors (100-500 ms) would take CPU from the runs on a machine they fill
# (10 % per run on 2 cores, measured), and tell nothing here. External
# workers take the same through DASK_DISTRIBUTED__... variables.
QUIET_DASK = {
    "distributed.worker.profile.enabled": False,
    "distributed.worker.profile.interval": "10s",
    "distributed.worker.profile.cycle": "100s",
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
}


def _client(scheduler, workers):
    """A Dask client: to ``scheduler`` when given, else a local cluster of
    ``workers`` single-threaded processes (default: one per core)."""
    try:
        import dask
        from distributed import Client, LocalCluster
    except ImportError as e:
        raise ImportError(f"incline.sweep runs on Dask: {e} (Debian: apt-get install "
                          "python3-distributed)") from None
    dask.config.set(QUIET_DASK)
    if scheduler:
        return Client(scheduler), None
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.ERROR)
    return Client(cluster), cluster


def _run_after_map(_map_yaml, run, map_job, cache_dir, settings, cli, plots_root):
    """A run task: after its map task (whose path arrives as the first
    argument: on another machine without the shared cache it is rebuilt)."""
    return _tasks.evaluate_run(run, map_job, cache_dir, settings, cli, plots_root)


def run(spec, out, *, scheduler=None, workers=None, map_cache=None, quiet=False,
        report_after=True):
    """Runs the spec's missing runs on Dask and writes the results under
    ``out``. Returns the results table (pandas DataFrame, every run of the
    spec that has a record). KeyboardInterrupt stops the sweep (what
    finished is kept) and is raised again."""
    spec = _spec(spec)
    out = os.fspath(out)
    os.makedirs(os.path.join(out, "runs"), exist_ok=True)
    cache = os.path.abspath(map_cache or os.path.join(out, "maps"))
    todo = pending(spec, out)
    total = len(spec.runs)
    cli = _tasks.find_cli()
    progress = _Progress(total, total - len(todo), quiet)
    log = (lambda msg: None) if quiet else (lambda msg: print("sweep: " + msg, file=sys.stderr))
    log(f"{spec.name}: {total} runs, {total - len(todo)} done before, {len(todo)} to run")
    session = {"spec": os.path.abspath(spec.path), "runs": total, "to_run": len(todo),
               "started": time.time()}
    t0 = time.monotonic()
    interrupted = False
    walls = []  # the runs' own seconds (their child processes), this session's
    if todo:
        client, cluster = _client(scheduler, workers)
        session["cluster_ready_s"] = time.monotonic() - t0
        try:
            info = client.scheduler_info()["workers"]
            session["workers"] = len(info)
            session["threads"] = sum(w.get("nthreads", 1) for w in info.values())
            log(f"{session['workers']} workers ({session['threads']} threads) at "
                f"{client.scheduler.address}")
            plots_root = os.path.abspath(os.path.join(out, "plots", "runs")) \
                if spec.run_settings["plots"] else None
            map_futures = {}
            for key in sorted({r["map"] for r in todo}):
                map_futures[key] = client.submit(
                    _tasks.ensure_map, spec.maps[key], cache, cli, spec.run_settings["threads"],
                    key=f"map-{key}", pure=False)
            futures = {}
            for i, r in enumerate(todo):  # started in the spec's order (higher priority first)
                f = client.submit(_run_after_map, map_futures[r["map"]], r, spec.maps[r["map"]],
                                  cache, spec.run_settings, cli, plots_root,
                                  key=f"run-{r['id']}", pure=False, priority=len(todo) - i)
                futures[f] = r
            from distributed import as_completed
            for f in as_completed(list(futures)):
                r = futures[f]
                if f.status == "finished":
                    record = f.result()
                else:  # the task itself failed: its map's build, or workers dying under it
                    exc = f.exception()
                    record = {"id": r["id"], "label": r["label"], "params": r["params"],
                              "keys": r["keys"],
                              "status": f"error: {type(exc).__name__}: {exc}"}
                _tasks.write_atomically(_record_path(out, r["id"]), record)
                walls.append(record.get("wall_s", 0.0))
                progress.update(record)
        except KeyboardInterrupt:
            interrupted = True
        finally:
            session["last_result_s"] = time.monotonic() - t0
            client.close()
            if cluster is not None:
                cluster.close()
    session["elapsed_s"] = time.monotonic() - t0
    done = records(spec, out)
    session["finished"] = len(walls)
    session["run_wall_s"] = sum(walls)
    if walls and session.get("threads"):
        # Per run, the worker time spent outside the runs' own processes:
        # scheduling, map builds, the client's writes, start and shutdown.
        session["overhead_s_per_run"] = max(
            0.0, session["elapsed_s"] * min(session["threads"], len(walls)) - sum(walls)) / len(walls)
    with open(os.path.join(out, "session.json"), "w", encoding="utf-8") as f:
        json.dump(session, f, indent=1)
    if interrupted:
        log(f"interrupted: {len(done)} of {total} runs have records; run the same command "
            "again to finish the rest")
        raise KeyboardInterrupt
    table = _results.write_table(done, out)
    if report_after:
        report(spec, out, table=table, log=log)
    return table


def report(spec, out, *, table=None, log=None):
    """Writes the summary (grouped as the spec says) and the plots from the
    records under ``out``; returns the summary table (None when no run
    succeeded: nothing is summarised from no data)."""
    spec = _spec(spec)
    log = log or (lambda msg: print("sweep: " + msg, file=sys.stderr))
    if table is None:
        table = _results.write_table(records(spec, out), out)
    summary = _results.write_summary(table, spec, out, log)
    if summary is not None:
        _results.write_plots(table, spec, out, log)
    return summary
