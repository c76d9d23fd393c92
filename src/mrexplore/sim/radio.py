"""Limited communication: a radio model that decides who hears whom, and what each robot knows.

Off by default (the thesis' set-up: one central node reads every topic, :class:`FullKnowledge`
in :mod:`mrexplore.sim.observe`); ``comms.radius > 0`` or ``comms.line_of_sight`` turns it on.
The rules (``docs/conditions.md`` states them for users):

* **Links.** Two live robots are linked when their centres are at most ``comms.radius`` apart
  (0: any distance) and, with ``comms.line_of_sight``, the segment between them crosses no
  wall of the ground truth (robots do not block a link). A robot out of the run has no links.
* **Reach.** With ``comms.relay`` (multi-hop) a robot reaches every robot of its connected
  component of the link graph; without it, only the robots it is linked to.
* **Exchange**, at every merge (``sim.merge_hz``): every robot ``j`` that ``i`` reaches delivers to
  ``i`` one *state message* (its pose, current goal and navigation status) and, when ``j``
  published a map since the copy ``i`` holds, that *map message*. A delivery counts once, end
  to end, whatever the hops. No store and forward: ``i`` keeps the last copy it received from
  each teammate, and nothing about a robot it does not reach comes through a third one.
* **Knowledge.** Robot ``i`` knows its own published map, pose, goal and status now, and each
  teammate's as last delivered (before the first contact: an unknown map on the teammate's
  initial extent, its start pose, no goal). Its merged map is the merge of its own map and
  the copies it holds (thesis 4.4's rule), refreshed at each exchange.
* **Failures** are known to all (``obs.alive``, as a lost heartbeat would tell): a failed robot
  sends nothing more, and what teammates hold of it stays.

The evaluator is not subject to the radio: it measures the team's maps as the thesis'
performance evaluator did (every robot's published map), and the stop rule with it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from mrexplore.config import CommsConfig
from mrexplore.grid import UNKNOWN, GridSpec, Point, Pose
from mrexplore.robot.merge import merge_aligned
from mrexplore.robot.status import GoalStatus
from mrexplore.sim.observe import TeamView
from mrexplore.sim.raycast import RayCaster
from mrexplore.strategies.base import Observation

# Serialised sizes of the ROS messages a robot would send [bytes]: a std_msgs/Header with an
# 11-character frame id ("robot_1/map") is 4 + 8 + 4 + 11 = 27; nav_msgs/MapMetaData is
# 8 + 4 + 4 + 4 + 56 (a Pose: 7 float64) = 76; the int8 data array has a 4-byte length.
HEADER_BYTES = 27
MAP_HEADER_BYTES = HEADER_BYTES + 76 + 4  # nav_msgs/OccupancyGrid without its cells
STATE_BYTES = 2 * (HEADER_BYTES + 56) + 1  # PoseStamped pose, PoseStamped goal, 1-byte status


def links(points: np.ndarray, alive: Sequence[bool], radius: float,
          caster: RayCaster | None) -> np.ndarray:
    """Which robots hear each other directly.

    Args:
        points: float64 (n, 2) robot centres [m], world frame.
        alive: whether each robot is in the run.
        radius: range [m]; 0 for no range limit.
        caster: casts against the truth's walls for line of sight; None for no such test.

    Returns:
        bool (n, n), symmetric, False on the diagonal.
    """
    n = len(points)
    live = np.asarray(alive, dtype=bool)
    gap = np.hypot(*(points[:, None, :] - points[None, :, :]).transpose(2, 0, 1))
    linked = live[:, None] & live[None, :] & ~np.eye(n, dtype=bool)
    if radius > 0:
        linked &= gap <= radius
    if caster is not None:
        for i, j in zip(*np.nonzero(np.triu(linked)), strict=True):
            dx, dy = points[j] - points[i]
            hit = caster.cast(points[i, 0], points[i, 1], np.array([math.atan2(dy, dx)]), gap[i, j])[0]
            linked[i, j] = linked[j, i] = not hit < gap[i, j]
    return linked


def reach(linked: np.ndarray, relay: bool) -> np.ndarray:
    """bool (n, n): whom each robot reaches, by relay through its connected component or directly."""
    if not relay:
        return linked.copy()
    from scipy.sparse.csgraph import connected_components  # here: only runs with comms pay for it

    _, label = connected_components(linked, directed=False)
    out = label[:, None] == label[None, :]
    np.fill_diagonal(out, False)
    return out


@dataclass
class Knowledge:
    """What one robot holds of each robot (its own entries are refreshed when it is observed)."""

    maps: list[np.ndarray]
    specs: list[GridSpec]
    poses: list[Pose]
    goals: list[Point | None]
    statuses: list[GoalStatus]
    heard: list[float]  # [s] when each robot's state was last delivered; -inf: never
    merged: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), np.int8))
    merged_spec: GridSpec | None = None


class RadioModel:
    """Per-robot knowledge under a radio (the rules are in the module docstring).

    Counters: ``messages`` and ``bytes`` delivered, ``out_of_contact`` [s] per robot (a live
    robot that reaches no live teammate at an exchange is counted out of contact since the
    previous exchange; a robot alone in the team or out of the run is not counted).
    """

    def __init__(self, cfg: CommsConfig, caster: RayCaster, view: TeamView,
                 initial_specs: Sequence[GridSpec]):
        self.cfg = cfg
        self.caster = caster if cfg.line_of_sight else None
        n = len(initial_specs)
        poses, statuses = list(view.poses()), list(view.statuses())
        blank = [np.full(s.shape, UNKNOWN, dtype=np.int8) for s in initial_specs]
        self.known = [Knowledge(maps=list(blank), specs=list(initial_specs), poses=list(poses),
                                goals=[None] * n, statuses=list(statuses), heard=[-math.inf] * n)
                      for _ in range(n)]
        self.messages = 0
        self.bytes = 0
        self.out_of_contact = [0.0] * n
        self.last_exchange: float | None = None

    def exchange(self, view: TeamView, t: float) -> None:
        """One exchange at simulated time ``t`` [s]: deliveries, then each robot's merged map."""
        poses, alive = list(view.poses()), list(view.alive())
        maps, specs = list(view.published_maps()), list(view.published_specs())
        goals, statuses = list(view.goals()), list(view.statuses())
        points = np.array([(p.x, p.y) for p in poses], dtype=np.float64).reshape(-1, 2)
        reached = reach(links(points, alive, self.cfg.radius, self.caster), self.cfg.relay)
        since = 0.0 if self.last_exchange is None else t - self.last_exchange
        self.last_exchange = t
        for i, mine in enumerate(self.known):
            mine.maps[i], mine.specs[i] = maps[i], specs[i]
            mine.poses[i], mine.goals[i], mine.statuses[i], mine.heard[i] = poses[i], goals[i], statuses[i], t
            if alive[i] and sum(alive) > 1 and not reached[i].any():
                self.out_of_contact[i] += since
            for j in np.flatnonzero(reached[i]):
                mine.poses[j], mine.goals[j], mine.statuses[j], mine.heard[j] = (
                    poses[j], goals[j], statuses[j], t)
                self.messages += 1
                self.bytes += STATE_BYTES
                if mine.maps[j] is not maps[j]:  # a new publication: each one is a new array
                    mine.maps[j], mine.specs[j] = maps[j], specs[j]
                    self.messages += 1
                    self.bytes += MAP_HEADER_BYTES + maps[j].size
            merged, mine.merged_spec = merge_aligned(mine.maps, mine.specs)
            merged.flags.writeable = False
            mine.merged = merged

    def observe(self, view: TeamView, t: float, me: int) -> Observation:
        """What robot ``me`` knows at ``t`` [s]: its own state now, its teammates' as delivered."""
        mine = self.known[me]
        if mine.merged_spec is None:  # a decision before the first exchange: its own map alone
            own = list(mine.maps)
            own[me] = view.published_maps()[me]
            specs = list(mine.specs)
            specs[me] = view.published_specs()[me]
            merged, mine.merged_spec = merge_aligned(own, specs)
            merged.flags.writeable = False
            mine.merged = merged
        poses, goals, statuses = list(mine.poses), list(mine.goals), list(mine.statuses)
        maps, specs, heard = list(mine.maps), list(mine.specs), list(mine.heard)
        poses[me], goals[me], statuses[me] = view.poses()[me], view.goals()[me], view.statuses()[me]
        maps[me], specs[me], heard[me] = view.published_maps()[me], view.published_specs()[me], t
        return Observation(
            time=t, merged=mine.merged, robot_maps=tuple(maps), poses=tuple(poses),
            goals=tuple(goals), statuses=tuple(statuses), spec=mine.merged_spec,
            map_stamp=view.map_stamp, alive=tuple(view.alive()), robot_specs=tuple(specs), me=me,
            heard=tuple(heard))
