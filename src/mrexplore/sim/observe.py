"""What each strategy is told: the one place where an :class:`Observation` is built.

An observation model decides what the exploration node knows at a decision: today every model
sees every robot's published map, the merged map, every pose, goal and status (the thesis'
centralised set-up, :class:`FullKnowledge`). A communication model (who heard whom, and when)
plugs in here as another :class:`ObservationModel` (see ``docs/extending.md``).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from mrexplore.grid import GridSpec, Point, Pose
from mrexplore.robot.status import GoalStatus
from mrexplore.strategies.base import Observation


class TeamView(Protocol):
    """The simulator's state that an observation is made from (per-robot sequences)."""

    merged: np.ndarray
    merged_spec: GridSpec  # geometry of ``merged``
    map_stamp: int

    def published_maps(self) -> Sequence[np.ndarray]: ...
    def published_specs(self) -> Sequence[GridSpec]: ...
    def poses(self) -> Sequence[Pose]: ...
    def goals(self) -> Sequence[Point | None]: ...
    def statuses(self) -> Sequence[GoalStatus]: ...
    def alive(self) -> Sequence[bool]: ...


class ObservationModel(Protocol):
    """Builds the strategy's observation at simulated time ``t``."""

    def observe(self, view: TeamView, t: float) -> Observation: ...


class FullKnowledge:
    """The thesis' set-up: one central node that reads every topic without loss or delay."""

    def observe(self, view: TeamView, t: float) -> Observation:
        return Observation(
            time=t, merged=view.merged, robot_maps=tuple(view.published_maps()),
            poses=tuple(view.poses()), goals=tuple(view.goals()),
            statuses=tuple(view.statuses()), spec=view.merged_spec, map_stamp=view.map_stamp,
            alive=tuple(view.alive()), robot_specs=tuple(view.published_specs()),
        )
