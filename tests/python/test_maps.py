"""incline.Map: build, layers, lookups, save/load, info, errors."""

import math

import numpy as np
import pytest

import incline
from conftest import cli_json, room_points, shared_map, write_yard_obj


def test_built_room_has_its_floor_walls_and_boxes(room):
    assert room.has_octomap
    assert room.resolution == pytest.approx(0.1)
    # Floor points at z = -0.075 and -0.025: the ground is their mean height in its voxel.
    z, status = room.ground_at((0.3, -0.4))
    assert status == 0 and z == pytest.approx(-0.05, abs=1e-4)
    # A box rising into the robot's height is an obstacle, at the floor's elevation.
    z, status = room.ground_at((1.3, 1.2))
    assert status == 1
    occ = room.occupancy
    traversable = room.traversable
    assert occ.dtype == np.int8 and occ.shape == room.shape
    assert traversable.sum() > 0.8 * (5.8 / 0.1) ** 2 - 200  # most of the inside
    # Off the map.
    z, status = room.ground_at((50.0, 0.0))
    assert status == 2 and math.isnan(z)


def test_height_at_many_points_matches_single_lookups(room):
    xy = np.array([[0.3, -0.4], [2.0, 2.0], [-1.0, 0.5], [100.0, 100.0]])
    z = room.height_at(xy)
    assert z.dtype == np.float32 and z.shape == (4,)
    for i in range(4):
        single = room.height_at(xy[i])
        assert (math.isnan(single) and math.isnan(z[i])) or single == z[i]


def test_layers_are_views_of_the_map(room):
    m = incline.Map.build(room_points(), resolution=0.1, seed=(0.0, 0.0))
    ele = m.elevation
    assert ele.dtype == np.float32 and ele.shape == m.shape
    assert not ele.flags.owndata
    # Row 0 is the lowest y: the cell under (x, y) is (row, col) from the origin.
    ox, oy, _ = m.origin
    col = int((0.3 - ox) / m.resolution)
    row = int((-0.4 - oy) / m.resolution)
    assert ele[row, col] == pytest.approx(m.height_at((0.3, -0.4)))
    # Read-only: a Localizer built on the map reads these layers.
    with pytest.raises(ValueError, match="read-only"):
        ele[row, col] = 0.25
    with pytest.raises(ValueError, match="read-only"):
        m.occupancy[0, 0] = 100
    before = float(ele[row, col])
    del m  # the view keeps the map alive
    assert ele[row, col] == before


def test_with_layers_makes_a_changed_copy(room):
    ox, oy, _ = room.origin
    col = int((0.3 - ox) / room.resolution)
    row = int((-0.4 - oy) / room.resolution)
    ele = room.elevation.copy()
    ele[row, col] = 0.25
    occ = room.occupancy.copy()
    occ[row, col] = 100
    changed = room.with_layers(elevation=ele, occupancy=occ)
    assert changed.height_at((0.3, -0.4)) == pytest.approx(0.25)
    assert changed.occupancy[row, col] == 100
    assert room.height_at((0.3, -0.4)) != pytest.approx(0.25)  # the original is as it was
    assert changed.has_octomap == room.has_octomap
    same = room.with_layers()
    assert np.array_equal(same.occupancy, room.occupancy)
    with pytest.raises(ValueError, match="occupancy: values must be 0"):
        room.with_layers(occupancy=np.full(room.shape, 7))
    with pytest.raises(ValueError, match="elevation: expected shape"):
        room.with_layers(elevation=np.zeros((2, 2)))
    with pytest.raises(ValueError, match="elevation: holds an infinite"):
        room.with_layers(elevation=np.full(room.shape, np.inf))


def test_save_and_load_round_trip(room, tmp_path):
    room.save(tmp_path / "room.yaml")
    for name in ("room.yaml", "room.pgm", "room_ele.pgm", "room_octo.ot"):
        assert (tmp_path / name).exists(), name
    back = incline.Map.load(tmp_path / "room.yaml")
    assert back.shape == room.shape and back.origin == pytest.approx(room.origin)
    a, b = room.elevation, back.elevation
    known = ~np.isnan(a)  # the format stores no NaN: unknown lives in the occupancy layer
    assert np.array_equal(room.occupancy == -1, back.occupancy == -1)
    # 8-bit elevation: one quantisation step of the finite range at most.
    step = (np.nanmax(a) - np.nanmin(a)) / 255 if np.nanmax(a) > np.nanmin(a) else 1e-6
    assert np.max(np.abs(a[known] - b[known])) <= step + 1e-6
    assert np.array_equal(room.occupancy == 100, back.occupancy == 100)
    info_a, info_b = room.info(), back.info()
    assert info_a["octomap"]["occupied_leaves"] == info_b["octomap"]["occupied_leaves"]
    no_octo = incline.Map.load(tmp_path / "room.yaml", octomap=False)
    assert not no_octo.has_octomap and "octomap" not in no_octo.info()


def test_info_matches_the_cli(room, tmp_path):
    room.save(tmp_path / "room.yaml")
    from_cli = cli_json(tmp_path, "map", "info", tmp_path / "room.yaml")
    from_python = incline.Map.load(tmp_path / "room.yaml").info()
    assert from_cli.pop("map") == str(tmp_path / "room.yaml")
    assert from_python == from_cli


def test_info_of_a_shared_map_matches_the_cli(tmp_path):
    path = shared_map("home")
    assert incline.Map.load(path).info() == {
        k: v for k, v in cli_json(tmp_path, "map", "info", path).items() if k != "map"}


