"""Whole runs: every seed world and start explored by `nearest`, determinism, a text-art map."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mrexplore.config import Scenario, SimConfig, TimingConfig
from mrexplore.grid import FREE, OCCUPIED, GridSpec, OccupancyMap
from mrexplore.io.runfolder import write_run
from mrexplore.sim.loop import run
from mrexplore.world import read_map_yaml, write_map

PAIRS = [(w, s) for w in ("blocks", "maze", "office", "warehouse") for s in ("near", "far")]

ART = """
##############
#............#
#....####....#
#....#..#....#
#.........#..#
#######...#..#
#.............#
###############
"""


def art_map(text: str, resolution: float = 0.5) -> OccupancyMap:
    """``#`` wall, ``.`` free, ``resolution`` [m] a character; the first line is the north edge."""
    lines = [line for line in text.strip().splitlines()]
    width = max(len(line) for line in lines)
    rows = [line.ljust(width, "#") for line in lines][::-1]  # row 0 = south
    data = np.array([[OCCUPIED if ch == "#" else FREE for ch in row] for row in rows],
                    dtype=np.int8)
    # an art cell is a square of 0.1 m grid cells
    per = round(resolution / 0.1)
    data = np.kron(data, np.ones((per, per), dtype=np.int8))
    spec = GridSpec(rows=data.shape[0], cols=data.shape[1], resolution=0.1,
                    origin_x=0.0, origin_y=0.0)
    return OccupancyMap(data, spec)


def headline(metrics: dict) -> dict:
    return {k: v for k, v in metrics.items() if k not in ("wall_time_s", "real_time_factor")}


@pytest.mark.slow
@pytest.mark.parametrize(("world", "start"), PAIRS)
def test_nearest_explores_every_seed_world(world, start, tmp_path):
    result = run(Scenario(world=world, start=start, strategy="nearest", seed=1))
    metrics = result.metrics
    assert metrics["stop_reason"] == "explored", metrics
    assert metrics["completeness"] >= 0.95
    assert metrics["map_accuracy"] > 0.98
    folder = write_run(result, tmp_path / "run")
    merged = read_map_yaml(folder / f"{metrics['run_name']}_merged.yaml")
    assert np.array_equal(merged.data, result.merged)


@pytest.mark.slow
def test_same_seed_same_metrics_and_different_seed_differs():
    scenario = Scenario(world="blocks", start="near", strategy="nearest", seed=3)
    first = run(scenario).metrics
    again = run(scenario).metrics
    assert headline(first) == headline(again)
    other = run(dataclasses.replace(scenario, seed=4)).metrics
    assert headline(other) != headline(first)


def test_text_art_map_end_to_end(tmp_path):
    # 1 m art cells (1 m corridors); the robots start out of sight of each other: in a 1 m
    # corridor a teammate seen once stays a wall in the merged map (occupied wins the merge)
    _, yaml_path = write_map(tmp_path / "tiny", art_map(ART, resolution=1.0))
    scenario = Scenario(world=str(yaml_path), start="1.5,1.5,0;11.5,3.5,1.57", robots=2,
                        strategy="nearest", sim=SimConfig(max_time=300.0))
    result = run(scenario)
    metrics = result.metrics
    assert metrics["world"] == "tiny"
    assert metrics["stop_reason"] == "explored"
    assert metrics["completeness"] >= 0.95
    assert len(metrics["distance_m"]) == 2 and metrics["total_distance_m"] > 0
    folder = write_run(result, tmp_path / "out")
    names = sorted(p.name for p in folder.iterdir())
    assert "metrics.json" in names and "trace.csv" in names and "trajectory.png" in names
    assert "tiny_custom_nearest_1_robot_2.pgm" in names


def test_time_limit_and_trace_shape():
    scenario = Scenario(world="maze", start="near", strategy="nearest",
                        sim=SimConfig(max_time=20.0))
    result = run(scenario)
    assert result.metrics["stop_reason"] == "time_limit"
    assert result.metrics["complete"] is False
    assert result.metrics["exploration_time_s"] is None
    assert result.trace.time[-1] == pytest.approx(20.0)  # evaluated at the limit, not after it
    # the evaluator runs at 2 Hz of simulated time, each firing a step or so off its schedule
    gaps = np.diff(result.trace.time[:-1])
    assert gaps.mean() == pytest.approx(0.5, abs=0.05) and np.all(gaps > 0.2)
    exact = run(dataclasses.replace(scenario, timing=TimingConfig(vary=False)))
    assert np.allclose(np.diff(exact.trace.time), 0.5) and exact.trace.time[0] == 0.0
