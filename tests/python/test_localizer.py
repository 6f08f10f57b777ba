"""incline.Localizer driven step by step from Python: it converges on a
room it is fed scans of, is deterministic, and refuses bad input by name."""

import math

import numpy as np
import pytest

import incline

FLOOR_Z = -0.05  # the room's ground: its floor points' mean height (conftest.room_points)
LASER_MOUNT = np.array([0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 1.0])  # x y z qx qy qz qw
BEAMS = 360
ANGLE_MIN = -math.pi
ANGLE_INC = 2 * math.pi / BEAMS


def pose_xyyaw(x, y, yaw, z=FLOOR_Z):
    return np.array([x, y, z, 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)])


def config(**extra):
    c = {
        "seed": 3,
        "init_pose": {"x": -1.3, "y": -0.35, "z": FLOOR_Z, "roll": 0, "pitch": 0, "yaw": 0.05},
        "init_error_x": 0.3, "init_error_y": 0.3, "init_error_yaw": 0.1,
        "correction_sources": {"laser": {"type": "laser", "max_perception_distance": 10.0}},
    }
    c.update(extra)
    return c


def scan_from(caster, x, y, yaw):
    """The ranges a laser at the mount would measure from the true pose."""
    angles = ANGLE_MIN + ANGLE_INC * np.arange(BEAMS) + yaw
    directions = np.stack([np.cos(angles), np.sin(angles), np.zeros(BEAMS)], 1).astype(np.float32)
    origin = np.array([x, y, FLOOR_Z + 0.3], np.float32)
    ranges, statuses, _ = caster.cast(origin, directions, 10.0, voxel_centres=False)
    return np.where(statuses == incline.RayStatus.HIT, ranges, np.inf)


def drive(room, loc, seconds=6.0, odometry_scale=1.0, odometry_drift=0.0):
    """Drives along y = -0.2 from x = -1.5 at 0.5 m/s; returns the true end
    pose. The odometry reads ``odometry_scale`` times the distance and turns
    ``odometry_drift`` rad per metre (an arc)."""
    sensor = incline.RayCaster(room, threads=1)
    x = y = yaw = 0.0
    for k in range(int(seconds * 50) + 1):
        t = k / 50.0
        x, y, yaw = -1.5 + 0.5 * t, -0.2, 0.0
        s = odometry_scale * 0.5 * t  # the odometry's distance
        c = odometry_drift
        ox, oy = (math.sin(c * s) / c, (1.0 - math.cos(c * s)) / c) if c else (s, 0.0)
        assert loc.add_odometry(t, pose_xyyaw(-1.5 + ox, y + oy, c * s))
        if k % 5 == 0:
            loc.add_inclination(t, 0.0, 0.0)
            loc.add_scan(t, "laser", scan_from(sensor, x, y, yaw), ANGLE_MIN, ANGLE_INC,
                         range_max=10.0, base_to_sensor=LASER_MOUNT)
    return x, y, yaw


def test_converges_from_an_offset_start(room):
    loc = incline.Localizer(room, config())
    start_error = math.hypot(loc.pose[0, 3] - (-1.5), loc.pose[1, 3] - (-0.2))
    assert start_error > 0.15
    x, y, _ = drive(room, loc)
    pose, cov, quality = loc.estimate()
    assert math.hypot(pose[0, 3] - x, pose[1, 3] - y) < 0.08
    assert pose[2, 3] == pytest.approx(FLOOR_Z, abs=0.05)
    assert abs(math.atan2(pose[1, 0], pose[0, 0])) < 0.05
    assert 0.3 < quality <= 1.0
    assert loc.confident is (quality > 0.5)  # localized in a room: the returns fit too
    assert cov.shape == (6, 6) and np.allclose(cov, cov.T) and np.all(np.diag(cov) >= 0)
    particles, weights = loc.particles, loc.weights
    assert particles.shape == (weights.shape[0], 6)
    assert weights.sum() == pytest.approx(1.0)
    t = loc.timings
    assert t["correct"]["count"] >= 25 and t["predict"]["count"] > 0
    assert loc.last_correction_rays == BEAMS * weights.shape[0]
    assert loc.stamp == pytest.approx(6.0)
    assert loc.backend == "embree"