def test_build_from_a_mesh_file_as_the_cli(tmp_path):
    obj = write_yard_obj(tmp_path / "yard.obj")
    m = incline.Map.build(obj, resolution=0.2, seed=(0.0, -5.0))
    assert m.has_octomap
    # The ramp climbs from 0 at x = 2 to 0.8 m at x = 6.
    assert m.height_at((4.0, 0.0)) == pytest.approx(0.4, abs=0.15)
    assert m.height_at((-8.0, -8.0)) == pytest.approx(0.0, abs=0.1)
    done = __import__("conftest").run_cli("map", "build", "--input", obj, "--resolution", 0.2,
                                          "--seed", "0,-5", "--out", tmp_path / "cli.yaml")
    assert done.returncode == 0, done.stderr
    cli = incline.Map.load(tmp_path / "cli.yaml")
    assert cli.shape == m.shape
    assert np.array_equal(cli.traversable, m.traversable)


def test_a_deck_over_the_ground_is_a_second_level(tmp_path):
    # A 2 m deck over the yard's ground, reached by a slab ramp with room
    # under its upper half: at (0, 0) the ground and the deck are both levels.
    obj = tmp_path / "deck.obj"
    verts, faces = [], []

    def quad(a, b, c, d):
        base = len(verts) + 1
        verts.extend([a, b, c, d])
        faces.extend([(base, base + 1, base + 2), (base, base + 2, base + 3)])

    quad((-10, -10, 0), (10, -10, 0), (10, 10, 0), (-10, 10, 0))
    quad((-2, -1.5, 2), (2, -1.5, 2), (2, 1.5, 2), (-2, 1.5, 2))  # the deck's top
    quad((-2, -1.5, 1.8), (-2, 1.5, 1.8), (2, 1.5, 1.8), (2, -1.5, 1.8))  # its underside
    quad((2, -1.5, 2), (10, -1.5, 0), (10, 1.5, 0), (2, 1.5, 2))  # the ramp down to +x
    with open(obj, "w") as f:
        f.writelines("v %g %g %g\n" % v for v in verts)
        f.writelines("f %d %d %d\n" % t for t in faces)
    m = incline.Map.build(str(obj), resolution=0.1, seed=(0.0, -5.0))
    assert m.more_levels > 0
    levels = m.levels_at(0.05, 0.05)
    assert [s for _, s in levels] == [0, 0]
    assert levels[0][0] == pytest.approx(0.0, abs=0.06)
    assert levels[1][0] == pytest.approx(2.0, abs=0.06)
    z, status = m.ground_near((0.05, 0.05, 1.9))
    assert status == 0 and z == pytest.approx(2.0, abs=0.06)
    z, status = m.ground_near(np.array([[0.05, 0.05, 0.2], [0.05, 0.05, 2.2], [50.0, 0.0, 0.0]]))
    assert z[0] == pytest.approx(0.0, abs=0.06) and z[1] == pytest.approx(2.0, abs=0.06)
    assert list(status) == [0, 0, 2]
    assert m.levels_at(50.0, 0.0) == []
    assert m.info()["more_levels"] == m.more_levels
    with pytest.raises(ValueError, match="xyz"):
        m.ground_near((1.0, 2.0))
    # Saved and loaded back, the levels stay.
    m.save(tmp_path / "deck.yaml")
    back = incline.Map.load(tmp_path / "deck.yaml")
    assert back.more_levels == m.more_levels
    assert back.ground_near((0.05, 0.05, 1.9))[0] == pytest.approx(2.0, abs=0.06)


def test_build_from_builtin_world():
    m = incline.Map.build("builtin", resolution=0.5, seed=(-4.0, -13.0))
    assert m.info()["traversable_area_m2"] > 1000


def test_missing_files_raise_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothere.yaml"):
        incline.Map.load(tmp_path / "nothere.yaml")
    with pytest.raises(FileNotFoundError, match="cloud.pcd"):
        incline.Map.build(tmp_path / "cloud.pcd")


def test_bad_yaml_raises_map_error_naming_file_and_key(room, tmp_path):
    room.save(tmp_path / "room.yaml")
    text = (tmp_path / "room.yaml").read_text()
    (tmp_path / "bad.yaml").write_text(text + "colour: blue\n")
    with pytest.raises(incline.MapError, match=r"bad\.yaml.*colour"):
        incline.Map.load(tmp_path / "bad.yaml")
    (tmp_path / "room_octo.ot").write_bytes(b"# Octomap OcTree file\nid OcTree\nsize 99\n")
    with pytest.raises(incline.MapError, match="room_octo.ot"):
        incline.Map.load(tmp_path / "room.yaml")


def test_bad_build_arguments_raise_value_errors_naming_them():
    pts = room_points()
    with pytest.raises(ValueError, match="points_or_path"):
        incline.Map.build(pts[:, :2])
    with pytest.raises(ValueError, match="points_or_path"):
        incline.Map.build(pts.astype(np.complex64))
    with pytest.raises(ValueError, match="resolution"):
        incline.Map.build(pts, resolution=0.0)
    with pytest.raises(ValueError, match="seed"):
        incline.Map.build(pts, seed=(0.0,))
    with pytest.raises(ValueError, match="seed"):
        incline.Map.build(pts, seed=(float("nan"), 0.0))
    with pytest.raises(ValueError, match="seed"):  # off the map, named by the builder
        incline.Map.build(pts, seed=(40.0, 0.0))
    with pytest.raises(ValueError):
        incline.Map.build(np.full((10, 3), np.nan))
    with pytest.raises(ValueError, match="xy"):
        incline.Map.build(pts).height_at((1.0, 2.0, 3.0))


def test_render_writes_a_png(room, tmp_path):
    room.render(tmp_path / "room.png")
    assert (tmp_path / "room.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="pixels_per_cell"):
        room.render(tmp_path / "x.png", pixels_per_cell=0)
