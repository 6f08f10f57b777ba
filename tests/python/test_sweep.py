"""incline.sweep: the spec's checks, a real Dask cluster losing a worker,
resume after an interrupt, failed runs recorded, and the results table."""

import json
import os
import signal
import socket
import subprocess
import sys
import textwrap
import time

import pytest

from conftest import CLI, SHARED, SOURCE

distributed = pytest.importorskip("distributed", reason="python3-distributed is not installed")
pd = pytest.importorskip("pandas", reason="python3-pandas is not installed")

from incline import sweep  # noqa: E402
from incline.sweep import tasks  # noqa: E402

# Short runs: a 15 m route planned on the built-in world, a 0.2 m map, the
# 2D lidar, one thread each (about 2 s).
SHORT = """
name: {name}
grid:
  world: builtin
  route: "auto:15"
  sensors: "2d"
  backend: terrain
  map_resolution: 0.2
  seed: {seeds}
{extra}
run: {{settle: 2, threads: 1, timeout_s: 300}}
report: {{group_by: {group_by}, metrics: [translation_mean_m, translation_max_m]}}
"""

# The numbers that must not depend on where or when a run ran.
ACCURACY = ("translation_mean_m", "translation_max_m", "translation_rmse_m", "yaw_mean_rad",
            "yaw_max_rad", "quality_mean", "covariance_trace_mean")


def write_spec(tmp_path, name="t", seeds="[1, 2]", extra="", group_by="[]"):
    path = tmp_path / f"{name}.yaml"
    path.write_text(SHORT.format(name=name, seeds=seeds, extra=textwrap.indent(extra, "  "),
                                 group_by=group_by))
    return path


def need_cli():
    if not CLI:
        pytest.skip("the incline CLI was not built")


def env():
    e = dict(os.environ)
    e["INCLINE_CLI"] = CLI
    return e


def spec_error(tmp_path, text):
    path = tmp_path / "bad.yaml"
    path.write_text(textwrap.dedent(text))
    with pytest.raises(sweep.SpecError) as e:
        sweep.load(path)
    assert str(path) in str(e.value)
    return str(e.value)


# --- the spec ---------------------------------------------------------------

def test_the_grid_is_the_product_and_combinations_cross_it(tmp_path):
    route = tmp_path / "r.csv"
    route.write_text("0,0\n1,0\n")
    path = tmp_path / "s.yaml"
    path.write_text(textwrap.dedent(f"""
        grid:
          route: [builtin, "auto:20", "{route.name}"]
          seed: [1, 2]
          keys: {{max_particles: [100, 200]}}
        combinations:
          - {{label: both, sensors: "2d,3d"}}
          - {{label: planar, sensors: 2d, keys: {{planar: true}}}}
        """))
    s = sweep.load(path)
    assert len(s.runs) == 3 * 2 * 2 * 2
    assert len({r["id"] for r in s.runs}) == len(s.runs)
    assert len(s.maps) == 1  # one world, one resolution
    planar = [r for r in s.runs if r["label"] == "planar"]
    assert all(r["keys"] == {"max_particles": r["keys"]["max_particles"], "planar": True}
               for r in planar)
    assert {r["params"]["route"] for r in s.runs} == {"builtin", "auto:20", str(route)}
    assert set(s.swept) == {"route", "sensors", "seed", "max_particles", "planar", "label"}
    assert s.group_by == ["route", "sensors", "max_particles", "planar", "label"]
    # The ids depend on the numbers' causes only: same spec, same ids; a
    # changed route file, new ids for the runs on it.
    assert [r["id"] for r in sweep.load(path).runs] == [r["id"] for r in s.runs]
    route.write_text("0,0\n2,0\n")
    changed = {r["id"] for r in sweep.load(path).runs} ^ {r["id"] for r in s.runs}
    assert len(changed) == 2 * 8


def test_a_route_glob_expands_sorted_and_paths_take_environment_variables(tmp_path, monkeypatch):
    (tmp_path / "routes").mkdir()
    for n in ("b", "a"):
        (tmp_path / "routes" / f"{n}.csv").write_text("0,0\n1,0\n")
    monkeypatch.setenv("SWEEP_TEST_ROUTES", str(tmp_path / "routes"))
    path = tmp_path / "s.yaml"
    path.write_text('grid: {route: ["${SWEEP_TEST_ROUTES}/*.csv"]}\n')
    assert [r["params"]["route"] for r in sweep.load(path).runs] == [
        str(tmp_path / "routes" / "a.csv"), str(tmp_path / "routes" / "b.csv")]
    path.write_text('grid: {route: ["${SWEEP_TEST_NOT_SET:-routes}/a.csv"]}\n')
    assert sweep.load(path).runs[0]["params"]["route"] == str(tmp_path / "routes" / "a.csv")


