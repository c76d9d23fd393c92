"""The trajectory picture: room for title and legend, start and end markers of every robot, the
legend it says it drew (text in pixels is not checked: the font renders differently by version)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mrexplore.grid import OccupancyMap
from mrexplore.io.picture import (
    END_LABEL,
    ROBOT_COLOURS,
    START_LABEL,
    draw_trajectories,
    run_title,
    trajectory_image,
)

METRICS = {"world": "room", "start": "near", "robots": 2, "strategy": "nearest", "seed": 4,
           "stop_reason": "time_limit", "completeness": 0.8123, "sim_time_s": 20.0, "error": None}


def two_robots(room):
    """Robot 1 from (1, 1) east to (3, 1); robot 2 from (1, 2) north-east to (2, 2.5)."""
    grid, spec = room
    truth = OccupancyMap(grid, spec)
    rows = [[0.0, 0.1, 1.0, 0.1, 1.0, 1.0, 0.0, 0.0, 1.0, 2.0, 0.0, 0.0],
            [5.0, 0.5, 5.0, 0.5, 2.0, 1.0, 0.0, 1.0, 1.5, 2.2, 0.5, 0.5],
            [10.0, 0.8, 8.0, 0.8, 3.0, 1.0, 0.0, 2.0, 2.0, 2.5, math.pi / 4, 1.1]]
    return truth, rows


def at(picture, x: float, y: float) -> tuple[int, int]:
    """The pixel (column, row) of world point (x, y) [m] in the picture."""
    left, top, _, _ = picture.map_box
    spec_res, rows = 0.1, 30  # the room fixture
    return (int(left + x / spec_res * picture.scale),
            int(top + (rows - y / spec_res) * picture.scale))


def test_the_image_has_room_around_the_map_for_title_and_legend(room):
    truth, rows = two_robots(room)
    picture = draw_trajectories(truth, truth.data, rows, 2, scale=4, title=run_title(METRICS))
    left, top, right, bottom = picture.map_box
    assert (right - left, bottom - top) == (40 * 4, 30 * 4)
    width, height = picture.image.size
    assert top > 20 and height - bottom > 30  # title band above, legend band below
    assert width >= right - left
    untitled = draw_trajectories(truth, truth.data, rows, 2, scale=4)
    assert untitled.map_box[1] == 0 and untitled.image.size[1] < height


def test_start_and_end_markers_of_each_robot_colour_are_drawn(room):
    truth, rows = two_robots(room)
    picture = draw_trajectories(truth, None, rows, 2, scale=4, title="t")
    pixels = np.asarray(picture.image)
    left, top, right, bottom = picture.map_box
    radius = 8  # max(5, 2 * scale)
    for i, colour in enumerate(ROBOT_COLOURS[:2]):
        start_x, start_y = rows[0][4 + 4 * i], rows[0][5 + 4 * i]
        end_x, end_y = rows[-1][4 + 4 * i], rows[-1][5 + 4 * i]
        # the start circle is hollow: its ring west of the start (away from the path) is coloured
        col, row = at(picture, start_x, start_y)
        ring = pixels[row - 2:row + 3, col - radius - 1:col - radius + 2].reshape(-1, 3)
        assert (ring == colour).all(axis=1).any(), f"robot {i + 1}: no start ring"
        # the end triangle is filled and points along the final heading: 4 px ahead of the end,
        # where the path never went, has the robot's colour
        yaw = rows[-1][6 + 4 * i]
        col, row = at(picture, end_x, end_y)
        ahead = (round(col + 4 * math.cos(yaw)), round(row - 4 * math.sin(yaw)))
        assert (pixels[ahead[1], ahead[0]] == colour).all(), f"robot {i + 1}: no end marker"
        # and the colour shows inside the map, not only in the legend swatch
        inside = pixels[top:bottom, left:right].reshape(-1, 3)
        assert (inside == colour).all(axis=1).sum() > 20


def test_the_legend_lists_robots_markers_shades_and_a_scale_bar(room):
    truth, rows = two_robots(room)
    picture = draw_trajectories(truth, truth.data, rows, 2, scale=4, title="t")
    assert picture.legend[:4] == ("robot 1", "robot 2", START_LABEL, END_LABEL)
    assert "mapped free" in picture.legend and "mapped wall" in picture.legend
    assert picture.legend[-1] == "1 m"  # 4 m wide map: the longest bar within a quarter
    truth_only = draw_trajectories(truth, None, rows, 2, scale=4)
    assert "mapped free" not in truth_only.legend and "free" in truth_only.legend


def test_the_scale_bar_is_as_long_as_its_label_says(room):
    truth, rows = two_robots(room)
    picture = draw_trajectories(truth, None, rows, 2, scale=4)
    pixels = np.asarray(picture.image)
    _, _, _, bottom = picture.map_box
    band = (pixels[bottom:] == 0).all(axis=2)  # black ink below the map
    # the bar is the longest black horizontal run in the legend band: 1 m = 10 cells x 4 px
    longest = max(_longest_run(line) for line in band)
    assert longest == pytest.approx(1.0 / 0.1 * 4, abs=2)


def _longest_run(line: np.ndarray) -> int:
    best = run = 0
    for value in line:
        run = run + 1 if value else 0
        best = max(best, run)
    return best


def test_run_title_names_world_start_team_strategy_seed_and_outcome():
    title = run_title(METRICS)
    assert title.splitlines() == [
        "room, start near, 2 robots, strategy nearest, seed 4",
        "outcome: time_limit, completeness 0.812 at 20.0 s simulated"]
    failed = run_title(METRICS | {"stop_reason": "error", "completeness": None,
                                  "error": "RuntimeError: boom"})
    assert failed.splitlines()[1] == "outcome: error at 20.0 s simulated (RuntimeError: boom)"


def test_trajectory_image_is_the_titled_picture(room):
    truth, rows = two_robots(room)
    image = trajectory_image(truth, truth.data, rows, 2, metrics=METRICS)
    titled = draw_trajectories(truth, truth.data, rows, 2, title=run_title(METRICS)).image
    assert np.array_equal(np.asarray(image), np.asarray(titled))
