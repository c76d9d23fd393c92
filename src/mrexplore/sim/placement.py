"""Merging without known starts: a placement model that places each robot's map on the team's
map from the maps themselves, and decides what each robot knows.

Off by default (``merge.known_starts`` true: the start transforms are known, the thesis' set-up);
``merge.known_starts=false`` turns it on. The rules (``docs/conditions.md`` states them for users):

* **Frames.** Robot ``i`` maps in its own frame, the pose ``F_i`` it started from (its settled
  start pose, world frame). The simulator still holds every map in the world frame (mapping is
  unchanged); the estimator never sees that: robot ``i``'s map is handed to it *in its own frame*
  (the world-held map resampled through ``F_i^-1``, nearest neighbour, unknown beyond it).
  Robot 0's frame is the team's reference: robot 0 is placed at t = 0, exactly.
* **Estimation**, every ``1 / merge.estimation_hz`` [s] (map_merge's ``estimation_rate``): each
  robot ``i != 0`` in index order, placed or not, is matched (:func:`mrexplore.robot.align.estimate`)
  against the reference-frame merge of robot 0's map and every other robot placed so far. A
  confident estimate ``T`` (robot ``i``'s frame in robot 0's) places the robot, or replaces its
  placement; a refused one keeps the last placement. map_merge instead recomputes every transform
  at each estimation and drops the maps outside the biggest matched component
  (``leaveBiggestComponent``), so a robot it placed once can fall out again; here a robot stays
  placed once placed, and pairs are matched to the growing team map one at a time.
* **Placement error.** From ``T`` and the true frames: the estimated frame ``F_i' = F_0 ⊕ T`` and
  the error transform ``E_i = F_i' ⊕ F_i^-1`` (world -> world; the identity for a perfect
  estimate): a point the robot mapped at ``p`` (world) is where the team puts it, ``E_i(p)``.
  The transform error is ``F_i'`` against ``F_i`` (translation [m] and heading [deg] of the
  robot's map frame origin, its start pose). A placement with more than 0.5 m or 5 deg is a
  *wrong merge*.
* **Knowledge.** The team map (refreshed at every merge, ``sim.merge_hz``, with the placements of
  the last estimation) is robot 0's map and every placed robot's map warped by its ``E_i``
  (nearest neighbour), merged by the cell-wise maximum (thesis 4.4). A placed robot knows the
  team map, and of each placed robot (itself included) its warped map, its pose ``E_j(pose_j)``,
  its goal ``E_j(goal_j)`` and status. An unplaced robot knows its own map, pose, goal and
  status, in its own frame (held in the world frame, as mapping holds it). Communication is not
  limited, so every robot hears every teammate's pose, goal and status; of a robot it cannot
  place with itself (for a placed robot: the unplaced ones; for an unplaced one: all others) it
  cannot use the map, and it reads the pose and goal, which that robot reports in its own
  working frame, as if they were in its own (:meth:`PlacementModel.misread`): right when the
  two frames happen to agree, wrong by the frames' offset otherwise, as for a node without the
  transform between them. (With the teammates' goals unheard, CFE's staggered start, which
  waits for teammates' goals, would keep unplaced robots waiting for ever.)
* **Goals.** A goal ``g`` that a placed robot ``i``'s strategy instance picks on the team map is
  driven to at ``E_i^-1(g)`` in the world: a wrong placement sends the robot to the wrong place,
  as it would in reality. An unplaced robot's goals are in its own frame, unchanged.

The evaluator is not subject to placement: it measures the team's exploration on the truth with
the true transforms (the experimenter's instrument, as the thesis' performance evaluator), and
the stop rule with it; :meth:`PlacementModel.count` gives the placement metrics.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from mrexplore.config import MergeConfig
from mrexplore.evaluation.record import PlacementCount
from mrexplore.grid import UNKNOWN, GridSpec, Point, Pose
from mrexplore.robot import frames
from mrexplore.robot.align import estimate
from mrexplore.robot.merge import merge_aligned, merge_maps
from mrexplore.sim.observe import TeamView
from mrexplore.strategies.base import Observation

IDENTITY = frames.IDENTITY
WRONG_M = 0.5  # [m] a placement farther off than this is a wrong merge (issue 14)
WRONG_DEG = 5.0  # [deg] likewise for the heading
_SNAP = 1e-6  # [cells]


def warped_spec(spec: GridSpec, transform: Pose, lattice: tuple[float, float] = (0.0, 0.0)) -> GridSpec:
    """The smallest grid on the lattice through ``lattice`` (x, y) [m] with ``spec``'s resolution
    that covers ``spec``'s extent moved by ``transform``."""
    x0, x1, y0, y1 = spec.bounds
    xs, ys = frames.apply(transform, np.array([x0, x1, x0, x1]), np.array([y0, y0, y1, y1]))
    r, (lx, ly) = spec.resolution, lattice
    # a corner within _SNAP cells of a lattice line is on it (a quarter turn's cos is 6e-17)
    c0, c1 = math.floor((xs.min() - lx) / r + _SNAP), math.ceil((xs.max() - lx) / r - _SNAP)
    r0, r1 = math.floor((ys.min() - ly) / r + _SNAP), math.ceil((ys.max() - ly) / r - _SNAP)
    return GridSpec(rows=max(r1 - r0, 1), cols=max(c1 - c0, 1), resolution=r,
                    origin_x=lx + c0 * r, origin_y=ly + r0 * r)