@pytest.mark.parametrize("text, key, what", [
    ("grid: {seed: [1, -2]}", "grid.seed[1]", "must be an integer >= 0"),
    ("grid: {sead: [1]}", "grid.sead", "is unknown"),
    ("gird: {seed: 1}", "gird", "is unknown"),
    ("name: x", "grid", "is missing"),
    ("grid: {world: [house]}", "grid.world[0]", "names no world"),
    ("grid: {route: [nowhere/*.csv]}", "grid.route[0]", "matches no file"),
    ("grid: {backend: [gpu]}", "grid.backend[0]", "must be one of embree"),
    ("grid: {map_resolution: [0]}", "grid.map_resolution[0]", "must be > 0"),
    ("grid: {init_offset: [0.1, 0.2]}", "grid.init_offset[0]", "must be [dx, dy, dyaw]"),
    ("grid: {seed: []}", "grid.seed", "must list at least one value"),
    ("grid: {seed: [1]}\ncombinations: [{seed: 2}]", "combinations[0].seed", "also in the grid"),
    ("grid: {keys: {max_particles: [1]}}\ncombinations: [{keys: {max_particles: 2}}]",
     "combinations[0].keys.max_particles", "also in grid.keys"),
    ("grid: {seed: 1}\ncombinations: [{sensors: 2d}, {sensors: 2d}]", "combinations",
     "same run twice"),
    ("grid: {seed: 1}\nworlds: {house: {path: house.dae}}", "worlds.house.path",
     "does not exist"),
    ("grid: {seed: 1}\nworlds: {hills: {path: 'outdoor:100:1'}}", "worlds.hills.map_seed",
     "is missing"),
    ("grid: {seed: 1}\nrun: {threads: -1}", "run.threads", "must be an integer >= 0"),
    ("grid: {seed: 1}\nrun: {config: nope.yaml}", "run.config", "does not exist"),
    ("grid: {seed: 1}\nrun: {workers: 3}", "run.workers", "is unknown"),
    ("grid: {seed: [1, 2]}\nreport: {group_by: [sensor]}", "report.group_by[0]",
     "names no parameter"),
    ("grid: {seed: 1}\nreport: {metrics: []}", "report.metrics", "must be a list of metric"),
    ("grid: {keys: {particles: [5]}}", "keys", "--set: unknown key 'particles'"),
    ("grid: {keys: {max_particles: [100, many]}}", "keys", "'max_particles' must be an integer"),
    ("grid: {sensors: 2d, keys: {correction_sources.lidar.max_readings: 5}}", "keys",
     "'correction_sources.lidar' names no source (the sources: laser)"),
])
def test_a_bad_spec_names_the_file_and_the_key(tmp_path, text, key, what):
    message = spec_error(tmp_path, text)
    assert f"key '{key}'" in message and what in message, message


def test_a_spec_that_is_not_yaml_or_not_there_is_an_error(tmp_path):
    assert "invalid YAML" in spec_error(tmp_path, "grid: {seed: [1, 2}\n")
    with pytest.raises(sweep.SpecError, match="cannot read"):
        sweep.load(tmp_path / "missing.yaml")


