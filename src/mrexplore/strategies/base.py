"""The strategy contract: what an exploration node reads, and what it publishes.

A strategy is the seed's *exploration module*. Like a ROS exploration node it subscribes to each
robot's published map, the merged map, the poses, each robot's current goal and navigation status and
the clock, and it publishes goals (``move_base_simple/goal``). It never sees the ground truth.

The simulation calls :meth:`Strategy.reset` once, then :meth:`Strategy.decide` every ``1 / rate_hz``
simulated seconds. ``decide`` returns only the goals that *change*: ``{robot_index: Point}`` sends a
new goal, ``{robot_index: None}`` cancels the robot's goal, a robot left out keeps what it has.
Sending the goal a robot already has re-sends it: navigation restarts it, as move_base does (the
goal under way ends PREEMPTED, the plan is made anew, the patience and oscillation clocks
restart). A strategy that means "keep going" leaves the robot out.

Maps have their own geometry: each robot's published map has the extent and origin of its
gmapping map (``Observation.robot_specs``), the merged map is their union
(``Observation.spec``); all lie on one lattice of ``TeamInfo.resolution`` cells.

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
from mrexplore.robot.merge import paste
from mrexplore.robot.status import GoalStatus

__all__ = ["HOOKS", "DebugOutput", "GoalStatus", "Observation", "Strategy",
           "StrategySpec", "TeamInfo"]


@dataclass(frozen=True)
class TeamInfo:
    """What a strategy knows of the team before the run starts.

    Attributes:
        n_robots: team size.
        start_poses: each robot's start pose in the world frame.
        resolution: [m] cell size of every map (gmapping ``delta``).
        robot_radius: [m].
        sensor_range: usable lidar range [m] (what the mapper integrates).
        goal_tolerance: [m] distance at which navigation reports SUCCEEDED.
        initial_specs: each robot's first map geometry (gmapping's ``xmin``..``ymax`` box around
            its start), as a node could read from the launch file; empty when not given.
        region: ``(x_min, x_max, y_min, y_max)`` [m], the area an operator marks out for the
            detectors that need one (rrt_exploration's points clicked in RViz); None when not
            given. It is not map geometry: the maps' extents are in the observations. A ROS
            node knows no more of the world than this before its maps arrive.
        vary: the run's variation switch (``timing.vary``): when False, a strategy that models
            timing variation of its own (a start-up delay drawn per run) uses its mean.
    """

    n_robots: int
    start_poses: tuple[Pose, ...]
    resolution: float
    robot_radius: float
    sensor_range: float
    goal_tolerance: float
    initial_specs: tuple[GridSpec, ...] = ()
    region: tuple[float, float, float, float] | None = None
    vary: bool = True


@dataclass(frozen=True)
class Observation:
    """One snapshot of what the exploration nodes can read, at simulated time ``time``.

    Arrays are read-only views (int8; -1 unknown, 0 free, 100 occupied); ``merged`` has
    ``spec.shape``, ``robot_maps[i]`` has ``robot_specs[i].shape``. Maps of different geometry
    share one lattice: :meth:`robot_map_on` puts a robot map on the merged map's cells.

    Attributes:
        time: simulated time [s].
        merged: the merged map (thesis 4.4), refreshed at the merge rate: the union of the robot
            maps, over the bounding box of their extents (it grows during a run).
        robot_maps: each robot's *published* map, refreshed every map_update_interval.
        poses: each robot's pose.
        goals: each robot's current goal, or None.
        statuses: each robot's navigation status.
        spec: geometry of ``merged``.
        map_stamp: a counter that grows whenever ``merged`` or any robot map changes, so a
            strategy can skip work when nothing new arrived.
        alive: whether each robot takes part (empty: all do).
        robot_specs: geometry of each robot map (empty: every map has ``spec``'s geometry).
        me: the robot whose view this is, under limited communication (``comms``): every field
            is then what robot ``me`` knows (its own merged map, the maps, poses, goals and
            statuses it last received, ``docs/conditions.md``) and only its goal is used. None:
            the central node that reads every topic (the thesis' set-up).
        heard: with ``me``, the simulated time [s] at which robot ``me`` last heard each robot
            (its own entry: now; ``-inf``: never); empty otherwise.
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
    robot_specs: tuple[GridSpec, ...] = ()
    me: int | None = None
    heard: tuple[float, ...] = ()

    def robot_spec(self, index: int) -> GridSpec:
        """Geometry of ``robot_maps[index]``."""
        return self.robot_specs[index] if self.robot_specs else self.spec

    def robot_map_on(self, index: int, spec: GridSpec | None = None) -> np.ndarray:
        """Robot ``index``'s published map on the cells of ``spec`` (default: the merged map's),
        unknown where the robot's map does not reach (a new array)."""
        target = self.spec if spec is None else spec
        return paste(self.robot_maps[index], self.robot_spec(index), target)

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
        decentralised: the original runs one node per robot, each deciding its own goal from what
            it knows, so under limited communication each robot's instance may decide for
            ``obs.me`` alone. False: a central node decides for the team; under limited
            communication every robot runs its own copy of it on its own view and follows its
            own goal (``docs/conditions.md``).
        source: the paper and the code it follows (``mrexplore strategies NAME`` shows it).
    """

    name: str
    summary: str
    params_cls: type
    factory: Callable[[Any], Strategy]
    preset: tuple[tuple[str, Any], ...] = ()
    hooks: tuple[str, ...] = ()
    decentralised: bool = False
    source: str = ""

    def __post_init__(self) -> None:
        unknown = sorted(set(self.hooks) - set(HOOKS))
        if unknown:
            raise ValueError(f"strategy '{self.name}': unknown hooks {unknown} "
                             f"(known: {', '.join(HOOKS)})")
