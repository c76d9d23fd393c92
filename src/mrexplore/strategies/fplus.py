"""``fplus``: mrexplore's own strategy, a frontier-cluster assignment built against what the
baselines measurably lose time on.

Source: our design (docs/strategies.md, section ``fplus``), built from the pieces of the baselines:
frontier clusters (Yamauchi 1998, :mod:`mrexplore.robot.frontiers`), path costs and the timed
blacklist of :mod:`mrexplore.strategies.baseline_common`, and the optimal one-to-one assignment of
:mod:`mrexplore.strategies.hungarian` (Kuhn 1955, ``scipy.optimize.linear_sum_assignment``).

What each part answers (the measurements are in docs/strategies.md):

1. **Time, not cells, with a gain.** ``C[robot, cluster] = path [m] / speed - gain_weight *
   min(frontier length [m], gain_cap) - area_weight * unknown area [m^2] within area_radius of
   the goal cell``: a short walk to a long frontier beats a slightly shorter
   walk to a sliver, which is where nearest-frontier strategies pick up crumbs and come back.
2. **One robot per cluster** (the assignment): no bunching while there are as many clusters as
   robots. Robots left over share, but a cluster already taken costs ``spread_penalty`` [s] more
   for each robot on it, so they spread over the taken clusters.
3. **Hysteresis.** The cluster a robot is heading for (its goal within ``keep_radius`` of a cell
   of it) costs ``switch_margin`` [s] less for that robot; when it is assigned again the goal is
   not re-sent. CFE re-selects every few iterations and swaps goals; the margin keeps a robot on
   its way unless another cluster is clearly better.
4. **Re-plan when the frontier goes.** The assignment is solved again whenever the map changes, so
   a goal whose frontier was seen from afar (the 50 m lidar often does that) is replaced at once,
   not driven to until SUCCEEDED.
5. **Optional: no spinning on the spot** (off by default: measured no gain). Frontier cells
   within ``near_radius`` of a robot (the cells behind
   its 180 degree laser, at the start of a run and after each stop) are left out for that robot
   while any other cluster is in reach: turning round to see them costs seconds for a few cells,
   and they are seen on the way past or by a teammate.
6. **A teammate's view is not gained twice.** After a first assignment the robots are taken in
   the order of their assigned costs (cheapest first), and for each every cluster costs
   ``share_weight`` [s/m^2] more per square metre of unknown cells that the square of half side
   ``share_radius`` around its goal cell shares with the squares around the goals of the robots
   before it; then the assignment is solved again. Two robots sent to the two ends of one unseen
   pocket, or down one corridor side by side, see the same cells; the second is sent to another
   region instead (seen on blocks, docs/strategies.md).
7. **Start: the cells behind the laser are left to the others.** On its first leg (until its
   first goal ends or is replaced) a robot leaves out the clusters whose nearest cell is within
   ``start_radius`` [m] of it (path) while it has any other cluster to go to: at the start each
   robot's 180 degree laser leaves the cells behind it unknown, and turning round to each of them
   in turn cost up to 10 s before the first robot left its start.
8. **No unreachable goals twice.** A goal that ended ABORTED is avoided by that robot for
   ``blacklist_time`` [s] around ``blacklist_radius`` [m] (longer than the baselines' 60 s: an
   aborted frontier is usually behind a gap the robot cannot pass).
9. **A view gain, discounted by the time to get there.** A goal cell gains ``view_weight``
   [s/m^2] per square metre (up to ``view_cap``) of unknown cells in its sight (``view_rays``
   rays over the full turn up to ``view_range``, walls stop them, unknown cells do not) and in
   no robot's sight from where it stands (``view_own_rays`` rays up to ``view_own_range``), times
   ``exp(-t / view_tau)`` for a goal ``t`` seconds away: on blocks near the strips at the top and
   the bottom are seen only from the ends of the corridors, which nothing else prefers; without
   the discount the same gain sent the warehouse robots to the far ends of the aisles for views
   a robot in the centre aisle gets on its way (docs/strategies.md, fourth tuning round).
10. **Face what blocks the plans.** A robot whose goals ended ABORTED twice in a row where it
    stands (within 0.3 m) is sent ``unstick_distance`` [m] towards the last of them, when that
    cell is known free: robots left in a room whose door a teammate passed through kept that
    teammate in their costmaps' laser layer, facing away from the door, for the rest of the run.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from mrexplore import _baselines
from mrexplore.grid import FREE, UNKNOWN, Point
from mrexplore.params import param
from mrexplore.strategies.base import GoalStatus, Observation, StrategySpec, TeamInfo
from mrexplore.strategies.baseline_common import (
    NO_PATH,
    BlacklistedAssigner,
    nothing_new,
    point_of_flat,
)
from mrexplore.strategies.hungarian import ClusterCosts, cluster_costs


@dataclasses.dataclass(frozen=True)
class FPlusParams:
    rate_hz: float = param(1.0, "decisions per simulated second [Hz]", gt=0.0)
    speed: float = param(0.3, "travel speed used to turn path length into time [m/s] "
                         "(move_base max_vel_x)", gt=0.0)
    min_cluster: int = param(10, "smallest frontier cluster considered [cells]", ge=1)
    gain_weight: float = param(3.0, "time a metre of frontier is worth [s/m]", ge=0.0)
    gain_cap: float = param(10.0, "frontier length beyond which a cluster gains no more [m]", ge=0.0)
    area_weight: float = param(2.0, "time a square metre of unknown cells within area_radius of "
                               "the goal cell is worth [s/m^2]", ge=0.0)
    area_radius: float = param(2.0, "half side of the square around a goal cell whose unknown cells "
                               "count for area_weight [m]", gt=0.0)
    share_weight: float = param(1.0, "time a square metre of unknown cells that a teammate's goal "
                                "will see is taken off the gain for another robot: the cost of "
                                "unknown cells within share_radius of both goals [s/m^2]",
                                ge=0.0)
    share_radius: float = param(3.0, "half side of the squares around a goal and a teammate's goal "
                                "whose common unknown cells count for share_weight [m]", gt=0.0)
    view_weight: float = param(2.0, "time a square metre of unknown cells in sight of the goal "
                               "cell but of no robot where it stands is worth [s/m^2] (rays over "
                               "the full turn, unknown space taken as open, walls stop them); "
                               "0: off", ge=0.0)
    view_range: float = param(10.0, "how far the rays of view_weight reach from a goal cell [m]",
                              gt=0.0)
    view_cap: float = param(100.0, "unknown area in sight beyond which a goal gains no more "
                            "[m^2]", ge=0.0)
    view_rays: int = param(90, "rays of view_weight over the full turn from a goal cell", ge=1)
    view_tau: float = param(45.0, "the view gain of a goal t seconds away (path / speed) counts "
                            "exp(-t / view_tau) of itself [s]; 0: no decay", ge=0.0)
    view_own_range: float = param(20.0, "how far the robots' own sight reaches, what they would "
                                  "see by turning where they stand and is no gain of going "
                                  "anywhere [m]; 0: view_range", ge=0.0)
    view_own_rays: int = param(360, "rays of the robots' own sight over the full turn; 0: "
                               "view_rays", ge=0)
    switch_margin: float = param(5.0, "a robot's current cluster costs this much less for it [s]",
                                 ge=0.0)
    near_radius: float = param(0.0, "frontier cells this close to a robot are left to the others "
                               "while it has any other cluster to go to [m]", ge=0.0)
    start_radius: float = param(2.0, "on its first leg (until its first goal ends or is "
                                "replaced) a robot leaves to the others the clusters whose "
                                "nearest cell is this close to it (path) while it has any other "
                                "cluster to go to [m]; 0: off", ge=0.0)
    keep_radius: float = param(0.3, "a goal belongs to a cluster with a cell this close [m]", ge=0.0)
    spread_penalty: float = param(20.0, "extra cost per robot already on a cluster, for robots "
                                  "left over [s]", ge=0.0)
    blacklist_time: float = param(300.0, "an aborted goal is avoided this long [s]", ge=0.0)
    blacklist_radius: float = param(0.5, "around an aborted goal [m]", ge=0.0)
    clearance: float = param(0.2, "path cells need this clearance to mapped walls [m]", ge=0.0)
    small_clusters: bool = param(True, "when no cluster of min_cluster cells is left, clusters of "
                                 "any size count (the last fragments of frontier seen past a "
                                 "door or a corner); false: the robots stop there")
    unreachable_fallback: bool = param(True, "a robot with no cluster reachable under these path "
                                       "rules goes to the frontier cell nearest to it in a straight "
                                       "line (navigation plans through unknown space and decides); "
                                       "false: it stays idle")
    unstick_distance: float = param(1.0, "a robot whose goals ended ABORTED twice in a row where it "
                                    "stands is first sent this far towards the last of them, "
                                    "if that cell is known free, to face what blocks its plans "
                                    "(a teammate its laser marked in a door and never looked "
                                    "back at) [m]; 0: off", ge=0.0)


def current_cluster(obs: Observation, i: int, labels: np.ndarray, radius: float) -> int | None:
    """The 0-based cluster robot ``i``'s goal under way belongs to (the label most cells within
    ``radius`` [m] of the goal carry), or None (no goal, goal ended, or its frontier is gone).

    Examples:
        >>> from mrexplore.grid import GridSpec
        >>> spec = GridSpec(rows=1, cols=6, resolution=1.0, origin_x=0.0, origin_y=0.0)
        >>> obs = Observation(0.0, np.zeros((1, 6), np.int8), (), (), (Point(4.5, 0.5),),
        ...                   (GoalStatus.ACTIVE,), spec)
        >>> current_cluster(obs, 0, np.array([[1, 1, 0, 0, 2, 2]]), 0.5)
        1
    """
    goal = obs.goals[i]
    if goal is None or obs.statuses[i] not in (GoalStatus.ACTIVE, GoalStatus.PENDING):
        return None
    spec = obs.spec
    r, c = spec.cell_of(goal.x, goal.y)
    reach = max(1, int(round(radius / spec.resolution)))
    window = labels[max(r - reach, 0):r + reach + 1, max(c - reach, 0):c + reach + 1]
    found = window[window > 0]
    if found.size == 0:
        return None
    return int(np.bincount(found).argmax()) - 1


def time_costs(path_cells: np.ndarray, sizes: np.ndarray, resolution: float, p: FPlusParams
               ) -> np.ndarray:
    """float64 (robots, n) costs [s]: travel time minus the capped frontier gain (``inf`` stays).

    Examples:
        >>> p = FPlusParams(speed=0.5, gain_weight=1.0, gain_cap=2.0)
        >>> time_costs(np.array([[10.0, np.inf]]), np.array([10, 50]), 0.1, p)
        array([[ 1., inf]])
    """
    gain = p.gain_weight * np.minimum(sizes * resolution, p.gain_cap)
    return path_cells * resolution / p.speed - gain[None, :]


def unknown_near(merged: np.ndarray, cells: np.ndarray, half: int) -> np.ndarray:
    """Unknown cells within the square of half side ``half`` [cells] around each flat index of
    ``cells`` (an integral image; -1 entries give 0).

    Examples:
        >>> g = np.array([[-1, -1, 0], [0, 0, 0], [0, 0, -1]], dtype=np.int8)
        >>> unknown_near(g, np.array([[0, 8, -1]]), 1)
        array([[2, 1, 0]])
    """
    rows, cols = merged.shape
    integral = np.zeros((rows + 1, cols + 1), dtype=np.int64)
    integral[1:, 1:] = (merged == UNKNOWN).cumsum(0).cumsum(1)
    r, c = np.divmod(np.maximum(cells, 0), cols)
    r0, r1 = np.clip(r - half, 0, rows), np.clip(r + half + 1, 0, rows)
    c0, c1 = np.clip(c - half, 0, cols), np.clip(c + half + 1, 0, cols)
    count = integral[r1, c1] - integral[r0, c1] - integral[r1, c0] + integral[r0, c0]
    return np.where(cells >= 0, count, 0)


def visible_unknown(merged: np.ndarray, cells: np.ndarray, n_rays: int, reach: float,
                    skip: np.ndarray | None = None) -> np.ndarray:
    """Unknown cells in sight of each flat index of ``cells`` (any shape; -1 entries give 0):
    ``n_rays`` rays from the cell's centre over the full turn, walked cell by cell up to
    ``reach`` [cells], stopped by occupied cells and the grid's edge but not by unknown ones;
    each cell counts once per source, and not where ``skip`` (bool or uint8, the grid's shape)
    is set (compiled: ``_baselines.visible_unknown``; ``skip`` from :func:`visible_mask`).

    Examples:
        >>> g = np.full((1, 7), -1, dtype=np.int8)
        >>> g[0, 3], g[0, 5] = 0, 100
        >>> visible_unknown(g, np.array([3, -1]), 4, 10.0)  # west 0-2, east 4 (5 is a wall)
        array([4, 0])
    """
    flat = np.ascontiguousarray(np.asarray(cells, dtype=np.int64).ravel())
    unique, back = np.unique(flat, return_inverse=True)
    counts = _baselines.visible_unknown(
        np.ascontiguousarray(merged, dtype=np.int8), unique, int(n_rays), float(reach),
        None if skip is None else np.ascontiguousarray(skip, dtype=np.uint8))
    return counts[back].reshape(np.shape(cells))


def visible_mask(merged: np.ndarray, cells: np.ndarray, n_rays: int, reach: float) -> np.ndarray:
    """bool (rows, cols): the unknown cells in sight (as :func:`visible_unknown`) of any of the
    flat indices ``cells`` (-1 entries left out)."""
    flat = np.ascontiguousarray(np.asarray(cells, dtype=np.int64).ravel())
    return _baselines.visible_mask(np.ascontiguousarray(merged, dtype=np.int8), flat, int(n_rays),
                                   float(reach)).astype(bool)


def integral_unknown(merged: np.ndarray) -> np.ndarray:
    """int64 (rows + 1, cols + 1) integral image of the unknown cells: entry ``[r, c]`` counts the
    unknown cells of ``merged[:r, :c]``."""
    rows, cols = merged.shape
    integral = np.zeros((rows + 1, cols + 1), dtype=np.int64)
    integral[1:, 1:] = (merged == UNKNOWN).cumsum(0).cumsum(1)
    return integral


def shared_unknown(merged: np.ndarray, cells: np.ndarray, other: int, half: int) -> np.ndarray:
    """Unknown cells in both the square of half side ``half`` [cells] around each flat index of
    ``cells`` and the one around the flat index ``other`` (0 where either is -1, or the squares
    do not meet).

    Examples:
        >>> g = np.full((1, 6), -1, dtype=np.int8)
        >>> g[0, 2] = 0
        >>> shared_unknown(g, np.array([0, 1, 4, -1]), 3, 1)  # meets cols 2-4 in: -, 2, 3-4, -
        array([0, 0, 2, 0])
    """
    rows, cols = merged.shape
    integral = integral_unknown(merged)
    r, c = np.divmod(np.maximum(cells, 0), cols)
    ro, co = divmod(max(other, 0), cols)
    r0 = np.clip(np.maximum(r, ro) - half, 0, rows)
    r1 = np.clip(np.minimum(r, ro) + half + 1, 0, rows)
    c0 = np.clip(np.maximum(c, co) - half, 0, cols)
    c1 = np.clip(np.minimum(c, co) + half + 1, 0, cols)
    r1, c1 = np.maximum(r1, r0), np.maximum(c1, c0)
    count = integral[r1, c1] - integral[r0, c1] - integral[r1, c0] + integral[r0, c0]
    return np.where((cells >= 0) & (other >= 0), count, 0)


def assign(cost: np.ndarray, spread_penalty: float) -> dict[int, int]:
    """Robot -> cluster: least total cost one-to-one; robots left over take their cheapest cluster
    with ``spread_penalty`` added per robot already on it. ``inf`` entries are never used.

    Examples:
        >>> assign(np.array([[1.0, 2.0], [1.5, 10.0]]), 0.0)
        {0: 1, 1: 0}
        >>> assign(np.array([[1.0, 2.0]] * 4), 5.0)  # the fourth: 2 + 5 < 1 + 2 * 5
        {0: 0, 1: 1, 2: 0, 3: 1}
    """
    from scipy.optimize import linear_sum_assignment  # only the assignment strategies need it

    if cost.size == 0:
        return {}
    finite = np.where(np.isfinite(cost), cost, NO_PATH)
    rows, cols = linear_sum_assignment(finite)
    out = {int(r): int(c) for r, c in zip(rows, cols, strict=True) if np.isfinite(cost[r, c])}
    load = np.bincount(list(out.values()), minlength=cost.shape[1]).astype(float)
    for r in range(cost.shape[0]):
        if r not in out and np.isfinite(cost[r]).any():
            k = int(np.argmin(finite[r] + spread_penalty * load))
            out[r] = k
            load[k] += 1
    return dict(sorted(out.items()))


class FPlus(BlacklistedAssigner):
    """Time-with-gain assignment of robots to frontier clusters, with hysteresis and a blacklist."""

    def decide(self, obs: Observation) -> dict[int, Point | None]:
        assert self.team is not None
        p = self.params
        self.blacklist.update(obs)
        if nothing_new(obs, self.last_stamp):
            return {}  # the last solution stands
        self.last_stamp = obs.map_stamp
        near = dataclasses.replace(self.team, goal_tolerance=max(p.near_radius,
                                                                 self.team.goal_tolerance))
        size = p.min_cluster
        costs = cluster_costs(obs, near, size, p.clearance, self.blacklist)
        if costs.cost.shape[1] == 0 and p.small_clusters and size > 1:
            size = 1  # only fragments are left: they are all that is left to see
            costs = cluster_costs(obs, near, size, p.clearance, self.blacklist)
        if not np.isfinite(costs.cost).any():  # only the cells beside the robots are left
            costs = cluster_costs(obs, self.team, size, p.clearance, self.blacklist)
        sizes = np.bincount(costs.labels.ravel(), minlength=costs.cost.shape[1] + 1)[1:]
        res = obs.spec.resolution
        cost = time_costs(costs.cost, sizes, res, p)
        if p.start_radius > 0:
            self._end_first_legs(obs)
            beside = (costs.cost * res <= p.start_radius) & self.starting[:, None]
            others = (np.isfinite(costs.cost) & ~beside).any(axis=1)
            cost[beside & others[:, None]] = np.inf
        if p.area_weight > 0:
            half = int(round(p.area_radius / res))
            cost -= p.area_weight * unknown_near(obs.merged, costs.cell, half) * res * res
        if p.view_weight > 0:
            # what a robot would see by turning where it stands is no gain of going anywhere
            here = [obs.spec.cell_of(pose.x, pose.y) for pose in obs.poses]
            flat = np.array([r * obs.spec.cols + c if obs.spec.contains_cell(r, c) else -1
                             for r, c in here], dtype=np.int64)
            reach = p.view_range / res
            own = (p.view_own_range or p.view_range) / res
            skip = visible_mask(obs.merged, flat, p.view_own_rays or p.view_rays, own)
            seen = visible_unknown(obs.merged, costs.cell, p.view_rays, reach, skip)
            gained = p.view_weight * np.minimum(seen * res * res, p.view_cap)
            if p.view_tau > 0:  # a view far away is worth less: others may see it first
                with np.errstate(invalid="ignore"):
                    gained = gained * np.exp(-(costs.cost * res / p.speed) / p.view_tau)
                gained[~np.isfinite(costs.cost)] = 0.0
            cost -= gained
        heading = {i: current_cluster(obs, i, costs.labels, p.keep_radius)
                   for i in range(self.team.n_robots)}
        for i, k in heading.items():
            if k is not None and np.isfinite(cost[i, k]):
                cost[i, k] -= p.switch_margin
        assignment = assign(cost, p.spread_penalty)
        if p.share_weight > 0 and len(assignment) > 1:
            cost = cost + p.share_weight * res * res * self._shared(obs, costs, assignment,
                                                                    heading, cost)
            assignment = assign(cost, p.spread_penalty)
        goals: dict[int, Point | None] = {}
        for i in range(self.team.n_robots):
            if not obs.is_alive(i):
                continue
            if i not in assignment and p.unreachable_fallback and not np.isfinite(cost[i]).any():
                fallback = self._nearest_frontier(obs, i, costs.labels)
                if fallback is not None:
                    if obs.goals[i] is None or obs.statuses[i] not in (GoalStatus.ACTIVE,
                                                                        GoalStatus.PENDING):
                        goals[i] = fallback  # one under way is kept: no restart every decision
                    continue
            if i not in assignment:
                if obs.goals[i] is not None:
                    goals[i] = None
                continue
            if assignment[i] == heading[i]:
                continue  # still on its way to the same cluster: do not restart navigation
            goals[i] = point_of_flat(obs.spec, int(costs.cell[i, assignment[i]]))
        if p.unstick_distance > 0:
            goals.update(self._unstick(obs))
        sent = {i: g for i, g in goals.items() if g != obs.goals[i]}
        for i, g in sent.items():
            if self.first_goal[i] is None and g is not None:
                self.first_goal[i] = g
        return sent

    def reset(self, team: TeamInfo, rng: np.random.Generator) -> None:
        super().reset(team, rng)
        self.first_goal: list[Point | None] = [None] * team.n_robots
        self.starting = np.ones(team.n_robots, dtype=bool)
        # per robot: the last aborted goal counted, where the robot stood, how many in a row
        self.aborts: list[tuple[Point, float, float, int] | None] = [None] * team.n_robots
        self.unsticking: list[Point | None] = [None] * team.n_robots

    def _unstick(self, obs: Observation) -> dict[int, Point]:
        """Robots whose last two goals ended ABORTED within 0.3 m of where they stand, each sent
        ``unstick_distance`` towards the last aborted goal when that cell of the merged map is
        free. Measured need: on generated buildings two robots left behind in the start room
        had every goal ABORTED for the rest of the run, 4 m apart, facing away from the door
        the first robot had left through: their global costmaps' laser layer still held that
        robot in the door, and a 180 degree laser clears only what it faces
        (docs/strategies.md)."""
        out: dict[int, Point] = {}
        spec, reach = obs.spec, self.params.unstick_distance
        for i, status in enumerate(obs.statuses):
            pose, goal = obs.poses[i], obs.goals[i]
            if self.unsticking[i] is not None and (goal != self.unsticking[i] or status not in (
                    GoalStatus.ACTIVE, GoalStatus.PENDING)):
                self.unsticking[i] = None  # done (or replaced): the assignment goes on
                self.aborts[i] = None
            if status != GoalStatus.ABORTED or goal is None or not obs.is_alive(i):
                continue
            last = self.aborts[i]
            if last is not None and last[0] == goal:
                continue  # this abort is counted already
            here = last is not None and math.hypot(pose.x - last[1], pose.y - last[2]) <= 0.3
            count = last[3] + 1 if here and last is not None else 1
            self.aborts[i] = (goal, pose.x, pose.y, count)
            if count < 2:
                continue
            d = math.hypot(goal.x - pose.x, goal.y - pose.y)
            if d <= 1e-9:
                continue
            step = min(reach, d)
            x, y = pose.x + step * (goal.x - pose.x) / d, pose.y + step * (goal.y - pose.y) / d
            r, c = spec.cell_of(x, y)
            if spec.contains_cell(r, c) and obs.merged[r, c] == FREE:
                out[i] = Point(*spec.point_of(r, c))
                self.unsticking[i] = out[i]
        return out

    def _end_first_legs(self, obs: Observation) -> None:
        """A robot's first leg ends when its first goal is no longer the one under way."""
        for i, first in enumerate(self.first_goal):
            if first is not None and (obs.goals[i] != first or obs.statuses[i] not in (
                    GoalStatus.ACTIVE, GoalStatus.PENDING)):
                self.starting[i] = False

    def _shared(self, obs: Observation, costs: ClusterCosts, assignment: dict[int, int],
                heading: dict[int, int | None], cost: np.ndarray) -> np.ndarray:
        """int64 (robots, n): for each robot and cluster, the unknown cells its goal cell shares
        (squares of half side ``share_radius``) with the goals of the teammates that come before
        it, in the order of their costs in ``assignment`` (cheapest first: the robot that gains
        most keeps its claim, the next avoids what it will see, and so on; no pair discounts each
        other, which would let both leave the region)."""
        assert self.team is not None
        spec, p = obs.spec, self.params
        half = int(round(p.share_radius / spec.resolution))
        order = sorted(assignment, key=lambda j: cost[j, assignment[j]])
        shared = np.zeros(cost.shape, dtype=np.int64)
        for rank, i in enumerate(order):
            for j in order[:rank]:
                goal = obs.goals[j]
                if assignment[j] == heading[j] and goal is not None:  # its goal under way is kept
                    r, c = spec.cell_of(goal.x, goal.y)
                    other = int(r) * spec.cols + int(c)
                else:
                    other = int(costs.cell[j, assignment[j]])
                shared[i] += shared_unknown(obs.merged, costs.cell[i], other, half)
        return shared

    def _nearest_frontier(self, obs: Observation, i: int, labels: np.ndarray) -> Point | None:
        """The frontier cell nearest to robot ``i`` in a straight line, outside its blacklist and
        its goal tolerance; None when there is none. Measured need: on a generated building a
        narrow door with teammates mapped beside it left two robots with no path under the
        clearance rule, and they idled for the rest of the run (docs/strategies.md)."""
        assert self.team is not None
        spec, pose = obs.spec, obs.poses[i]
        usable = self.blacklist.mask_out(i, spec, labels)
        rows, cols = np.nonzero(usable)
        if len(rows) == 0:
            return None
        xs, ys = spec.point_of(rows, cols)
        d = np.hypot(xs - pose.x, ys - pose.y)
        d[d <= self.team.goal_tolerance] = np.inf  # counted as reached before it is seen
        k = int(np.argmin(d))
        return None if not np.isfinite(d[k]) else Point(float(xs[k]), float(ys[k]))


SPEC = StrategySpec(
    "fplus", "ours: robots assigned to frontier clusters by travel time minus frontier gain, "
    "with hysteresis, spreading and an aborted-goal blacklist", FPlusParams, FPlus,
    source="mrexplore (docs/strategies.md, fplus); Yamauchi 1998 frontiers; Kuhn 1955 assignment "
    "(scipy.optimize.linear_sum_assignment)")
