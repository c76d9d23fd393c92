"""CFE is deterministic: the same observations give the same goals, with or without debug output."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, Point, Pose
from mrexplore.strategies import GoalStatus, Observation, TeamInfo, make_strategy

SPEC = GridSpec(rows=60, cols=80, resolution=0.1, origin_x=-4.0, origin_y=-3.0)
STARTS = (Pose(0.0, 0.0), Pose(0.0, -1.0), Pose(0.0, 1.0))


def truth() -> np.ndarray:
    """A walled room with an inner wall and a door (int8, SPEC.shape)."""
    g = np.full(SPEC.shape, FREE, dtype=np.int8)
    g[[0, -1], :] = OCCUPIED
    g[:, [0, -1]] = OCCUPIED
    g[:, 55] = OCCUPIED
    g[25:35, 55] = FREE
    return g


def reveal(known: np.ndarray, world: np.ndarray, pose: Pose, radius_cells: int) -> None:
    """Copy the truth into ``known`` within a disc around ``pose`` (a crude sensor)."""
    row, col = SPEC.cell_of(pose.x, pose.y)
    rr, cc = np.ogrid[: SPEC.rows, : SPEC.cols]
    disc = (rr - row) ** 2 + (cc - col) ** 2 <= radius_cells**2
    known[disc] = world[disc]


def episode(strategy, steps: int = 30) -> list[dict[int, Point | None]]:
    """Drive ``strategy`` on scripted observations: robots step 0.15 m toward their goals."""
    world = truth()
    maps = [np.full(SPEC.shape, UNKNOWN, dtype=np.int8) for _ in STARTS]
    poses = list(STARTS)
    goals: list[Point | None] = [None] * len(STARTS)
    strategy.reset(TeamInfo(3, STARTS, SPEC.resolution, 0.18, 2.0, 0.5), np.random.default_rng(7))
    decisions = []
    for t in range(steps):
        for i, pose in enumerate(poses):
            reveal(maps[i], world, pose, 20)
        merged = np.maximum.reduce(maps)
        obs = Observation(time=float(t), merged=merged, robot_maps=tuple(m.copy() for m in maps),
                          poses=tuple(poses), goals=tuple(goals),
                          statuses=(GoalStatus.ACTIVE,) * 3, spec=SPEC, map_stamp=t)
        changes = strategy.decide(obs)
        decisions.append(changes)
        for i, goal in changes.items():
            goals[i] = goal
        for i, goal in enumerate(goals):
            if goal is not None:
                dx, dy = goal.x - poses[i].x, goal.y - poses[i].y
                dist = float(np.hypot(dx, dy))
                step = min(0.15, dist)
                if dist > 0:
                    poses[i] = Pose(poses[i].x + step * dx / dist, poses[i].y + step * dy / dist)
    return decisions


@pytest.mark.parametrize("name", ["cfe", "cfe-thesis"])
def test_same_observations_same_goals(name):
    first = episode(make_strategy(name))
    second = episode(make_strategy(name))
    assert first == second
    chosen = [goal for changes in first for goal in changes.values()]
    assert len(chosen) >= 3  # every robot got goals, so the comparison means something
    assert {i for changes in first for i in changes} == {0, 1, 2}


def test_debug_output_does_not_change_the_goals(tmp_path):
    plain = episode(make_strategy("cfe", {"debug_plot_every": 5, "startup_delay": 0.0}), steps=12)
    debugged = make_strategy("cfe", {"debug_plot_every": 5, "startup_delay": 0.0})
    debugged.enable_debug(tmp_path / "debug")
    assert episode(debugged, steps=12) == plain
    out = tmp_path / "debug"
    record = json.loads((out / "decision_0001.json").read_text())
    assert {"frontier_cells", "detected", "filtered", "robots"} <= set(record)
    assert record["robots"][0]["table"], "robot 1 ranked centroids at the first decision"
    with (out / "utilities.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert rows and {"cost", "discount", "ig", "utility"} <= set(rows[0])
    assert sorted(p.name for p in out.glob("*.png")) == [
        "decision_0001.png", "decision_0006.png", "decision_0011.png"]