def warp(grid: np.ndarray, spec: GridSpec, transform: Pose,
         lattice: tuple[float, float] = (0.0, 0.0)) -> tuple[np.ndarray, GridSpec]:
    """``grid`` (of ``spec``) moved by ``transform``: each cell of the covering grid on ``lattice``
    (:func:`warped_spec`) takes the value of the cell under its centre (nearest neighbour),
    unknown beyond ``grid``. The identity on the same lattice returns ``grid`` itself."""
    if transform == IDENTITY and _on_lattice(spec, lattice):
        return grid, spec
    out = warped_spec(spec, transform, lattice)
    return merge_maps([grid], [spec], [transform], out), out


def _on_lattice(spec: GridSpec, lattice: tuple[float, float]) -> bool:
    r = spec.resolution
    return all(abs(v / r - round(v / r)) < _SNAP for v in (spec.origin_x - lattice[0],
                                                          spec.origin_y - lattice[1]))


def wrong(error_m: float, error_deg: float) -> bool:
    """Whether a placement with this error is a wrong merge."""
    return error_m > WRONG_M or error_deg > WRONG_DEG


class PlacementModel:
    """Placements and per-robot knowledge without known starts (rules: the module docstring).

    Args:
        cfg: the ``merge`` section (the estimator's settings).
        map_frames: the true pose of each robot's own map frame in the world (its start pose).
        initial_specs: each robot map's initial extent (what a teammate not placed shows).
        view: the simulator, for the start poses and statuses.
        lattice: (x, y) [m] of a corner of the world grid's lattice, which the team map keeps.
    """

    def __init__(self, cfg: MergeConfig, map_frames: Sequence[Pose], initial_specs: Sequence[GridSpec],
                 view: TeamView, lattice: tuple[float, float]):
        self.cfg = cfg
        self.frames = list(map_frames)
        self.lattice = lattice
        n = len(self.frames)
        self.start_poses = list(view.poses())
        self.start_statuses = list(view.statuses())
        self.blank = [(np.full(s.shape, UNKNOWN, dtype=np.int8), s) for s in initial_specs]
        # E_i (world -> world) of each placed robot, None while it is not placed
        self.transforms: list[Pose | None] = [IDENTITY] + [None] * (n - 1)
        self.placed_at: list[float | None] = [0.0] + [None] * (n - 1)
        self.error: list[tuple[float, float] | None] = [(0.0, 0.0)] + [None] * (n - 1)
        self.max_error: list[tuple[float, float] | None] = list(self.error)
        self.placements = 0  # confident estimates taken (first placements and replacements)
        self.wrong_merges = 0
        self.team = np.zeros((0, 0), dtype=np.int8)
        self.team_spec = initial_specs[0]
        self.warped: list[tuple[np.ndarray, GridSpec] | None] = [None] * n
        self.merge(view)

    # -- estimation -------------------------------------------------------------------------
    def estimate(self, view: TeamView, t: float) -> None:
        """One estimation at ``t`` [s] (map_merge's poseEstimation), then the team map anew."""
        maps, specs = list(view.published_maps()), list(view.published_specs())
        to_reference = frames.inverse(self.frames[0])  # world -> robot 0's frame
        for i in range(1, len(self.frames)):
            others = [j for j, e in enumerate(self.transforms) if e is not None and j != i]
            parts = [warp(maps[j], specs[j], frames.compose(to_reference, self.transforms[j]))  # type: ignore[arg-type]
                     for j in others]
            reference, reference_spec = merge_aligned([g for g, _ in parts], [s for _, s in parts])
            own, own_spec = warp(maps[i], specs[i], frames.inverse(self.frames[i]))
            found = estimate(reference, reference_spec, own, own_spec, self.cfg)
            if found is not None:
                self._place(i, found.transform, t)
        self.merge(view)

    def _place(self, i: int, transform: Pose, t: float) -> None:
        """Robot ``i`` placed by ``transform`` (its frame in robot 0's frame) at ``t`` [s]."""
        estimated = frames.compose(self.frames[0], transform)
        self.transforms[i] = frames.compose(estimated, frames.inverse(self.frames[i]))
        dxy, dyaw = frames.error(estimated, self.frames[i])
        error = (dxy, math.degrees(dyaw))
        if self.placed_at[i] is None:
            self.placed_at[i] = t
        self.error[i] = error
        worst = self.max_error[i]
        self.max_error[i] = error if worst is None else (max(worst[0], error[0]), max(worst[1], error[1]))
        self.placements += 1
        self.wrong_merges += wrong(*error)

    # -- the team map and what each robot knows ----------------------------------------------
    def merge(self, view: TeamView) -> None:
        """The team map from the maps as received and the current placements (map_merge's
        mapMerging), in the world frame as the team places it (robot 0's map as held)."""
        maps, specs = list(view.published_maps()), list(view.published_specs())
        self.warped = [None if e is None else warp(maps[j], specs[j], e, self.lattice)
                       for j, e in enumerate(self.transforms)]
        placed = [w for w in self.warped if w is not None]
        team, self.team_spec = merge_aligned([g for g, _ in placed], [s for _, s in placed])
        team.flags.writeable = False
        self.team = team

    def placed(self, i: int) -> bool:
        return self.transforms[i] is not None

    def to_world(self, i: int, goal: Point) -> Point:
        """Where robot ``i`` drives for a goal its strategy picked: ``E_i^-1(goal)`` when it is
        placed (the goal is on the team map), the goal itself when not (its own frame)."""
        e = self.transforms[i]
        if e is None or e == IDENTITY:
            return goal
        x, y = frames.apply(frames.inverse(e), goal[0], goal[1])
        return Point(float(x), float(y))

    def misread(self, me: int, j: int) -> Pose:
        """Where robot ``me`` puts what robot ``j`` reports (world -> world), when it cannot
        place ``j`` with itself: ``j`` reports its pose and goal in its working frame (the
        team's, robot 0's, once placed; else its own), and ``me``, knowing no transform between
        the two, reads them as if in its own working frame."""
        def working(k: int) -> Pose:
            return self.frames[0] if self.placed(k) else self.frames[k]

        e = self.transforms[j]
        reported = IDENTITY if e is None else e  # the team puts j's world-held pose at E_j
        return frames.compose(frames.compose(working(me), frames.inverse(working(j))), reported)

    def observe(self, view: TeamView, t: float, me: int) -> Observation:
        """What robot ``me`` knows at ``t`` [s] (the rules: the module docstring)."""
        maps, specs = list(view.published_maps()), list(view.published_specs())
        poses, goals, statuses = list(view.poses()), list(view.goals()), list(view.statuses())
        alive = tuple(view.alive())
        me_placed = self.placed(me)
        known: list[tuple] = []  # (map, spec, pose, goal, status, heard) of each robot
        unseen: list[tuple[np.ndarray, GridSpec]] = []
        for j, (e, warped) in enumerate(zip(self.transforms, self.warped, strict=True)):
            if j == me and not me_placed:  # its own frame
                known.append((maps[j], specs[j], poses[j], goals[j], statuses[j], t))
            elif me_placed and e is not None and warped is not None:
                pose, goal = poses[j], goals[j]
                if e != IDENTITY:  # robot 1's frame is the team's: its pose and goal as they are
                    pose = frames.compose(e, pose)
                    if goal is not None:
                        gx, gy = frames.apply(e, goal.x, goal.y)
                        goal = Point(float(gx), float(gy))
                known.append((*warped, pose, goal, statuses[j], t))
            else:  # a robot it cannot place with itself: heard, but read in the wrong frame
                m = self.misread(me, j)
                pose, goal = frames.compose(m, poses[j]), goals[j]
                if goal is not None:
                    gx, gy = frames.apply(m, goal.x, goal.y)
                    goal = Point(float(gx), float(gy))
                extent = warped_spec(specs[j], m, self.lattice)
                blank = np.full(extent.shape, UNKNOWN, dtype=np.int8)
                known.append((blank, extent, pose, goal, statuses[j], t))
                unseen.append((blank, extent))
        out_maps, out_specs, out_poses, out_goals, out_statuses, heard = zip(*known, strict=True)
        # as the radio model's merge: the robots it knows, and unknown extents where it puts the
        # others (so that every pose it is given lies on its merged map)
        base = [(self.team, self.team_spec)] if me_placed else [(maps[me], specs[me])]
        if unseen:
            parts = base + unseen
            merged, merged_spec = merge_aligned([g for g, _ in parts], [sp for _, sp in parts])
            merged.flags.writeable = False
        else:
            merged, merged_spec = base[0]
        return Observation(
            time=t, merged=merged, robot_maps=out_maps, poses=out_poses, goals=out_goals,
            statuses=out_statuses, spec=merged_spec, map_stamp=view.map_stamp, alive=alive,
            robot_specs=out_specs, me=me, heard=heard)

    def count(self) -> PlacementCount:
        """The placement metrics' evidence (the team map as the robots have it, at the end)."""
        return PlacementCount(
            placed_at=tuple(self.placed_at), error=tuple(self.error), max_error=tuple(self.max_error),
            placements=self.placements, wrong_merges=self.wrong_merges, team_map=self.team,
            team_spec=self.team_spec)
