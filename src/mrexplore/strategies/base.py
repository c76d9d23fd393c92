"""The strategy contract: what an exploration node reads, and what it publishes.

A strategy is the seed's *exploration module*. Like a ROS exploration node it subscribes to each
robot's published map, the merged map, the poses, each robot's current goal and navigation status and
the clock, and it publishes goals (``move_base_simple/goal``). It never sees the ground truth.

The simulation calls :meth:`Strategy.reset` once, then :meth:`Strategy.decide` every ``1 / rate_hz``
simulated seconds. ``decide`` returns only the goals that *change*: ``{robot_index: Point}`` sends a
new goal, ``{robot_index: None}`` cancels the robot's goal, a robot left out keeps what it has.
Sending a robot the goal it already has is allowed and changes nothing.

A strategy must be deterministic given the generator passed to ``reset`` and must keep its state
between calls; it must not read a global random state. Check a strategy with
:func:`mrexplore.experiments.conformance.check_strategy` (or ``mrexplore check FILE.py``).

Optional hooks: a strategy may offer more than ``reset`` and ``decide``. Each hook is a protocol
here (:data:`HOOKS`), and a strategy's :class:`StrategySpec` *declares* the hooks it offers; the
simulator uses a hook only when it is declared, never by probing for attributes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from mrexplore.grid import GridSpec, Point, Pose
from mrexplore.robot.status import GoalStatus

__all__ = ["HOOKS", "DebugOutput", "GoalStatus", "Observation", "Strategy",
           "StrategySpec", "TeamInfo"]


@dataclass(frozen=True)
class TeamInfo:
    """What a strategy knows of the team before the run starts.

    Attributes:
        n_robots: team size.
        start_poses: each robot's start pose in the world frame.
        spec: geometry of every map in the observations (robot maps and merged map).
        robot_radius: [m].
        sensor_range: usable lidar range [m] (what the mapper integrates).
        goal_tolerance: [m] distance at which navigation reports SUCCEEDED.
    """

    n_robots: int
    start_poses: tuple[Pose, ...]
    spec: GridSpec
    robot_radius: float
    sensor_range: float
    goal_tolerance: float


@dataclass(frozen=True)
class Observation:
    """One snapshot of what the exploration nodes can read, at simulated time ``time``.

    Arrays are read-only views (int8, ``spec.shape``; -1 unknown, 0 free, 100 occupied).

    Attributes:
        time: simulated time [s].
        merged: the merged map (thesis 4.4), refreshed at the merge rate.
        robot_maps: each robot's *published* map, refreshed every map_update_interval.
        poses: each robot's pose.
        goals: each robot's current goal, or None.
        statuses: each robot's navigation status.
        spec: geometry of the maps.
        map_stamp: a counter that grows whenever ``merged`` or any robot map changes, so a
            strategy can skip work when nothing new arrived.
    """

    time: float
    merged: np.ndarray
    robot_maps: tuple[np.ndarray, ...]
    poses: tuple[Pose, ...]
    goals: tuple[Point | None, ...]
    statuses: tuple[GoalStatus, ...]
    spec: GridSpec
    map_stamp: int = 0
    alive: tuple[bool, ...] = ()

    def is_alive(self, index: int) -> bool:
        """Whether robot ``index`` still takes part in the run (all robots do unless a fault
        model took one out; a goal for a robot that is out is ignored)."""
        return not self.alive or self.alive[index]


@runtime_checkable
class Strategy(Protocol):
    """A coordination strategy: which robot goes to which frontier."""

    rate_hz: float

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        """Start a new run for ``team``; draw every random number from ``rng``."""

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        """Return the goals that change (robot index -> goal, or None to cancel)."""


class DebugOutput(Protocol):
    """Hook ``"debug"``: write the strategy's insides (what it saw and decided) for ``--debug``."""

    def enable_debug(self, out_dir: Path) -> None:
        """From now on, write debug files into ``out_dir`` (it exists)."""


# Every optional hook a strategy may declare in its spec, by name.
HOOKS: dict[str, type] = {"debug": DebugOutput}


@dataclass(frozen=True)
class StrategySpec:
    """A registered strategy.

    Attributes:
        name: what ``--strategy`` takes.
        summary: one line for ``mrexplore strategies``.
        params_cls: frozen dataclass of the strategy's parameters (fields made with ``param``).
        factory: ``factory(params) -> Strategy``.
        preset: parameter values that this name sets over the dataclass defaults
            (``cfe-thesis`` is ``cfe`` with the thesis' Appendix F values).
        hooks: names of the optional hooks (:data:`HOOKS`) its strategies offer.
    """

    name: str
    summary: str
    params_cls: type
    factory: Callable[[Any], Strategy]
    preset: tuple[tuple[str, Any], ...] = ()
    hooks: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        unknown = sorted(set(self.hooks) - set(HOOKS))
        if unknown:
            raise ValueError(f"strategy '{self.name}': unknown hooks {unknown} "
                             f"(known: {', '.join(HOOKS)})")
