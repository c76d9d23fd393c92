"""The environment's own parameters: what an agent sees, what it may do, and what it is paid.

They are design choices of the reinforcement-learning interface, not of the seed's set-up (the
simulation under the environment keeps every fidelity default of :class:`mrexplore.config.Scenario`);
``docs/rl.md`` explains each.
"""

from __future__ import annotations

import dataclasses

from mrexplore.params import param

ACTIONS = ("frontier", "point")
DECIDE_ON = ("period", "idle")
MAP_SOURCES = ("merged", "own")
AREA_REWARDS = ("team", "own")


@dataclasses.dataclass(frozen=True)
class EnvConfig:
    """Spaces, decision points and reward of :class:`mrexplore.env.ExplorationEnv`."""

    action: str = param("frontier", "'frontier': Discrete choice among the nearest frontier clusters "
                        "(0 keeps the goal); 'point': a Box goal in the map crop", choices=ACTIONS)
    n_frontiers: int = param(8, "frontier clusters offered per agent, nearest first [clusters]", ge=1)
    min_cluster: int = param(3, "smallest frontier cluster offered [cells]", ge=1)
    decision_hz: float = param(1.0, "rate of decision ticks [Hz] of simulated time", gt=0.0, le=10.0)
    decide_on: str = param("period", "'period': every decision tick is an environment step; 'idle': "
                           "only ticks at which some robot has no goal under way", choices=DECIDE_ON)
    map_source: str = param("merged", "map the crop and the frontiers come from: the team's merged map "
                            "or the robot's own published map", choices=MAP_SOURCES)
    crop_cells: int = param(64, "side of the observed map crop [cells of the observation]", ge=4)
    crop_downsample: int = param(4, "map cells per observation cell along each side (a block is "
                                 "occupied if any cell is, else free if any is, else unknown)", ge=1)
    area_weight: float = param(1.0, "reward per newly known explorable area [1/m^2]", ge=0.0)
    distance_weight: float = param(0.1, "cost per distance the robot travelled [1/m]", ge=0.0)
    area_reward: str = param("team", "whose newly known area pays each agent: the team's merged map "
                             "or the robot's own map", choices=AREA_REWARDS)
