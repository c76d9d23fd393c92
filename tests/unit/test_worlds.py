"""Worlds: map_server I/O, built-in worlds, area stats and start poses."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from mrexplore.errors import InputError, MapError, StartError
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, OccupancyMap, Pose
from mrexplore.world import (
    BUILTIN_WORLDS,
    World,
    list_worlds,
    load_world,
    parse_poses,
    read_map_yaml,
    resolve_starts,
    world_stats,
    write_map,
)
from mrexplore.world.builtin import _parse_world_text
from mrexplore.world.starts import clear_cells

RADIUS = 0.18  # the Kobuki disc


def write_pgm(path: Path, pixels: np.ndarray) -> None:
    """A P5 8-bit PGM of ``pixels`` (H, W), row 0 at the top, as GIMP writes it."""
    rows, cols = pixels.shape
    path.write_bytes(
        f"P5\n# test\n{cols} {rows}\n255\n".encode() + pixels.astype(np.uint8).tobytes()
    )


def write_yaml(path: Path, image: str = "m.pgm", **overrides) -> Path:
    meta = {
        "image": image,
        "resolution": 0.1,
        "origin": "[-1.0, -2.0, 0.0]",
        "negate": 0,
        "occupied_thresh": 0.65,
        "free_thresh": 0.196,
    } | overrides
    path.write_text("".join(f"{k}: {v}\n" for k, v in meta.items() if v is not None))
    return path


def small_map(tmp_path: Path, pixels, **overrides) -> Path:
    write_pgm(tmp_path / "m.pgm", np.asarray(pixels))
    return write_yaml(tmp_path / "m.yaml", **overrides)


def random_grid(rng, rows=7, cols=11, spec=None) -> OccupancyMap:
    data = rng.choice(np.array([FREE, OCCUPIED, UNKNOWN], dtype=np.int8), size=(rows, cols))
    spec = spec or GridSpec(rows=rows, cols=cols, resolution=0.05, origin_x=-3.2, origin_y=1.7)
    return OccupancyMap(data=data, spec=spec)


def world_of(rows: list[str], res: float = 0.1, origin=(0.0, 0.0)) -> World:
    """A world drawn in text, first string = northern row: '#' occupied, '.' free, '?' unknown."""
    codes = {"#": OCCUPIED, ".": FREE, "?": UNKNOWN}
    data = np.array([[codes[c] for c in row] for row in reversed(rows)], dtype=np.int8)
    spec = GridSpec(data.shape[0], data.shape[1], res, *origin)
    return World(name="drawn", truth=OccupancyMap(data, spec), starts={}, source="test")


# --------------------------------------------------------------------------------------------------
# map_server files


def test_write_then_read_round_trips_exactly(tmp_path):
    grid = random_grid(np.random.default_rng(3))
    pgm, yml = write_map(tmp_path / "sub" / "office_merged_1", grid)
    assert (pgm.name, yml.name) == ("office_merged_1.pgm", "office_merged_1.yaml")
    back = read_map_yaml(yml)
    assert back.spec == grid.spec
    assert back.data.dtype == np.int8
    np.testing.assert_array_equal(back.data, grid.data)


def test_written_pgm_uses_map_saver_grey_levels(tmp_path):
    data = np.array([[FREE, OCCUPIED, UNKNOWN, 10, 80, 40]], dtype=np.int8)
    grid = OccupancyMap(data, GridSpec(1, 6, 0.1, 0.0, 0.0))
    pgm, yml = write_map(tmp_path / "m.yaml", grid)  # a suffix on the stem is dropped
    raw = pgm.read_bytes()
    assert raw.startswith(b"P5\n")
    assert list(raw[-6:]) == [254, 0, 205, 254, 0, 205]
    text = yml.read_text()
    assert "image: m.pgm" in text and "negate: 0" in text and "origin: [0.0, 0.0, 0.0]" in text


def test_image_top_row_is_the_max_y_row(tmp_path):
    pixels = np.full((3, 2), 255)
    pixels[0, 0] = 0  # top-left pixel: north-west corner
    grid = read_map_yaml(small_map(tmp_path, pixels))
    assert grid.data[2, 0] == OCCUPIED and grid.data[0, 0] == FREE
    assert grid.spec.cell_of(-0.95, -2.0 + 0.25) == (2, 0)  # y = -1.75 is in the top row


def test_thresholds_follow_map_server(tmp_path):
    values = np.array([[0, 50, 100, 150, 200, 255]])
    p = (255 - values[0]) / 255  # 1.0, 0.80, 0.61, 0.41, 0.22, 0.0
    expected = np.where(p > 0.6, OCCUPIED, np.where(p < 0.3, FREE, UNKNOWN))
    grid = read_map_yaml(small_map(tmp_path, values, occupied_thresh=0.6, free_thresh=0.3))
    np.testing.assert_array_equal(grid.data[0], expected)
    q = values[0] / 255  # negate: white is occupied
    negated = read_map_yaml(
        small_map(tmp_path, values, occupied_thresh=0.6, free_thresh=0.3, negate=1)
    )
    np.testing.assert_array_equal(
        negated.data[0], np.where(q > 0.6, OCCUPIED, np.where(q < 0.3, FREE, UNKNOWN))
    )


def test_map_saver_grey_is_unknown_in_trinary_mode(tmp_path):
    grid = read_map_yaml(small_map(tmp_path, [[205, 254, 0]]))
    assert grid.data.tolist() == [[UNKNOWN, FREE, OCCUPIED]]


def test_equal_thresholds_leave_nothing_unknown(tmp_path):
    grid = read_map_yaml(small_map(tmp_path, [list(range(0, 256, 5))], occupied_thresh=0.196))
    assert not (grid.data == UNKNOWN).any()


def test_png_and_colour_images_are_read(tmp_path):
    from PIL import Image

    rgb = np.zeros((2, 3, 3), dtype=np.uint8)
    rgb[:, 1] = 255
    rgb[:, 2] = (255, 255, 0)  # mean 170: p = 0.33 -> unknown
    Image.fromarray(rgb).save(tmp_path / "c.png")
    grid = read_map_yaml(write_yaml(tmp_path / "c.yaml", image="c.png"))
    assert grid.data[0].tolist() == [OCCUPIED, FREE, UNKNOWN]


def test_missing_optional_keys_take_map_saver_defaults(tmp_path):
    path = small_map(tmp_path, [[0, 205, 254]], negate=None, occupied_thresh=None, free_thresh=None)
    assert read_map_yaml(path).data.tolist() == [[OCCUPIED, UNKNOWN, FREE]]


BAD_YAML = {
    "no resolution": ({"resolution": None}, "no 'resolution'"),
    "text resolution": ({"resolution": "fine"}, "'resolution' must be a number"),
    "zero resolution": ({"resolution": 0}, "'resolution' must be > 0"),
    "negative resolution": ({"resolution": -0.1}, "'resolution' must be > 0"),
    "no origin": ({"origin": None}, "'origin' must be [x, y, yaw]"),
    "short origin": ({"origin": "[1.0]"}, "'origin' must be [x, y, yaw]"),
    # map_server requires all three numbers: a 2-number origin is refused, not padded with yaw 0
    "two-number origin": ({"origin": "[1.0, 2.0]"}, "'origin' must be [x, y, yaw] (3 numbers"),
    "four-number origin": ({"origin": "[1.0, 2.0, 0.0, 0.0]"}, "'origin' must be [x, y, yaw]"),
    "scalar origin": ({"origin": "5"}, "'origin' must be [x, y, yaw]"),
    "text origin": ({"origin": "[a, 0, 0]"}, "'origin' must be a number"),
    "rotated origin": ({"origin": "[0, 0, 0.5]"}, "origin yaw 0.5 is not supported"),
    "no image": ({"image": None}, "no 'image'"),
    "free above occupied": ({"free_thresh": 0.7}, "bad thresholds"),
    "occupied above one": ({"occupied_thresh": 1.5}, "bad thresholds"),
    "text threshold": ({"free_thresh": "low"}, "'free_thresh' must be a number"),
    "negate two": ({"negate": 2}, "'negate' must be 0 or 1"),
    "scale mode": ({"mode": "scale"}, "mode 'scale' is not supported"),
}


@pytest.mark.parametrize("overrides, message", BAD_YAML.values(), ids=BAD_YAML.keys())
def test_bad_yaml_fields_raise_map_error_naming_them(tmp_path, overrides, message):
    path = small_map(tmp_path, [[0, 255]], **overrides)
    with pytest.raises(MapError) as caught:
        read_map_yaml(path)
    assert message in str(caught.value)
    assert "m.yaml" in str(caught.value)


def test_missing_yaml(tmp_path):
    with pytest.raises(MapError, match=r"nothere\.yaml.*file not found"):
        read_map_yaml(tmp_path / "nothere.yaml")


def test_invalid_yaml(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("image: [unclosed\nresolution: 0.1\n")
    with pytest.raises(MapError, match=r"bad\.yaml.*not valid YAML"):
        read_map_yaml(path)


def test_yaml_that_is_not_a_mapping(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- 1\n- 2\n")
    with pytest.raises(MapError, match="not a map_server YAML mapping"):
        read_map_yaml(path)


def test_missing_image(tmp_path):
    path = write_yaml(tmp_path / "m.yaml", image="gone.pgm")
    with pytest.raises(MapError, match=r"m\.yaml.*gone\.pgm.*not found"):
        read_map_yaml(path)


def test_truncated_pgm(tmp_path):
    (tmp_path / "m.pgm").write_bytes(b"P5\n20 10\n255\n" + bytes(50))  # 200 pixels promised
    with pytest.raises(MapError, match=r"m\.pgm.*truncated or unreadable"):
        read_map_yaml(write_yaml(tmp_path / "m.yaml"))


@pytest.mark.parametrize(("content", "shown"), [
    (b"this is no image at all", "b'this'..."),
    (b"image: m.pgm\nresolution: 0.1\n", "b'imag'..."),  # the yaml given as the image
    (b"P7\n2 1\n255\n\x00\x00", "b'P7\\n2'..."),  # a PAM, not a PGM
    (b"PK\x03\x04zip", "b'PK\\x03\\x04'..."),
    (b"", "b''"),
])
def test_a_file_that_is_no_image_is_named_with_its_first_bytes(tmp_path, content, shown):
    (tmp_path / "m.pgm").write_bytes(content)
    yaml_path = write_yaml(tmp_path / "m.yaml")
    with pytest.raises(MapError) as caught:
        read_map_yaml(yaml_path)
    message = str(caught.value)
    assert message == (f"map {str(yaml_path)!r}: image {str(tmp_path / 'm.pgm')!r} is not a "
                       f"PGM/PNG image (starts with {shown})")


def test_a_pgm_with_a_broken_header_is_unreadable_on_one_line(tmp_path):
    (tmp_path / "m.pgm").write_bytes(b"P5\nnot numbers\n")
    with pytest.raises(MapError, match=r"m\.pgm.*truncated or unreadable") as caught:
        read_map_yaml(write_yaml(tmp_path / "m.yaml"))
    assert "\n" not in str(caught.value)


def test_an_image_path_that_is_a_folder(tmp_path):
    (tmp_path / "m.pgm").mkdir()
    with pytest.raises(MapError, match=r"m\.pgm' is a folder, not an image"):
        read_map_yaml(write_yaml(tmp_path / "m.yaml"))


def test_sixteen_bit_images_are_refused(tmp_path):
    (tmp_path / "m.pgm").write_bytes(b"P5\n2 1\n65535\n" + bytes(4))
    with pytest.raises(MapError, match="only 8-bit images"):
        read_map_yaml(write_yaml(tmp_path / "m.yaml"))


# --------------------------------------------------------------------------------------------------
# Worlds


def test_load_world_imports_a_yaml(tmp_path):
    path = small_map(tmp_path, [[0, 255, 255]])
    world = load_world(str(path))
    assert (world.name, world.starts, world.source) == ("m", {}, str(path))
    assert world.truth.data.tolist() == [[OCCUPIED, FREE, FREE]]


def test_unknown_world_suggests_the_closest():
    with pytest.raises(InputError, match=r"^unknown world 'offce' \(did you mean 'office'\?\)$"):
        load_world("offce")
    with pytest.raises(InputError, match="unknown world 'zzz'.*built-in worlds: blocks"):
        load_world("zzz")


def test_a_missing_yaml_path_is_a_map_error(tmp_path):
    with pytest.raises(MapError, match="file not found"):
        load_world(str(tmp_path / "nope.yaml"))


@pytest.mark.parametrize("name", BUILTIN_WORLDS)
def test_builtin_worlds_are_free_or_occupied_with_seed_starts(name):
    world = load_world(name)
    assert world.source == "builtin" and world.name == name
    assert set(np.unique(world.truth.data).tolist()) == {FREE, OCCUPIED}
    assert set(world.starts) == {"near", "far"}
    assert world.truth.spec.resolution == 0.1


def test_list_worlds_rows():
    rows = {row["name"]: row for row in list_worlds()}
    assert tuple(rows) == BUILTIN_WORLDS
    maze = rows["maze"]
    assert maze["size_m"] == (30.0, 20.0) and maze["cells"] == (200, 300)
    assert maze["resolution"] == 0.1 and maze["Total_Area"] == 600.0
    for row in rows.values():
        assert row["Free_Area"] + row["Occupied_Area"] == pytest.approx(row["Total_Area"])


def test_world_text_rasterises_cell_centres():
    text = """
        size 1.0 0.5   # 10 x 5 cells
        resolution 0.1
        origin 0 0
        rect 0.2 0.1 0.4 0.3     # exactly columns 2-3, rows 1-2
        disc 0.75 0.25 0.1       # centre cell and its 4 neighbours (corners at 0.141 m)
    """
    grid = _parse_world_text(text, "test")
    expected = np.zeros((5, 10), dtype=bool)
    expected[1:3, 2:4] = True
    expected[2, 6:9] = expected[1:4, 7] = True
    np.testing.assert_array_equal(grid.data == OCCUPIED, expected)
    framed = _parse_world_text(
        "size 0.6 0.4\nresolution 0.1\norigin 0 0\nframe 0 0 0.6 0.4 0.1", "f"
    )
    assert (framed.data == FREE).sum() == 4 * 2


@pytest.mark.parametrize(
    "text, message",
    [
        ("size 1 1\nresolution 0.1\norigin 0 0\nrectangle 0 0 1 1", "did you mean 'rect'"),
        ("size 1 1\nresolution 0.1\norigin 0 0\nrect 0 0 1", "rect needs 4 numbers"),
        ("size 1 1\nresolution 0.1\norigin 0 0\ndisc 0 zero 1", "disc needs 3 numbers"),
        ("size 1 1\nresolution 0.1\norigin 0 0\nrect 1 0 0 1", "x0 <= x1"),
        ("size 1 1\nresolution 0.1", "no 'origin' line"),
        ("size 1.05 1\nresolution 0.1\norigin 0 0", "not whole 0.1 m cells"),
    ],
)
def test_world_text_errors_name_the_line(text, message):
    with pytest.raises(MapError, match=re.escape(message)):
        _parse_world_text(text, "w.txt")


def test_world_stats_of_a_tiny_grid():
    world = world_of(["#..", "?#.", "..."], res=0.5)
    assert world_stats(world.truth) == {"Free_Area": 1.5, "Occupied_Area": 0.5, "Total_Area": 2.25}


# --------------------------------------------------------------------------------------------------
# Start poses


def test_parse_poses():
    assert parse_poses(" 0,0,0 ; -1.5 , 2 ;3,4,-1.57;") == (
        Pose(0.0, 0.0, 0.0),
        Pose(-1.5, 2.0, 0.0),
        Pose(3.0, 4.0, -1.57),
    )


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "none given"),
        (" ; ", "none given"),
        ("0,0;1", "item 2 '1'"),
        ("0,0;;1,1", "item 2 ''"),
        ("0,0,0,0", "item 1 '0,0,0,0'"),
        ("0,x", "item 1 '0,x'"),
        ("0,nan", "item 1 '0,nan'"),
    ],
)
def test_parse_poses_refuses_malformed_items(text, message):
    with pytest.raises(InputError, match=re.escape(message)):
        parse_poses(text)


SEED_TABLE = {
    ("blocks", "near"): [(0, 0, 0), (0, -1, 0), (0, 1, 0)],
    ("blocks", "far"): [(0, 0, 0), (-6, 11, -math.pi / 2), (6, 11, -math.pi / 2)],
    ("maze", "near"): [(0, 0, 0), (-1, 0, 0), (1, 0, 0)],
    ("maze", "far"): [(0, 0, 0), (12, 6, 0), (-12, 6, 0)],
    ("office", "near"): [(0, 0, 0), (0, -1, 0), (0, 1, 0)],
    ("office", "far"): [(0, 0, 0), (-4, -9, 0), (5, 8, 0)],
    ("warehouse", "near"): [(0, 0, 0), (-2, 0, 0), (1, 0, 0)],
    ("warehouse", "far"): [(0, 0, 0), (-6, -11, 0), (5, 10, 0)],
}


@pytest.mark.parametrize("name, start", SEED_TABLE.keys())
def test_three_robots_start_as_in_the_seed(name, start):
    poses = resolve_starts(load_world(name), start, 3, RADIUS, seed=0)
    assert poses == tuple(Pose(*map(float, p)) for p in SEED_TABLE[name, start])


def test_explicit_poses_are_used_and_counted():
    office = load_world("office")
    assert resolve_starts(office, "0,0; 1,1,0.5", 2, RADIUS, seed=0) == (
        Pose(0.0, 0.0, 0.0),
        Pose(1.0, 1.0, 0.5),
    )
    with pytest.raises(StartError, match="2 start poses given for a team of 3 robots"):
        resolve_starts(office, "0,0; 1,1", 3, RADIUS, seed=0)


@pytest.mark.parametrize(
    "start, message",
    [
        ("0,0; 20,0", r"start pose 2 \(20, 0\) is off the map \(bounds x \[-7.5, 7.5\]"),
        ("0,0; 7.4,0", r"start pose 2 \(7.4, 0\) is off the map: a robot of radius 0.18"),
        ("0,0; 7.2,0", r"start pose 2 \(7.2, 0\) is inside a wall"),  # the east wall
        ("0,0; -4.7,-4", r"start pose 2 \(-4.7, -4\) is inside a wall"),  # the table
        ("0,0; 5.05,0.05", r"start pose 2 \(5.05, 0.05\) is inside a wall"),  # just off a pillar
        ("0,0; 0.3,0", r"start poses 1 \(0, 0\) and 2 \(0.3, 0\) overlap"),
        ("0,0; 1,0; 4,5; 1,0.2", r"start poses 2 \(1, 0\) and 4 \(1, 0.2\) overlap"),
    ],
)
def test_bad_start_poses_raise_start_error(start, message):
    with pytest.raises(StartError, match=message):
        resolve_starts(load_world("office"), start, len(parse_poses(start)), RADIUS, seed=0)


def test_the_disc_overlap_rule_is_strict():
    world = world_of(["....", "...#", "...."], res=1.0)  # the wall square is x [3, 4], y [1, 2]
    resolve_starts(world, "2.5,1.5", 1, 0.5, seed=0)  # exactly touches the wall's edge: fine
    with pytest.raises(StartError, match="inside a wall"):
        resolve_starts(world, "2.6,1.5", 1, 0.5, seed=0)


def test_unknown_cells_count_as_walls():
    world = world_of(["......", "..?...", "......"], res=0.5)
    with pytest.raises(StartError, match="overlaps an unknown cell"):
        resolve_starts(world, "1.2,0.75", 1, 0.2, seed=0)


def test_unreachable_starts_are_refused():
    world = world_of(["......#......"] * 6)  # two rooms split by a wall
    with pytest.raises(StartError, match=r"start pose 2 \(1.05, 0.35\) cannot be reached"):
        resolve_starts(world, "0.25,0.35; 1.05,0.35", 2, 0.1, seed=0)


def test_a_door_narrower_than_the_robot_blocks_it():
    world = world_of(["..........."] * 3 + ["#####.#####"] + ["..........."] * 3)  # a 0.1 m door
    rooms = "0.15,0.15; 0.15,0.55"  # south room, north room
    resolve_starts(world, rooms, 2, 0.04, seed=0)
    for radius in (0.06, 0.09):
        with pytest.raises(StartError, match="cannot be reached"):
            resolve_starts(world, rooms, 2, radius, seed=0)


def test_team_size_and_radius_are_checked():
    office = load_world("office")
    with pytest.raises(InputError, match="robots must be a whole number"):
        resolve_starts(office, "near", 0, RADIUS, seed=0)
    with pytest.raises(InputError, match="robot radius must be a number > 0"):
        resolve_starts(office, "near", 3, 0.0, seed=0)


# a slow, obviously-correct twin of the disc rule and of the reachability it implies


def disc_is_clear(grid: OccupancyMap, x: float, y: float, radius: float) -> bool:
    spec = grid.spec
    x0, x1, y0, y1 = spec.bounds
    if min(x - x0, x1 - x, y - y0, y1 - y) < radius:
        return False
    for row in range(spec.rows):
        for col in range(spec.cols):
            left, low = x0 + col * spec.resolution, y0 + row * spec.resolution
            dx = max(left - x, 0.0, x - left - spec.resolution)
            dy = max(low - y, 0.0, y - low - spec.resolution)
            if math.hypot(dx, dy) < radius and grid.data[row, col] != FREE:
                return False
    return True


def slow_clear_cells(grid: OccupancyMap, radius: float) -> np.ndarray:
    centres = [
        [grid.spec.point_of(r, c) for c in range(grid.spec.cols)] for r in range(grid.spec.rows)
    ]
    return np.array([[disc_is_clear(grid, x, y, radius) for x, y in row] for row in centres])


@pytest.mark.parametrize("radius_cells", [0.3, 0.49, 0.51, 1.0, 1.8, 2.4, 2.6])  # no exact ties
def test_clear_cells_matches_the_slow_twin(radius_cells):
    rng = np.random.default_rng(int(radius_cells * 100))
    for _ in range(3):
        data = np.where(rng.random((9, 12)) < 0.12, OCCUPIED, FREE).astype(np.int8)
        grid = OccupancyMap(data, GridSpec(9, 12, 0.1, -0.4, 0.3))
        fast = clear_cells(data == FREE, radius_cells)
        np.testing.assert_array_equal(fast, slow_clear_cells(grid, radius_cells * 0.1))


def assert_valid_team(world: World, poses, radius: float) -> None:
    """Every disc clear (slow twin), discs apart, all reachable from robot 1 (scipy labels)."""
    grid, spec = world.truth, world.truth.spec
    near = [(p, spec.cell_of(p.x, p.y)) for p in poses]
    for pose, (row, col) in near:
        window = slice(max(row - 3, 0), row + 4), slice(max(col - 3, 0), col + 4)
        sub = OccupancyMap(
            grid.data[window],
            GridSpec(
                grid.data[window].shape[0],
                grid.data[window].shape[1],
                spec.resolution,
                spec.origin_x + window[1].start * spec.resolution,
                spec.origin_y + window[0].start * spec.resolution,
            ),
        )
        assert disc_is_clear(sub, pose.x, pose.y, radius), pose
    for i, a in enumerate(poses):
        for b in poses[i + 1 :]:
            assert math.hypot(a.x - b.x, a.y - b.y) >= 2 * radius
    labels, _ = ndimage.label(
        clear_cells(grid.data == FREE, radius / spec.resolution), np.ones((3, 3))
    )
    home = labels[near[0][1]]
    assert home > 0
    assert all(labels[cell] == home for _, cell in near), "every robot in robot 1's region"


@pytest.mark.parametrize("name", BUILTIN_WORLDS)
@pytest.mark.parametrize("start", ["near", "far"])
@pytest.mark.parametrize("robots", [1, 5, 8])
def test_seeded_placement_on_builtin_worlds(name, start, robots):
    world = load_world(name)
    poses = resolve_starts(world, start, robots, RADIUS, seed=7)
    assert len(poses) == robots
    assert poses == resolve_starts(world, start, robots, RADIUS, seed=7)
    assert poses[: min(3, robots)] == world.starts[start][: min(3, robots)]
    assert_valid_team(world, poses, RADIUS)
    if start == "near":
        assert max(math.hypot(p.x, p.y) for p in poses) < 3.0  # packed around robot 1 at (0, 0)
    elif robots == 8:  # spread: nobody nearer than 3 m to another
        gaps = [
            math.hypot(a.x - b.x, a.y - b.y) for i, a in enumerate(poses) for b in poses[i + 1 :]
        ]
        assert min(gaps) > 3.0


def test_seeded_placement_on_an_imported_map(tmp_path):
    pixels = np.full((40, 60), 254)
    pixels[[0, -1], :] = pixels[:, [0, -1]] = 0
    pixels[:, 30] = 0
    pixels[18:23, 30] = 254  # a 0.5 m door between two rooms
    pixels[5:10, 5:10] = 205  # an unknown patch
    world = load_world(str(small_map(tmp_path, pixels)))
    for start in ("near", "far"):
        poses = resolve_starts(world, start, 6, RADIUS, seed=1)
        assert poses == resolve_starts(world, start, 6, RADIUS, seed=1)
        assert_valid_team(world, poses, RADIUS)
    rows, cols = np.nonzero(world.truth.data == FREE)
    centroid = world.truth.spec.point_of(rows.mean(), cols.mean())
    near = resolve_starts(world, "near", 6, RADIUS, seed=1)
    assert math.dist(near[0][:2], centroid) < 1.0  # robot 1 by the free-space centroid
    assert max(math.hypot(p.x - near[0].x, p.y - near[0].y) for p in near) < 2.5


def test_too_many_robots_for_the_room():
    world = world_of(["#######", "#.....#", "#.....#", "#######"])  # 0.5 x 0.2 m
    assert len(resolve_starts(world, "near", 2, 0.04, seed=0)) == 2  # packed tighter than 1 m
    with pytest.raises(StartError, match="cannot place 9 robots"):
        resolve_starts(world, "far", 9, 0.04, seed=0)
