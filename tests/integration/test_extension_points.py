"""The loop's extension points in the real simulator: sensor, liveness, observation model, output
writers, declared strategy hooks, strategy wrappers; and the run folder's thesis lines."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from mrexplore.config import Scenario, SimConfig, TimingConfig
from mrexplore.errors import InputError
from mrexplore.grid import Point
from mrexplore.io.runfolder import WRITERS, write_run
from mrexplore.sim import sensors
from mrexplore.sim.loop import Simulation
from mrexplore.sim.observe import FullKnowledge
from mrexplore.strategies import StrategySpec, make_strategy
from mrexplore.strategies.wrappers import StrategyWrapper

# exact timing: the tests below act at the first decision, t = 0
QUICK = Scenario(world="warehouse", strategy="nearest", seed=3, sim=SimConfig(max_time=20.0),
                 timing=TimingConfig(vary=False))


def test_the_run_folder_thesis_lines_column_by_column(tmp_path):
    result = Simulation(QUICK).run()
    folder = write_run(result, tmp_path / "run")
    m = json.loads((folder / "metrics.json").read_text())
    stats = (folder / "stats.txt").read_text().rstrip("\n").split("\t")
    time_s = m["exploration_time_s"] if m["complete"] else m["sim_time_s"]
    assert stats[:3] == ["warehouse", "near", "3"]  # the run column is the seed
    assert float(stats[3]) == pytest.approx(time_s)
    assert float(stats[4]) == pytest.approx(m["merged_free_m2"], rel=1e-5)
    assert float(stats[5]) == pytest.approx(m["merged_occupied_m2"], rel=1e-5)
    assert float(stats[6]) == pytest.approx(m["thesis_explored_ratio"], rel=1e-5)
    assert [float(v) for v in stats[7:]] == pytest.approx(m["distance_m"], rel=1e-5)
    assert m["merged_free_m2"] != m["merged_occupied_m2"]  # so a swap of the columns shows
    overlaps = (folder / "overlaps.txt").read_text().rstrip("\n").split("\t")
    assert overlaps[:3] == ["warehouse", "near", "3"]
    expected = [m["map_overlap"][f"robot_{i}"] for i in (1, 2, 3)] + [m["map_overlap"]["merged"]]
    assert [float(v) for v in overlaps[3:]] == pytest.approx(expected, rel=1e-5)
    assert len(set(overlaps[3:])) > 1


def test_a_robot_taken_out_never_moves_again_and_the_team_goes_on():
    sim = Simulation(QUICK)
    seen = []

    class TakeOutAtFive(StrategyWrapper):
        def decide(self, obs):
            seen.append(obs.alive)
            if obs.time >= 5.0 and obs.is_alive(1):
                sim.take_out(1)
            goals = super().decide(obs)
            return {i: g for i, g in goals.items() if i != 1 or obs.is_alive(1)}

    sim.strategy = TakeOutAtFive(sim.strategy)
    poses = []
    result = sim.run(progress=lambda t, c: poses.append((t, sim.robots[1].pose)))
    out_at = sim.robots[1].distance
    after = [p for t, p in poses if t > 5.5]
    assert after and all(p == after[0] for p in after)  # robot 2 never moves again
    assert result.metrics["distance_m"][1] == out_at
    assert result.metrics["distance_m"][0] > 0 and result.metrics["distance_m"][2] > 0
    assert seen[0] == (True, True, True) and seen[-1] == (True, False, True)


def test_goals_for_a_robot_that_is_out_are_ignored():
    sim = Simulation(QUICK)
    sim.take_out(0)
    result = sim.run()
    assert result.metrics["distance_m"][0] == 0.0
    assert sim.robots[0].nav.goal is None


def test_the_sensor_is_chosen_by_configuration(monkeypatch):
    calls = []

    def counting(scenario, caster):
        lidar = sensors.SENSORS["lidar"](scenario, caster)

        class Counting:
            def scan(self, pose, rng, discs=None):
                calls.append(pose)
                return lidar.scan(pose, rng, discs)

        return Counting()

    monkeypatch.setitem(sensors.SENSORS, "counting", counting)
    scenario = dataclasses.replace(QUICK, sim=dataclasses.replace(QUICK.sim, sensor="counting"))
    counted = Simulation(scenario).run()
    plain = Simulation(QUICK).run()
    assert calls  # the configured sensor did the scanning, and gave the same run
    assert counted.metrics["completeness"] == plain.metrics["completeness"]
    with pytest.raises(InputError, match="unknown sensor 'sim.sensor=lidr'.*did you mean 'lidar'"):
        Simulation(dataclasses.replace(QUICK, sim=dataclasses.replace(QUICK.sim, sensor="lidr")))


def test_the_observation_is_built_by_the_observation_model():
    times = []

    class Delayed(FullKnowledge):
        """A model that hides the merged map (a strategy then sees nothing new)."""

        def observe(self, view, t):
            times.append(t)
            obs = super().observe(view, t)
            return dataclasses.replace(obs, merged=np.full_like(obs.merged, -1))

    result = Simulation(QUICK, observation_model=Delayed()).run()
    assert times and times == sorted(times)
    assert result.metrics["total_distance_m"] == 0.0  # nearest saw no frontier: nobody moved


def test_output_writers_are_a_list_and_metrics_json_comes_last(tmp_path):
    result = Simulation(QUICK).run()
    order = []

    def extra(result, folder):
        order.append(sorted(p.name for p in folder.iterdir()))
        (folder / "extra.txt").write_text("x")

    write_run(result, tmp_path / "a", writers=[*WRITERS[:-1], extra, WRITERS[-1]])
    assert (tmp_path / "a/extra.txt").read_text() == "x"
    assert "metrics.json" not in order[0] and "trace.csv" in order[0]
    write_run(result, tmp_path / "b", writers=[WRITERS[-1]])
    assert sorted(p.name for p in (tmp_path / "b").iterdir() if not p.name.startswith(".")) == [
        "metrics.json"]


def test_debug_output_needs_the_declared_hook(tmp_path):
    with pytest.raises(InputError, match="has no debug output"):
        Simulation(QUICK, debug_dir=tmp_path / "d")
    with pytest.raises(ValueError, match="unknown hooks"):
        StrategySpec("x", "x", object, lambda p: None, hooks=("debugg",))


def test_a_goal_inside_a_wall_is_counted():
    class IntoTheWall(StrategyWrapper):
        def decide(self, obs):
            goals = super().decide(obs)
            if obs.time == 0.0:
                goals[0] = Point(0.0, 4.0)  # inside the warehouse's rack row at y = 4
            return goals

    sim = Simulation(QUICK, strategy=IntoTheWall(make_strategy("nearest")))
    truth = sim.world.truth
    assert truth.data[truth.spec.cell_of(0.0, 4.0)] != 0, "the test's goal must be in a wall"
    result = sim.run()
    assert result.metrics["goals_in_walls"] == 1