def test_the_command_line_rejects_a_bad_spec_with_status_2(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("grid: {seed: [-1]}\n")
    done = subprocess.run([sys.executable, "-m", "incline.sweep", str(bad), "--out",
                           str(tmp_path / "o")], capture_output=True, text=True, env=env())
    assert done.returncode == 2
    assert "key 'grid.seed[0]' must be an integer >= 0" in done.stderr


def test_the_summary_is_an_error_without_a_successful_run():
    table = pd.DataFrame([{"id": "a", "status": "error: exit 1", "translation_mean_m": None}])
    with pytest.raises(ValueError, match="none of the 1 runs succeeded"):
        sweep.results.summarise(table, [], ["translation_mean_m"])
    ok = pd.DataFrame([{"id": "a", "status": "ok", "translation_mean_m": 0.1}])
    with pytest.raises(ValueError, match="report.metrics: translation_men_m is in no run"):
        sweep.results.summarise(ok, [], ["translation_men_m"])


def test_a_record_being_written_is_never_listed_as_a_record(tmp_path, monkeypatch):
    # A resumed sweep, the tests and users list DIR/runs/*.json; pathlib's
    # glob matches dot files, so the temporary file must not end in .json.
    seen = []
    real_replace = os.replace

    def spy(src, dst):
        seen.append(sorted(p.name for p in tmp_path.glob("*.json")))
        real_replace(src, dst)

    monkeypatch.setattr(tasks.os, "replace", spy)
    tasks.write_atomically(str(tmp_path / "abc.json"), {"id": "abc"})
    assert seen == [[]]
    assert json.loads((tmp_path / "abc.json").read_text()) == {"id": "abc"}
    with pytest.raises(TypeError):
        tasks.write_atomically(str(tmp_path / "bad.json"), {"x": object()})
    assert sorted(p.name for p in tmp_path.iterdir()) == ["abc.json"]


def test_the_shipped_specs_load(monkeypatch):
    smoke = sweep.load(SOURCE / "bench" / "sweeps" / "smoke.yaml")
    assert len(smoke.runs) >= 6 and len(smoke.maps) == 1
    assert len(sweep.load(SOURCE / "bench" / "sweeps" / "overhead.yaml").runs) == 20
    if not (SHARED / "worlds" / "simple_uneven_house.dae").exists():
        pytest.skip(f"shared data absent: {SHARED} (the paper specs need its world)")
    monkeypatch.setenv("INCLINE_SHARED_DATA", str(SHARED))
    paper = sweep.load(SOURCE / "bench" / "sweeps" / "paper.yaml")
    assert len(paper.runs) == 5 * 5  # five routes x (3 sensor sets, planar, octomap)
    assert {r["label"] for r in paper.runs} == {"embree", "planar", "octomap"}
    assert len(sweep.load(SOURCE / "bench" / "sweeps" / "throughput.yaml").runs) == 20
    recovery = sweep.load(SOURCE / "bench" / "sweeps" / "recovery.yaml")
    assert len(recovery.runs) == 5 * 2 * 2 * 2 and len(recovery.maps) == 2


# --- running ----------------------------------------------------------------

def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def children(pid):
    """PIDs whose parent is ``pid``."""
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(d))
    return out


def wait_for(predicate, timeout_s, what):
    t0 = time.monotonic()
    while not predicate():
        if time.monotonic() - t0 > timeout_s:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def sequential(spec, cache):
    """Each run of ``spec`` in this process, one after another."""
    out = {}
    for r in spec.runs:
        rec = tasks.evaluate_run(r, spec.maps[r["map"]], str(cache), spec.run_settings, CLI)
        assert rec["status"] == "ok", rec["status"]
        out[r["id"]] = rec["metrics"]
    return out


