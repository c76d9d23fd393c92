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
:func:`mrexplore.strategies.conformance.check_strategy`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Protocol, runtime_checkable

import numpy as np

from mrexplore.grid import GridSpec, Point, Pose


class GoalStatus(str, Enum):
    """Navigation status of a robot's current goal (actionlib GoalStatus names)."""

    NONE = "NONE"  # no goal was ever sent, or it was cancelled
    PENDING = "PENDING"  # received, not yet planned
    ACTIVE = "ACTIVE"  # a path exists and the robot follows it
    SUCCEEDED = "SUCCEEDED"  # the robot came within the goal tolerance
    ABORTED = "ABORTED"  # no plan, or no progress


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


@runtime_checkable
class Strategy(Protocol):
    """A coordination strategy: which robot goes to which frontier."""

    rate_hz: float

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        """Start a new run for ``team``; draw every random number from ``rng``."""

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        """Return the goals that change (robot index -> goal, or None to cancel)."""


@dataclass
class DebugSink:
    """Where a strategy may record what it saw and decided, when the user asks for ``--debug``.

    ``records`` collects one dict per decision (JSON-serialisable values and numpy arrays);
    the CLI writes them out. A strategy checks ``enabled`` before doing extra work.
    """

    enabled: bool = False
    records: list[dict[str, Any]] = field(default_factory=list)

    def record(self, **values: Any) -> None:
        if self.enabled:
            self.records.append(values)
