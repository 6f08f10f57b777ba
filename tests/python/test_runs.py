"""Runs, simulate, localize and evaluate from Python, against the CLI."""

import json

import numpy as np
import pytest

import incline
from conftest import cli_json, run_cli, write_yard_obj

ROUTE = np.array([[-7.0, -7.0], [-1.0, -7.0], [0.0, -1.0]])


@pytest.fixture(scope="module")
def yard(tmp_path_factory):
    d = tmp_path_factory.mktemp("yard")
    obj = write_yard_obj(d / "yard.obj")
    route = d / "route.csv"
    route.write_text("x,y\n" + "\n".join(f"{x},{y}" for x, y in ROUTE) + "\n")
    return obj, route


@pytest.fixture(scope="module")
def yard_map(yard, tmp_path_factory):
    m = incline.Map.build(yard[0], resolution=0.2, seed=tuple(ROUTE[0]))
    path = tmp_path_factory.mktemp("map") / "yard.yaml"
    m.save(path)
    return path


def test_simulate_writes_and_reads_back(yard, tmp_path):
    run = incline.simulate(world=yard[0], route=ROUTE, sensors="2d,3d", seed=2)
    assert [s["name"] for s in run.sensors] == ["laser", "lidar"]
    assert [s["type"] for s in run.sensors] == ["laser", "pointcloud"]
    assert run.sensors[0]["beams"] == 1081
    assert run.duration > 10 and len(run) == len(run.scan_stamps) == len(run.scan_sensors)
    assert run.odometry.shape[1] == 8 and run.ground_truth.shape[1] == 8
    assert run.imu.shape[1] == 3
    assert np.all(np.diff(run.scan_stamps) >= 0)
    run.write(tmp_path / "run")
    back = incline.Run.read(tmp_path / "run")
    np.testing.assert_allclose(back.odometry, run.odometry, atol=1e-6)
    np.testing.assert_allclose(back.ground_truth, run.ground_truth, atol=1e-6)
    np.testing.assert_allclose(back.imu, run.imu, atol=1e-6)
    for i in (0, 1, len(run) - 1):
        np.testing.assert_array_equal(back.scan(i), run.scan(i))
    assert back.scan(1).ndim == 2 if back.scan_sensors[1] == "lidar" else back.scan(1).ndim == 1
    with pytest.raises(IndexError):
        run.scan(len(run))
    # Same seed, same run: as the CLI simulates it.
    done = run_cli("simulate", "--world", yard[0], "--route", yard[1], "--sensors", "2d,3d",
                   "--seed", 2, "--out", tmp_path / "cli_run")
    assert done.returncode == 0, done.stderr
    cli = incline.Run.read(tmp_path / "cli_run")
    np.testing.assert_allclose(cli.ground_truth, run.ground_truth, atol=1e-6)
    np.testing.assert_array_equal(cli.scan(5), run.scan(5))


def test_a_run_built_in_python_round_trips(tmp_path):
    run = incline.Run()
    run.world = "my robot"
    run.add_sensor("front", "laser", base_to_sensor=[0.2, 0, 0.3, 0, 0, 0, 1], angle_min=-1.0,
                   angle_increment=0.5, beams=5, range_max=20.0)
    run.add_sensor("top", "pointcloud", rate_hz=5.0)
    t = np.arange(0.0, 2.0, 0.1)
    odom = np.zeros((len(t), 8))
    odom[:, 0], odom[:, 1], odom[:, 7] = t, 0.5 * t, 1.0
    run.odometry = odom
    run.ground_truth = odom
    run.imu = np.stack([t, 0.01 * t, -0.02 * t], 1)
    run.add_scan(0.1, "front", [1.0, 2.0, np.nan, np.inf, 5.0])
    run.add_scan(0.2, "top", np.array([[1, 2, 3], [4, 5, 6]], np.float32))
    run.add_scan(0.4, "top", np.zeros((0, 3)))  # an empty cloud is a scan too
    run.write(tmp_path / "run")
    back = incline.Run.read(tmp_path / "run")
    assert back.world == "my robot" and len(back) == 3
    assert back.scan(2).shape == (0, 3)
    assert back.sensors[0]["base_to_sensor"][0, 3] == pytest.approx(0.2)
    assert back.sensors[1]["rate_hz"] == pytest.approx(5.0)
    ranges = back.scan(0)
    assert ranges[:2].tolist() == [1.0, 2.0] and np.isnan(ranges[2]) and np.isinf(ranges[3])
    np.testing.assert_array_equal(back.scan(1), [[1, 2, 3], [4, 5, 6]])
    np.testing.assert_allclose(back.odometry, odom, atol=1e-9)
    np.testing.assert_allclose(back.imu, run.imu, atol=1e-9)


