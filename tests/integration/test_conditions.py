"""Limited communication and robot failures in whole runs (docs/conditions.md).

The baseline ``data/conditions_off_baseline.json`` holds the metrics of three short default
runs, with every metric but the machine-dependent ones, the version and the scenario echo: made at
the commit before these conditions existed (688f4b6), made again when the run-to-run variation
(``timing.*``) became the default and these conditions were merged with it. Should a later change of the
simulator's behaviour move them on purpose, regenerate the file with the runs of
:func:`baseline_runs` and say so in the commit.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from mrexplore.config import CommsConfig, FailuresConfig, Scenario, SimConfig, TimingConfig
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, OccupancyMap
from mrexplore.sim.loop import Simulation, run
from mrexplore.world import write_map

BASELINE = Path(__file__).parent / "data" / "conditions_off_baseline.json"
NOT_COMPARED = ("wall_time_s", "real_time_factor", "version", "scenario")

# a corridor 32 m long, 2 m wide (1 m a character): robots at its two ends, 30 m apart, cannot
# come within 12 m of each other in 30 s at 0.3 m/s
CORRIDOR = """
##################################
#................................#
#................................#
##################################
"""
# two rooms with a wall between them, joined by a door along the south side
TWO_ROOMS = """
#################
#.......#.......#
#.......#.......#
#.......#.......#
#...............#
#################
"""


def art_world(text: str, folder: Path) -> str:
    """Write ``#`` wall / ``.`` free art (1 m a character, first line north) as a map file."""
    lines = text.strip().splitlines()[::-1]
    data = np.array([[OCCUPIED if ch == "#" else FREE for ch in line] for line in lines], dtype=np.int8)
    data = np.kron(data, np.ones((10, 10), dtype=np.int8))
    spec = GridSpec(rows=data.shape[0], cols=data.shape[1], resolution=0.1, origin_x=0.0, origin_y=0.0)
    _, yaml_path = write_map(folder / "rooms", OccupancyMap(data, spec))
    return str(yaml_path)


def baseline_runs() -> dict[str, Scenario]:
    return {strategy: Scenario(world="warehouse", strategy=strategy, seed=2,
                               sim=SimConfig(max_time=10.0 if strategy == "rrt" else 30.0))
            for strategy in ("nearest", "cfe", "rrt")}


@pytest.mark.parametrize("strategy", ["nearest", "cfe", "rrt"])
def test_conditions_off_give_the_metrics_of_before(strategy):
    expected = json.loads(BASELINE.read_text())[strategy]
    scenario = baseline_runs()[strategy]
    # off written out: comms radius 0 without line of sight, failure rate 0, no schedule
    scenario = dataclasses.replace(scenario, comms=CommsConfig(radius=0.0), failures=FailuresConfig(rate=0.0))
    metrics = run(scenario).metrics
    got = {k: v for k, v in metrics.items() if k not in NOT_COMPARED}
    assert {k: got[k] for k in expected} == expected  # bit-identical: JSON floats compared exactly
    assert got["robots_failed"] == 0 and got["comms_messages"] is None and got["comms_bytes"] is None


def test_robots_out_of_range_never_exchange(tmp_path):
    world = art_world(CORRIDOR, tmp_path)
    # exact timing: the exchanges at every 0.5 s from t = 0, the evaluator's last sample at the end
    scenario = Scenario(world=world, start="2,1.5,0;32,1.5,3.14", robots=2, strategy="nearest",
                        timing=TimingConfig(vary=False),
                        comms=CommsConfig(radius=5.0), sim=SimConfig(max_time=30.0))
    sim = Simulation(scenario)
    metrics = sim.run().metrics
    assert metrics["comms_messages"] == 0 and metrics["comms_bytes"] == 0
    end = metrics["sim_time_s"]
    assert end > 1.0 and metrics["out_of_contact_s"] == pytest.approx([end, end])
    for me, other in ((0, 1), (1, 0)):
        assert np.all(sim.radio.known[me].maps[other] == UNKNOWN)  # never received
        view = sim.radio.observe(sim, sim.now, me)
        assert view.me == me and view.heard[other] == -np.inf
        own = view.robot_map_on(me)
        assert np.array_equal(view.merged != UNKNOWN, own != UNKNOWN)  # its merged map is its own
    # the team's maps (the evaluator's) do hold both rooms
    assert metrics["completeness"] > 0.5
    # in range, the same robots do exchange: the test above can fail
    near = Simulation(dataclasses.replace(scenario, comms=CommsConfig(radius=40.0)))
    heard = near.run().metrics
    assert heard["comms_messages"] > 0 and heard["out_of_contact_s"] == [0.0, 0.0]
    assert np.any(near.radio.known[0].maps[1] != UNKNOWN)


def test_line_of_sight_through_the_wall_blocks_the_link(tmp_path):
    world = art_world(TWO_ROOMS, tmp_path)
    # 10 m apart across the wall; in 3 s neither robot gets near the door
    scenario = Scenario(world=world, start="3,4,0;13,4,3.14", robots=2, strategy="nearest",
                        comms=CommsConfig(line_of_sight=True), sim=SimConfig(max_time=3.0))
    assert run(scenario).metrics["comms_messages"] == 0
    unlimited = dataclasses.replace(scenario, comms=CommsConfig(radius=100.0))
    assert run(unlimited).metrics["comms_messages"] > 0


@pytest.mark.slow
def test_a_failed_robot_never_moves_again_and_the_team_completes():
    # exact timing: the evaluator samples at 5.0 s, the failure time
    scenario = Scenario(world="warehouse", strategy="nearest", seed=1, timing=TimingConfig(vary=False),
                        failures=FailuresConfig(schedule="2@5"), sim=SimConfig(max_time=300.0))
    result = run(scenario)
    metrics = result.metrics
    assert metrics["stop_reason"] == "explored" and metrics["complete"]
    assert metrics["robots_failed"] == 1
    assert metrics["failure_time_s"] == [None, 5.0, None]
    times = np.array(result.trace.time)
    poses = np.array(result.trace.poses)[:, 3:6]  # robot 2: x, y, yaw
    after = poses[times >= 5.0]
    assert len(after) > 10 and np.all(after == after[0])
    moved = np.array(result.trace.distances)[:, 0]
    assert moved[-1] > moved[times == 5.0][0]  # the others went on


def test_conditions_on_same_seed_same_run():
    scenario = Scenario(world="warehouse", strategy="nearest", seed=3, sim=SimConfig(max_time=40.0),
                        comms=CommsConfig(radius=4.0, line_of_sight=True),
                        failures=FailuresConfig(rate=0.05))
    first, again = run(scenario).metrics, run(scenario).metrics
    for key in NOT_COMPARED:
        first.pop(key), again.pop(key)
    assert first == again
    assert first["robots_failed"] >= 1  # 1 - exp(-0.05 * 40) = 86 % per robot: seed 3 fails some
