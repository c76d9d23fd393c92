"""Transform estimation between robot maps (merging without known starts)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("cv2")

from mrexplore.config import MergeConfig, Scenario, SimConfig  # noqa: E402
from mrexplore.grid import GridSpec, Pose  # noqa: E402
from mrexplore.robot import frames  # noqa: E402
from mrexplore.robot.align import estimate  # noqa: E402
from mrexplore.robot.merge import merge_maps  # noqa: E402
from mrexplore.sim.loop import Simulation  # noqa: E402

WORLDS = ("office", "maze", "blocks", "warehouse")


def _robot_maps(world: str) -> dict[float, tuple[np.ndarray, GridSpec]]:
    """Robot 1's published map when the team's completeness first reaches 0.3 and 0.6."""
    sim = Simulation(Scenario(world=world, strategy="nearest", sim=SimConfig(max_time=300.0)))
    sim.strategy.reset(sim.team_info(), sim.strategy_rng)
    maps, step = {}, 0
    for target in (0.3, 0.6):
        while not sim.trace.completeness or sim.trace.completeness[-1] < target:
            sim.step(step)
            step += 1
        robot = sim.robots[0].belief
        robot.publish()  # the map as it is now, not at its last publication
        maps[target] = (np.array(robot.published), robot.published_spec)
    return maps


@pytest.fixture(scope="module")
def maps():
    return {world: _robot_maps(world) for world in WORLDS}


def _seen_from(grid: np.ndarray, spec: GridSpec, frame: Pose) -> tuple[np.ndarray, GridSpec]:
    """The map as a robot whose map frame has pose ``frame`` in ``spec``'s frame holds it."""
    x0, x1, y0, y1 = spec.bounds
    xs, ys = frames.apply(frames.inverse(frame), np.array([x0, x1, x0, x1]), np.array([y0, y0, y1, y1]))
    r = spec.resolution
    out = GridSpec(rows=int(math.ceil((ys.max() - ys.min()) / r)) + 2,
                   cols=int(math.ceil((xs.max() - xs.min()) / r)) + 2, resolution=r,
                   origin_x=math.floor(xs.min() / r) * r - r, origin_y=math.floor(ys.min() / r) * r - r)
    return merge_maps([grid], [spec], [frames.inverse(frame)], out), out


@pytest.mark.slow
@pytest.mark.parametrize("world", WORLDS)
@pytest.mark.parametrize("explored", [0.3, 0.6])
def test_recovers_a_known_transform(maps, world, explored):
    grid, spec = maps[world][explored]
    truth = Pose(3.7, -2.2, math.radians(35.0))
    moved, moved_spec = _seen_from(grid, spec, truth)
    found = estimate(grid, spec, moved, moved_spec, MergeConfig())
    assert found is not None
    dxy, dyaw = frames.error(found.transform, truth)
    assert dxy < 0.5 and dyaw < math.radians(5.0)


@pytest.mark.slow
@pytest.mark.parametrize("other", ["maze", "blocks", "warehouse"])
def test_refuses_unrelated_maps(maps, other):
    office, office_spec = maps["office"][0.6]
    grid, spec = maps[other][0.6]
    assert estimate(office, office_spec, grid, spec, MergeConfig()) is None