def test_the_odometrys_scale_is_calibrated_from_the_scans(room):
    # Odometry 10 % long in the room, whose walls hold the track: the filter
    # learns the scale (toward 1 / 1.1 = 0.91); with the calibration off it
    # reads 1.
    loc = incline.Localizer(room, config(odom_calibration_prior=1.0))
    x, y, _ = drive(room, loc, odometry_scale=1.1)
    assert 0.88 < loc.odometry_scale < 0.95
    pose, _, _ = loc.estimate()
    assert math.hypot(pose[0, 3] - x, pose[1, 3] - y) < 0.08
    off = incline.Localizer(room, config(odom_calibration=0.0))
    drive(room, off, odometry_scale=1.1)
    assert off.odometry_scale == 1.0


def test_the_odometrys_heading_drift_is_calibrated_from_the_scans(room):
    # Odometry that bends 0.03 rad per metre in the room, whose walls hold
    # the heading: the filter learns the drift (toward -0.03); off, it reads
    # (1, 0).
    loc = incline.Localizer(room, config(odom_heading_calibration_prior=1.0))
    x, y, _ = drive(room, loc, odometry_drift=0.03)
    turn_scale, drift = loc.odometry_heading
    assert -0.035 <= drift < -0.012
    assert turn_scale == pytest.approx(1.0, abs=0.05)  # it did not turn
    pose, _, _ = loc.estimate()
    assert math.hypot(pose[0, 3] - x, pose[1, 3] - y) < 0.08
    off = incline.Localizer(room, config(odom_heading_calibration=0.0))
    drive(room, off, odometry_drift=0.03)
    assert off.odometry_heading == (1.0, 0.0)


def test_same_seed_same_particles_on_one_thread_or_two(room):
    runs = []
    for threads in (1, 2):
        loc = incline.Localizer(room, config(), threads=threads)
        drive(room, loc, seconds=1.5)
        runs.append(loc.particles)
    np.testing.assert_array_equal(runs[0], runs[1])
    other = incline.Localizer(room, config(), seed=4)
    drive(room, other, seconds=1.5)
    assert not np.array_equal(runs[0], other.particles)


def test_config_from_a_yaml_file_and_overrides(room, tmp_path):
    path = tmp_path / "loc.yaml"
    path.write_text("seed: 7\nmax_particles: 80\nmin_particles: 20\n"
                    "correction_sources:\n  laser: {type: laser}\n")
    loc = incline.Localizer(room, path, backend="octomap")
    assert loc.backend == "octomap"
    assert loc.weights.shape == (80,)  # a cell of the default spread each: 4 x 4 x 5 > (min + max) / 2
    assert "max_particles: 80" in loc.config_yaml()


def test_poses_as_matrix_or_quaternion_are_the_same(room):
    a = incline.Localizer(room, config())
    b = incline.Localizer(room, config())
    yaw = 0.3
    m = np.eye(4)
    m[:2, :2] = [[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]]
    m[:3, 3] = [0.2, 0.1, FLOOR_Z]
    m0 = np.eye(4)
    m0[2, 3] = FLOOR_Z  # the same start as pose_xyyaw's: the same motion in z
    a.add_odometry(0.0, pose_xyyaw(0.0, 0.0, 0.0))
    b.add_odometry(0.0, m0)
    a.add_odometry(0.5, pose_xyyaw(0.2, 0.1, yaw))
    b.add_odometry(0.5, m)
    np.testing.assert_allclose(a.particles, b.particles, atol=1e-9)


def test_rejections_carry_reasons(room):
    loc = incline.Localizer(room, config())
    assert loc.add_odometry(1.0, pose_xyyaw(0, 0, 0)).accepted
    late = loc.add_odometry(0.5, pose_xyyaw(0, 0, 0))
    assert not late and "order" in late.reason
    empty = loc.add_scan(1.0, "laser", np.full(BEAMS, np.nan), ANGLE_MIN, ANGLE_INC)
    assert not empty.accepted and empty.reason


