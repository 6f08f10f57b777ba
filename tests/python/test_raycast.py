"""incline.RayCaster: exact answers, both backends agree, columns in place,
the GIL released, errors naming the argument."""

import threading
import time

import numpy as np
import pytest

import incline
from conftest import box_points, room_points

HIT = incline.RayStatus.HIT


@pytest.fixture(scope="module")
def wall_map():
    """A wall of voxels x in [2.0, 2.2), y and z in [-1, 1)."""
    return incline.Map.build(box_points((2.0, -1.0, -1.0), (2.2, 1.0, 1.0)), resolution=0.1,
                             seed=(2.05, 0.05))


def random_rays(n, seed=3):
    rng = np.random.default_rng(seed)
    origins = np.zeros((n, 3), np.float32)
    origins[:, :2] = rng.uniform(-2.0, 2.0, size=(n, 2))
    origins[:, 2] = rng.uniform(0.2, 1.0, size=n)
    directions = rng.normal(size=(n, 3)).astype(np.float32)
    return origins, directions


@pytest.mark.parametrize("backend", incline.backends())
def test_wall_at_a_known_distance(wall_map, backend):
    caster = incline.RayCaster(wall_map, backend=backend, threads=2)
    origins = np.array([[0.0, 0.05, 0.05], [0.5, -0.35, 0.25], [0.0, 0.05, 0.05]], np.float32)
    directions = np.array([[1, 0, 0], [2, 0, 0], [-1, 0, 0]], np.float32)  # need not be unit
    ranges, statuses, centres = caster.cast(origins, directions, 10.0)
    assert list(statuses) == [HIT, HIT, incline.RayStatus.NO_HIT]
    assert ranges[:2] == pytest.approx([2.0, 1.5], abs=1e-5)
    assert ranges[2] == pytest.approx(10.0)  # no hit: the max range
    assert centres[0] == pytest.approx([2.05, 0.05, 0.05], abs=1e-5)
    assert centres[1] == pytest.approx([2.05, -0.35, 0.25], abs=1e-5)
    assert np.isnan(centres[2]).all()
    assert caster.backend == backend and caster.resolution == pytest.approx(0.1)
    info = caster.build_info()
    assert info["primitives"] > 0 and info["memory_bytes"] > 0


def test_backends_agree_ray_for_ray(room):
    origins, directions = random_rays(20000)
    embree = incline.RayCaster(room, "embree").cast(origins, directions, 8.0)
    octomap = incline.RayCaster(room, "octomap").cast(origins, directions, 8.0)
    assert (embree[1] == HIT).mean() > 0.5
    same = embree[1] == octomap[1]
    assert same.mean() >= 0.9999
    both = same & (embree[1] == HIT)
    assert np.abs(embree[0][both] - octomap[0][both]).max() < 1e-3
    assert (np.abs(embree[2][both] - octomap[2][both]).max(axis=1) < 1e-4).mean() >= 0.9999


def test_same_answers_as_cast_ray(room):
    caster = incline.RayCaster(room)
    origins, directions = random_rays(200, seed=5)
    _, statuses, centres = caster.cast(origins, directions, 6.0)
    for i in range(200):
        hit, end = caster.cast_ray(origins[i], directions[i], 6.0)
        # castRay also answers true, with that voxel, for an origin inside one.
        assert hit == (statuses[i] in (HIT, incline.RayStatus.ORIGIN_OCCUPIED))
        if hit:
            assert end == pytest.approx(centres[i], abs=1e-5)


def test_broadcast_origin_per_ray_range_and_no_centres(room):
    caster = incline.RayCaster(room)
    _, directions = random_rays(3000)
    origin = np.array([0.1, 0.2, 0.5], np.float32)
    full = caster.cast(np.tile(origin, (3000, 1)), directions, 5.0)
    single = caster.cast(origin, directions, 5.0)
    for a, b in zip(full, single):
        np.testing.assert_array_equal(a, b)
    per_ray = np.full(3000, 5.0, np.float32)
    per_ray[::2] = 0.5
    ranges, statuses, centres = caster.cast(origin, directions, per_ray, voxel_centres=False)
    assert centres is None
    assert (ranges[::2][statuses[::2] == HIT] <= 0.5 + 1e-6).all()
    np.testing.assert_array_equal(statuses[1::2], full[1][1::2])
    # Python lists are converted (a copy).
    lists = caster.cast(origin.tolist(), directions[:10].tolist(), 5.0)
    np.testing.assert_array_equal(lists[1], full[1][:10])