def test_a_worker_killed_mid_sweep_loses_no_run_and_repeats_none(tmp_path):
    """A real dask-scheduler and two dask-workers on 127.0.0.1; one worker is
    killed by PID while it runs an evaluation; every run's record is there
    once and equals the same run done sequentially."""
    need_cli()
    spec_path = write_spec(tmp_path, "killed", seeds="[1, 2, 3, 4, 5, 6, 7, 8]")
    spec = sweep.load(spec_path)
    assert len(spec.runs) == 8
    port = free_port()
    procs = []
    logs = open(tmp_path / "cluster.log", "w")
    try:
        procs.append(subprocess.Popen(
            ["dask-scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            stdout=logs, stderr=logs, env=env()))
        address = f"tcp://127.0.0.1:{port}"
        workers = [subprocess.Popen(
            ["dask-worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
             "--host", "127.0.0.1", "--name", f"w{i}"], stdout=logs, stderr=logs, env=env())
            for i in range(2)]
        procs += workers
        with distributed.Client(address, timeout=60) as c:
            c.wait_for_workers(2, timeout=60)
        out = tmp_path / "out"
        runner = subprocess.Popen(
            [sys.executable, "-m", "incline.sweep", str(spec_path), "--out", str(out),
             "--scheduler", address], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            text=True, env=env())
        procs.append(runner)
        # Kill worker 0 while it runs an evaluation (an incline child), after
        # at least one record is written.
        victim = workers[0]
        wait_for(lambda: (out / "runs").is_dir() and any((out / "runs").glob("*.json")), 120,
                 "the first record")
        wait_for(lambda: children(victim.pid), 60, "the victim's next run")
        orphans = children(victim.pid)
        victim.kill()
        victim.wait()
        text, _ = runner.communicate(timeout=300)
        assert runner.returncode == 0, text
        # The killed worker's evaluation did not outlive it.
        wait_for(lambda: not any(os.path.exists(f"/proc/{p}") for p in orphans), 10,
                 "the killed worker's run to end")
    finally:
        for p in procs:
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
        logs.close()
    files = sorted(p.stem for p in (out / "runs").glob("*.json"))
    assert files == sorted(r["id"] for r in spec.runs)
    table = pd.read_csv(out / "results.csv")
    assert sorted(table["id"]) == files  # once each
    assert (table["status"] == "ok").all()
    assert (table["threads"] == 1).all()  # incline --threads 1 capped each run
    survivors = {json.loads((out / "runs" / f"{i}.json").read_text())["worker"] for i in files}
    assert len(survivors) >= 1
    alone = sequential(spec, tmp_path / "seq_maps")
    for i in files:
        distributed_metrics = json.loads((out / "runs" / f"{i}.json").read_text())["metrics"]
        for k in ACCURACY:
            assert distributed_metrics[k] == alone[i][k], (i, k)


def test_an_interrupted_sweep_resumes_with_only_the_missing_runs(tmp_path):
    need_cli()
    spec_path = write_spec(tmp_path, "resume", seeds="[1, 2, 3, 4, 5, 6]")
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "incline.sweep", str(spec_path), "--out", str(out),
           "--workers", "1"]
    first = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             env=env())
    wait_for(lambda: len(list((out / "runs").glob("*.json"))) >= 2 if (out / "runs").is_dir()
             else False, 180, "two records")
    first.send_signal(signal.SIGINT)
    text, _ = first.communicate(timeout=120)
    assert first.returncode == 130, text
    assert "interrupted" in text
    kept = {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in (out / "runs").glob("*.json")}
    assert 2 <= len(kept) < 6, text
    second = subprocess.run(cmd, capture_output=True, text=True, env=env(), timeout=300)
    assert second.returncode == 0, second.stderr
    assert f"6 runs, {len(kept)} done before, {6 - len(kept)} to run" in second.stderr
    now = {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in (out / "runs").glob("*.json")}
    assert len(now) == 6
    for name, stamp in kept.items():
        assert now[name] == stamp, f"{name} was run again"
    assert len(pd.read_csv(out / "results.csv")) == 6
    # A third time there is nothing to do.
    third = subprocess.run(cmd, capture_output=True, text=True, env=env(), timeout=120)
    assert third.returncode == 0 and "6 done before, 0 to run" in third.stderr, third.stderr


def test_a_failed_run_is_recorded_and_the_sweep_goes_on(tmp_path):
    need_cli()
    # The second run's kidnap is long after its end: evaluate refuses it.
    spec_path = write_spec(tmp_path, "failing", seeds="1",
                           extra='kidnap: [null, "9000:1,0,0"]', group_by="[kidnap]")
    out = tmp_path / "out"
    table = sweep.run(spec_path, out, workers=1, quiet=True)
    assert len(table) == 2
    good, bad = table.iloc[0], table.iloc[1]
    assert pd.isna(good["kidnap"]) and bad["kidnap"] == "9000:1,0,0"
    assert good["status"] == "ok"
    assert bad["status"].startswith("error: exit 1: incline: error: kidnap at 9000"), bad["status"]
    assert pd.isna(bad["translation_mean_m"])
    summary = pd.read_csv(out / "summary.csv")
    row = summary[summary["kidnap"] == "9000:1,0,0"].iloc[0]
    assert row["runs"] == 0 and row["failed"] == 1
    assert pd.isna(row["translation_mean_m.mean"])  # no score from no data
    assert (out / "plots" / "distributions.png").stat().st_size > 0
    # The CLI's exit status says that a run failed; the failed one is run
    # again (and fails again), the good one is not.
    done = subprocess.run([sys.executable, "-m", "incline.sweep", str(spec_path), "--out",
                           str(out), "--workers", "1", "--quiet"], capture_output=True, text=True,
                          env=env(), timeout=300)
    assert done.returncode == 1
    assert "1 of 2 runs failed" in done.stderr
