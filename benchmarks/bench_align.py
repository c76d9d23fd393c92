"""Transform estimation between different robots' maps (merging without known starts).

For each world (near starts, nearest, seed 1), the published maps of robots 1, 2 and 3 when the
team's completeness first reaches 0.3 and 0.6; robot 2's and 3's maps are moved into a frame at
(3.7 m, -2.2 m, 35 deg) and :func:`mrexplore.robot.align.estimate` is asked for that transform
against robot 1's map. Prints each pair's error and confidence, and how many pairs were placed
within 0.5 m / 5 deg, refused, or placed wrongly.

    python benchmarks/bench_align.py [--feature orb|sift]
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from mrexplore.config import MergeConfig, Scenario, SimConfig
from mrexplore.grid import GridSpec, Pose
from mrexplore.robot import frames
from mrexplore.robot.align import estimate
from mrexplore.robot.merge import merge_maps
from mrexplore.sim.loop import Simulation
from mrexplore.strategies import TeamInfo

TRUTH = Pose(3.7, -2.2, math.radians(35.0))


def team_maps(world: str) -> dict[float, list[tuple[np.ndarray, GridSpec]]]:
    sim = Simulation(Scenario(world=world, strategy="nearest", sim=SimConfig(max_time=900.0)))
    team = TeamInfo(n_robots=3, start_poses=tuple(sim.starts), resolution=0.1, robot_radius=0.18,
                    sensor_range=50.0, goal_tolerance=0.5,
                    initial_specs=tuple(r.belief.anchor for r in sim.robots), region=sim.spec.bounds)
    sim.strategy.reset(team, sim.strategy_rng)
    out, step = {}, 0
    for target in (0.3, 0.6):
        while not sim.trace.completeness or sim.trace.completeness[-1] < target:
            sim.step(step)
            step += 1
        out[target] = [(np.array(r.belief.published), r.belief.published_spec) for r in sim.robots]
    return out


def seen_from(grid: np.ndarray, spec: GridSpec, frame: Pose) -> tuple[np.ndarray, GridSpec]:
    x0, x1, y0, y1 = spec.bounds
    xs, ys = frames.apply(frames.inverse(frame), np.array([x0, x1, x0, x1]), np.array([y0, y0, y1, y1]))
    r = spec.resolution
    out = GridSpec(rows=int(math.ceil((ys.max() - ys.min()) / r)) + 2,
                   cols=int(math.ceil((xs.max() - xs.min()) / r)) + 2, resolution=r,
                   origin_x=math.floor(xs.min() / r) * r - r, origin_y=math.floor(ys.min() / r) * r - r)
    return merge_maps([grid], [spec], [frames.inverse(frame)], out), out


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--feature", default="orb")
    config = MergeConfig(feature=parser.parse_args().feature)
    placed = refused = wrong = 0
    for world in ("office", "maze", "blocks", "warehouse"):
        for explored, team in team_maps(world).items():
            first, first_spec = team[0]
            for j in (1, 2):
                moved, moved_spec = seen_from(*team[j], TRUTH)
                found = estimate(first, first_spec, moved, moved_spec, config)
                if found is None:
                    refused += 1
                    print(f"{world:9s} {explored:.1f} robot {j + 1}: refused")
                    continue
                dxy, dyaw = frames.error(found.transform, TRUTH)
                ok = dxy <= 0.5 and dyaw <= math.radians(5.0)
                placed, wrong = placed + ok, wrong + (not ok)
                print(f"{world:9s} {explored:.1f} robot {j + 1}: error {dxy:.2f} m "
                      f"{math.degrees(dyaw):.1f} deg, confidence {found.confidence:.2f}"
                      f"{'' if ok else '  WRONG'}")
    print(f"placed within 0.5 m / 5 deg: {placed}, refused: {refused}, wrong: {wrong}")


if __name__ == "__main__":
    main()