def test_invalid_rays_are_statuses_not_errors(room):
    caster = incline.RayCaster(room)
    origins = np.array([[np.nan, 0, 0.5], [0, 0, 0.5], [0, 0, 0.5], [500000, 0, 0]], np.float32)
    directions = np.array([[1, 0, 0], [0, 0, 0], [1, 0, 0], [1, 0, 0]], np.float32)
    _, statuses, _ = caster.cast(origins, directions, np.array([5, 5, -1, 5], np.float32))
    assert list(statuses[:3]) == [incline.RayStatus.INVALID_RAY] * 3
    assert statuses[3] == incline.RayStatus.ORIGIN_OUTSIDE_MAP
    empty = caster.cast(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32))
    assert [a.shape[0] for a in empty] == [0, 0, 0]


def test_inputs_are_read_in_place_or_refused(room):
    caster = incline.RayCaster(room)
    origins, directions = random_rays(100)
    with pytest.raises(ValueError, match=r"origins: expected a float32 array, got float64"):
        caster.cast(origins.astype(np.float64), directions)
    with pytest.raises(ValueError, match=r"directions: .*not C-contiguous"):
        caster.cast(origins, np.asfortranarray(directions))
    with pytest.raises(ValueError, match=r"directions: expected shape \(N, 3\)"):
        caster.cast(origins, directions[:, :2].copy())
    with pytest.raises(ValueError, match=r"origins: 99 rows for 100 directions"):
        caster.cast(origins[:99], directions)
    with pytest.raises(ValueError, match="max_range"):
        caster.cast(origins, directions, np.ones(100, np.float64))
    with pytest.raises(ValueError, match="max_range"):
        caster.cast(origins, directions, np.ones(7, np.float32))
    # Not pybind11's generic "Unable to cast": the argument and what it got.
    with pytest.raises(ValueError, match=r"max_range: expected a number or a float32 array, got str"):
        caster.cast(origins, directions, "30")
    with pytest.raises(ValueError, match=r"max_range: .* got NoneType"):
        caster.cast(origins, directions, None)
    assert caster.cast(origins, directions, 30)[0].shape == (100,)  # an int is a number
    with pytest.raises(ValueError, match="origin"):
        caster.cast_ray([0, 0], [1, 0, 0])


def test_bad_construction_raises_value_errors(room, tmp_path):
    with pytest.raises(ValueError, match=r"backend: unknown backend 'optix' \(known: "):
        incline.RayCaster(room, backend="optix")
    with pytest.raises(ValueError, match="threads"):
        incline.RayCaster(room, threads=-1)
    room.save(tmp_path / "room.yaml")
    flat = incline.Map.load(tmp_path / "room.yaml", octomap=False)
    with pytest.raises(ValueError, match="map: has no OctoMap"):
        incline.RayCaster(flat)


def test_the_caster_keeps_its_map_alive():
    m = incline.Map.build(room_points(), resolution=0.1, seed=(0.0, 0.0))
    caster = incline.RayCaster(m, "octomap")  # reads the map's octree on every cast
    del m
    origins, directions = random_rays(1000)
    assert (caster.cast(origins, directions, 8.0)[1] == HIT).mean() > 0.5


def test_the_gil_is_released_while_casting(room):
    # One slow cast in a thread; the main thread keeps running Python. With
    # the GIL held the main thread would stall for the whole cast.
    caster = incline.RayCaster(room, "octomap", threads=1)
    origins, directions = random_rays(400000)
    done = {}

    def work():
        t0 = time.perf_counter()
        caster.cast(origins, directions, 8.0)
        done["s"] = time.perf_counter() - t0

    worker = threading.Thread(target=work)
    worker.start()
    last, gap = time.perf_counter(), 0.0
    while worker.is_alive():
        now = time.perf_counter()
        gap, last = max(gap, now - last), now
    worker.join()
    assert done["s"] > 0.2, "the cast was too short to tell"
    assert gap < done["s"] / 2, (gap, done["s"])


def test_threads_give_identical_answers(room):
    origins, directions = random_rays(20000, seed=9)
    one = incline.RayCaster(room, threads=1).cast(origins, directions, 8.0)
    two = incline.RayCaster(room, threads=2).cast(origins, directions, 8.0)
    for a, b in zip(one, two):
        np.testing.assert_array_equal(a, b)


def test_terrain_backend_reads_walls_at_their_voxels_mid_plane(wall_map):
    """'terrain' (Embree, the ground from the elevation grid, faces inset half
    a voxel) is not the exact contract: the wall reads half a voxel farther."""
    caster = incline.RayCaster(wall_map, backend="terrain", threads=1)
    assert "terrain" not in incline.backends()  # backends() lists the exact ones
    ranges, statuses, _ = caster.cast(np.array([[0.0, 0.05, 0.05]], np.float32),
                                      np.array([[1, 0, 0]], np.float32), 10.0)
    assert statuses[0] == HIT
    assert ranges[0] == pytest.approx(2.05, abs=1e-4)