def test_bad_configs_raise_naming_the_key(room, tmp_path):
    with pytest.raises(incline.MapError, match="max_partcles"):
        incline.Localizer(room, config(max_partcles=10))
    with pytest.raises(incline.MapError, match="seed"):
        incline.Localizer(room, config(seed="one"))
    with pytest.raises(ValueError, match="correction_sources"):
        incline.Localizer(room, {"seed": 1})
    with pytest.raises(ValueError, match="min_particles|max_particles"):
        incline.Localizer(room, config(min_particles=300, max_particles=100))
    with pytest.raises(FileNotFoundError, match="nothere.yaml"):
        incline.Localizer(room, tmp_path / "nothere.yaml")
    with pytest.raises(ValueError, match="backend"):
        incline.Localizer(room, config(), backend="optix")
    with pytest.raises(TypeError, match="config"):
        incline.Localizer(room, 42)


def test_bad_inputs_raise_naming_the_argument(room):
    loc = incline.Localizer(room, config())
    with pytest.raises(ValueError, match="sensor|laser2"):
        loc.add_scan(0.0, "laser2", np.ones(BEAMS), ANGLE_MIN, ANGLE_INC)
    with pytest.raises(ValueError, match="pointcloud|laser"):
        loc.add_cloud(0.0, "laser", np.ones((10, 3)))
    with pytest.raises(ValueError, match="^t:"):
        loc.add_odometry(float("nan"), np.eye(4))
    with pytest.raises(ValueError, match="^pose:.*non-finite"):
        loc.add_odometry(0.0, np.full((4, 4), np.nan))
    with pytest.raises(ValueError, match="^pose:.*rotation"):
        loc.add_odometry(0.0, np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="^pose:.*4x4"):
        loc.add_odometry(0.0, np.zeros(3))
    with pytest.raises(ValueError, match="^pose:.*quaternion"):
        loc.add_odometry(0.0, np.zeros(7))
    with pytest.raises(ValueError, match="^ranges:"):
        loc.add_scan(0.0, "laser", np.ones((2, 3)), ANGLE_MIN, ANGLE_INC)
    with pytest.raises(ValueError, match="^points:"):
        loc.add_cloud(0.0, "laser", np.ones((10, 2)))
    with pytest.raises(ValueError, match="^roll:"):
        loc.add_inclination(0.0, float("inf"), 0.0)
    with pytest.raises(ValueError, match="^base_to_sensor:"):
        loc.add_scan(0.0, "laser", np.ones(BEAMS), ANGLE_MIN, ANGLE_INC,
                     base_to_sensor=np.ones(5))


def test_global_localization_from_python(room):
    # Started far from the truth, then told it knows nothing: the first scan
    # is searched for over the room, and the estimate ends on the truth.
    loc = incline.Localizer(room, config(init_pose={"x": 2.0, "y": 2.0, "z": FLOOR_Z,
                                                    "roll": 0, "pitch": 0, "yaw": 2.5}))
    loc.reset_global()
    x, y, _ = drive(room, loc, seconds=3.0)
    pose, _, _ = loc.estimate()
    assert math.hypot(pose[0, 3] - x, pose[1, 3] - y) < 0.1
    assert loc.recoveries >= 1
    modes = loc.modes
    assert modes and modes[0]["pose"].shape == (4, 4) and modes[0]["covariance"].shape == (6, 6)
    assert modes[0]["weight"] == max(m["weight"] for m in modes)
    assert sum(m["particles"] for m in modes) == len(loc.weights)
    assert np.allclose(modes[0]["pose"][:3, 3], pose[:3, 3])  # estimate() is the heaviest mode
    # The same from the configuration.
    glob = incline.Localizer(room, config(init="global"))
    x, y, _ = drive(room, glob, seconds=3.0)
    pose, _, _ = glob.estimate()
    assert math.hypot(pose[0, 3] - x, pose[1, 3] - y) < 0.1