def test_bad_run_input_raises_naming_it(tmp_path):
    run = incline.Run()
    run.add_sensor("front", "laser", angle_increment=0.1, beams=3)
    with pytest.raises(ValueError, match="^data: 2 ranges for a laser of 3 beams"):
        run.add_scan(0.0, "front", [1.0, 2.0])
    with pytest.raises(ValueError, match="unknown sensor 'back'.*front"):
        run.add_scan(0.0, "back", [1.0, 2.0, 3.0])
    run.add_scan(1.0, "front", [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="^t: scans must be added in time order"):
        run.add_scan(0.5, "front", [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="^type: unknown sensor type 'radar'"):
        run.add_sensor("r", "radar")
    with pytest.raises(ValueError, match="^name: the run already has"):
        run.add_sensor("front", "pointcloud")
    with pytest.raises(ValueError, match=r"^odometry: expected shape \(N, 8\)"):
        run.odometry = np.zeros((3, 7))
    with pytest.raises(ValueError, match="^odometry: row 1 goes back in time"):
        run.odometry = np.array([[1, 0, 0, 0, 0, 0, 0, 1], [0, 0, 0, 0, 0, 0, 0, 1.0]])
    with pytest.raises(ValueError, match="^imu: row 0 is not finite"):
        run.imu = [[np.nan, 0, 0]]
    with pytest.raises(FileNotFoundError):
        incline.Run.read(tmp_path / "nothere")
    run.write(tmp_path / "run")
    odo = tmp_path / "run" / "odometry.csv"
    odo.write_text(odo.read_text() + "3.0,1,2\n")
    with pytest.raises(incline.RunError, match=r"odometry\.csv:\d+"):
        incline.Run.read(tmp_path / "run")


def test_tum_round_trip(tmp_path):
    rows = np.array([[0.0, 1, 2, 3, 0, 0, 0, 1], [0.5, 1.5, 2, 3, 0, 0, 0.7071068, 0.7071068]])
    incline.write_tum(tmp_path / "t.tum", rows)
    np.testing.assert_allclose(incline.read_tum(tmp_path / "t.tum"), rows, atol=1e-6)
    with pytest.raises(FileNotFoundError):
        incline.read_tum(tmp_path / "none.tum")
    with pytest.raises(ValueError, match="^trajectory:"):
        incline.write_tum(tmp_path / "t.tum", rows[:, :7])


def same_results(a, b):
    """Everything but wall-clock figures."""
    timing = ("ms", "wall_s", "realtime_factor", "total_s", "simulate_s", "map_s", "setup_s",
              "build_s", "rss")
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            if not any(s in k for s in timing):
                same_results(a[k], b[k])
    else:
        assert a == b


def test_localize_matches_the_cli(yard, yard_map, tmp_path):
    incline.simulate(world=yard[0], route=yard[1], sensors="2d", seed=4, out=tmp_path / "run")
    cli = cli_json(tmp_path, "localize", "--map", yard_map, "--run", tmp_path / "run", "--quiet")
    by_path = incline.localize(yard_map, tmp_path / "run", out=tmp_path / "out")
    same_results(by_path, cli)
    assert (tmp_path / "out" / "trajectory.tum").exists()
    assert json.loads((tmp_path / "out" / "summary.json").read_text())["backend"] == "terrain"
    by_object = incline.localize(incline.Map.load(yard_map), incline.Run.read(tmp_path / "run"))
    same_results({k: v for k, v in by_object.items() if k not in ("map", "run")},
                 {k: v for k, v in cli.items() if k not in ("map", "run")})
    assert by_path["metrics"]["translation_mean_m"] < 0.2
    with pytest.raises(ValueError, match="both as objects or both as paths"):
        incline.localize(incline.Map.load(yard_map), tmp_path / "run")


def test_evaluate_matches_the_cli_and_reports_progress(yard, tmp_path):
    args = dict(world=yard[0], route=yard[1], sensors="2d", seed=5, map_resolution=0.2)
    cli = cli_json(tmp_path, "evaluate", "--world", yard[0], "--route", yard[1], "--sensors",
                   "2d", "--seed", 5, "--map-resolution", 0.2, "--quiet")
    seen = []
    got = incline.evaluate(**args, progress=seen.append, plots=tmp_path / "plots",
                           report=tmp_path / "page")
    same_results({k: v for k, v in got.items() if k != "route"},
                 {k: v for k, v in cli.items() if k != "route"})
    for key in ("translation_mean_m", "translation_max_m", "yaw_mean_rad", "yaw_max_rad",
                "correct_ms_mean", "realtime_factor"):
        assert isinstance(got[key], float), key
    assert got["translation_mean_m"] < 0.2
    assert seen and seen == sorted(seen) and seen[-1] == pytest.approx(1.0)
    assert (tmp_path / "plots" / "trajectory.png").exists()
    page = (tmp_path / "page" / "report.html").read_text()
    assert "window.INCLINE = " in page and "uPlot" in page and "</html>" in page
    # The route as an array gives the same run.
    as_array = incline.evaluate(**{**args, "route": ROUTE})
    assert as_array["translation_mean_m"] == got["translation_mean_m"]


def test_evaluate_with_the_mesh_oracle(yard):
    # The filter casts against the world's triangles: the same pipeline, no map error.
    got = incline.evaluate(world=yard[0], route=yard[1], sensors="2d", seed=5,
                           map_resolution=0.2, backend="mesh")
    assert got["backend"] == "mesh" and got["replay"]["corrections"] > 50
    assert got["translation_mean_m"] < 0.2


def test_evaluate_takes_the_configs_backend_unless_told(yard, tmp_path):
    config = tmp_path / "terrain.yaml"
    config.write_text("backend: terrain\ncorrection_sources:\n  laser: {type: laser}\n")
    args = dict(world=yard[0], route=yard[1], sensors="2d", seed=5, map_resolution=0.2,
                config=config)
    assert incline.evaluate(**args)["backend"] == "terrain"
    assert incline.evaluate(**args, backend="embree")["backend"] == "embree"


def test_evaluate_from_a_preset(yard, tmp_path):
    args = dict(world=yard[0], route=yard[1], sensors="2d", seed=5, map_resolution=0.2)
    paper = incline.evaluate(**args, preset="paper")
    assert paper["preset"] == "paper" and paper["backend"] == "embree"  # the preset's backend
    default = incline.evaluate(**args)
    assert default["preset"] == "default" and default["backend"] == "terrain"
    assert paper["translation_mean_m"] != default["translation_mean_m"]
    with pytest.raises(ValueError, match="unknown preset 'fast'"):
        incline.evaluate(**args, preset="fast")
    config = tmp_path / "laser.yaml"
    config.write_text("correction_sources:\n  laser: {type: laser}\n")
    with pytest.raises(ValueError, match="not both"):
        incline.evaluate(**args, preset="paper", config=config)


def test_evaluate_with_overrides_is_the_cli_with_set(yard, tmp_path):
    args = dict(world=yard[0], route=yard[1], sensors="2d", seed=5, map_resolution=0.2)
    got = incline.evaluate(**args, overrides={"max_particles": 120, "backend": "embree",
                                              "correction_sources.laser.effective_readings": 40})
    cli = cli_json(tmp_path, "evaluate", "--world", yard[0], "--route", yard[1], "--sensors",
                   "2d", "--seed", 5, "--map-resolution", 0.2, "--quiet",
                   "--set", "max_particles=120", "--set", "backend=\"embree\"",
                   "--set", "correction_sources.laser.effective_readings=40")
    assert got["set"] == cli["set"] == ["max_particles=120", 'backend="embree"',
                                        "correction_sources.laser.effective_readings=40"]
    assert got["backend"] == "embree"  # the key, over the default preset's terrain
    assert got["translation_mean_m"] == cli["translation_mean_m"]
    assert got["translation_mean_m"] != incline.evaluate(**args)["translation_mean_m"]
    with pytest.raises(ValueError, match="--set: unknown key 'particles'"):
        incline.evaluate(**args, overrides={"particles": 5})
    with pytest.raises(ValueError, match="'max_particles' must be an integer"):
        incline.evaluate(**args, overrides={"max_particles": "many"})
    with pytest.raises(TypeError, match="overrides: expected a dict"):
        incline.evaluate(**args, overrides=["max_particles=5"])


def test_evaluate_errors(yard, tmp_path):
    with pytest.raises(ValueError, match="sensors: unknown sensor 'sonar'"):
        incline.evaluate(world=yard[0], route=yard[1], sensors="sonar")
    with pytest.raises(FileNotFoundError, match="world"):
        incline.evaluate(world=tmp_path / "none.obj", route=yard[1])
    with pytest.raises(ValueError, match="unknown backend 'optix'"):
        incline.evaluate(world=yard[0], route=yard[1], sensors="2d", backend="optix")
    with pytest.raises(ValueError, match="init_offset"):
        incline.evaluate(world=yard[0], route=yard[1], init_offset=(0.1, 0.2))
    with pytest.raises(ValueError, match="route"):
        incline.evaluate(world=yard[0], route=np.zeros((1, 2)))

    def stop(fraction):
        raise KeyboardInterrupt("stopped by the caller")

    with pytest.raises(KeyboardInterrupt, match="stopped by the caller"):
        incline.evaluate(world=yard[0], route=yard[1], sensors="2d", map_resolution=0.2,
                         progress=stop)


def test_evaluate_kidnap_and_global(yard):
    args = dict(world=yard[0], route=yard[1], sensors="2d", seed=5, map_resolution=0.2)
    got = incline.evaluate(**args, kidnaps=[(8.0, 0.8, -0.6, 0.2)])
    (kidnap,) = got["kidnaps"]
    # In the open yard the quality falls by a third, not under its threshold:
    # the recovery's relative rule finds it all the same.
    assert kidnap["t"] == 8.0 and kidnap["error_after_m"] > 0.5
    assert kidnap["recovery_s"] is not None and got["replay"]["recoveries"] >= 1
    with pytest.raises(ValueError, match=r"kidnaps: expected \(t, dx, dy, dyaw\)"):
        incline.evaluate(**args, kidnaps=[(8.0, 0.8)])
    glob = incline.evaluate(**{**args, "route": "auto:25"}, start="random",
                            global_localization=True)
    assert glob["init"] == "global" and glob["start"] == "random"
    assert glob["global_converged_s"] is not None
    with pytest.raises(ValueError, match="a random start needs an auto route"):
        incline.evaluate(**args, start="random")
