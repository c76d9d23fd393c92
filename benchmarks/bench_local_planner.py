"""The local planner's fast path against its exact path, on scenes recorded from a real run.

Run: ``python benchmarks/bench_local_planner.py [--world office --strategy cfe --seconds 30]
[--save FILE | --scenes FILE]``. Records, from one in-process simulation, every local costmap update
(the obstacle layer and origin before it, the scan) and every planner call (the planner's state,
the costmap, pose and velocities), then replays each scene through the fast path (the default) and
the exact path (``LocalCostmap(exact=True)``, ``TrajectoryPlanner(exact=True)``: every sample rolled
out and every outline walked, a plain whole-grid distance transform) in the same run. Prints the
machine, the per-call time of each, their ratio, and the number of scenes whose results differ
(must be 0: commands, planner state, cost grids and distance grids compared bit for bit).

``--save`` keeps the recorded scenes (pickle) for a later ``--scenes`` run, e.g. when the simulator
is being changed. Not collected by pytest (it lives outside ``tests/``).
"""

from __future__ import annotations

import argparse
import copy
import pickle
import sys
import time
from pathlib import Path

import numpy as np
from machine_info import machine

from mrexplore.config import LocalPlannerConfig
from mrexplore.robot.local_costmap import LocalCostmap
from mrexplore.robot.local_planner import TrajectoryPlanner

# planner attributes that are not its state between calls
_GRIDS = ("config", "exact", "path_dist", "goal_dist", "_no_cells")


def _costmap_state(costmap: LocalCostmap) -> dict:
    return {"obstacles": costmap.obstacles.copy(), "origin": (costmap.origin_x, costmap.origin_y)}


def _planner_state(planner: TrajectoryPlanner) -> dict:
    return {k: copy.deepcopy(v) for k, v in vars(planner).items() if k not in _GRIDS}


def record(world: str, strategy: str, start: str, seconds: float) -> dict:
    """Scenes of one run: the inputs of every costmap update and planner call."""
    from mrexplore.config import Scenario, SimConfig  # the simulator only when recording
    from mrexplore.sim.loop import Simulation

    scenes: dict = {"costmap": [], "planner": []}
    update, compute = LocalCostmap.update, TrajectoryPlanner.compute_velocity_commands

    def recorded_update(self, pose, sensor, points, valid=None):
        scenes["costmap"].append({"before": _costmap_state(self), "args": (
            pose, (float(sensor[0]), float(sensor[1])), np.array(points, dtype=np.float64),
            None if valid is None else np.array(valid, dtype=bool))})
        return update(self, pose, sensor, points, valid)

    def recorded_compute(self, pose, v, w, costmap):
        scenes["planner"].append({"before": _planner_state(self), "costmap": _costmap_state(costmap),
                                  "args": (pose, float(v), float(w))})
        return compute(self, pose, v, w, costmap)

    LocalCostmap.update = recorded_update  # type: ignore[method-assign]
    TrajectoryPlanner.compute_velocity_commands = recorded_compute  # type: ignore[method-assign]
    try:
        Simulation(Scenario(world=world, strategy=strategy, start=start,
                            sim=SimConfig(max_time=seconds))).run()
    finally:
        LocalCostmap.update = update  # type: ignore[method-assign]
        TrajectoryPlanner.compute_velocity_commands = compute  # type: ignore[method-assign]
    return scenes


def _restore(costmap: LocalCostmap, state: dict) -> None:
    costmap.obstacles = state["obstacles"].copy()
    costmap.origin_x, costmap.origin_y = state["origin"]


def replay_costmap(scene: dict, costmap: LocalCostmap) -> tuple[float, tuple]:
    """One LocalCostmap.update from its recorded state: the time [s] and the results."""
    _restore(costmap, scene["before"])
    t0 = time.perf_counter()
    costmap.update(*scene["args"])
    spent = time.perf_counter() - t0
    return spent, (costmap.cost.copy(), costmap.obstacles.copy(), costmap.origin_x, costmap.origin_y)


def replay_planner(scene: dict, costmap: LocalCostmap, planner: TrajectoryPlanner) -> tuple[float, tuple]:
    """One compute_velocity_commands from its recorded state (the costmap rebuilt from the
    recorded obstacle layer, untimed): the time [s] and the results."""
    _restore(costmap, scene["costmap"])
    costmap.refresh()
    vars(planner).update(copy.deepcopy(scene["before"]))
    planner.path_dist = np.zeros((0, 0))
    pose, v, w = scene["args"]
    t0 = time.perf_counter()
    cmd = planner.compute_velocity_commands(pose, v, w, costmap)
    spent = time.perf_counter() - t0
    return spent, (tuple(cmd), repr(_planner_state(planner)), planner.path_dist.copy(),
                   planner.goal_dist.copy())


def compare(scenes: dict) -> int:
    """Print fast and exact per-call times (each scene run by both, alternately, so that load
    from other processes falls on both alike) and return the number of differing results."""
    config = LocalPlannerConfig()
    maps = {exact: LocalCostmap(config, exact=exact) for exact in (False, True)}
    planners = {exact: TrajectoryPlanner(config, exact=exact) for exact in (False, True)}
    runs = (("costmap update", scenes["costmap"], lambda scene, exact: replay_costmap(scene, maps[exact])),
            ("planner call", scenes["planner"],
             lambda scene, exact: replay_planner(scene, maps[exact], planners[exact])))
    bad = 0
    for label, items, replay in runs:
        spent = {False: 0.0, True: 0.0}
        differ = 0
        for scene in items:
            results = {}
            for exact in (False, True):
                spent[exact] += (timed := replay(scene, exact))[0]
                results[exact] = timed[1]
            differ += not _same(results[False], results[True])
        n = max(len(items), 1)
        fast_call, exact_call = spent[False] / n, spent[True] / n
        print(f"{label:15s} fast {fast_call * 1e6:8.1f} us/call   exact {exact_call * 1e6:8.1f} us/call   "
              f"ratio {exact_call / max(fast_call, 1e-12):5.1f}x   differing results {differ}/{len(items)}")
        bad += differ
    return bad


def _same(x, y) -> bool:
    if isinstance(x, np.ndarray):
        return x.shape == y.shape and bool(np.array_equal(x, y))
    if isinstance(x, tuple):
        return len(x) == len(y) and all(_same(i, j) for i, j in zip(x, y, strict=True))
    return bool(x == y)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="office")
    parser.add_argument("--strategy", default="cfe")
    parser.add_argument("--start", default="near")
    parser.add_argument("--seconds", type=float, default=30.0, help="simulated time to record [s]")
    parser.add_argument("--scenes", type=Path, help="replay these recorded scenes instead")
    parser.add_argument("--save", type=Path, help="keep the recorded scenes here")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    if args.scenes:
        scenes = pickle.loads(args.scenes.read_bytes())
        print(f"scenes: {args.scenes}")
    else:
        scenes = record(args.world, args.strategy, args.start, args.seconds)
        print(f"scenes: {args.world} {args.start} {args.strategy}, {args.seconds:g} simulated s")
        if args.save:
            args.save.write_bytes(pickle.dumps(scenes, protocol=5))
    n_cost, n_plan = len(scenes["costmap"]), len(scenes["planner"])
    print(f"{n_cost} costmap updates, {n_plan} planner calls")
    bad = compare(scenes)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
