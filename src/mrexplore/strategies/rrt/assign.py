"""The assigner of rrt_exploration (``assigner.py``, ``functions.py``): a sequential greedy auction.

Each cycle ranks every (robot, frontier) pair by

    revenue = info_multiplier * gain - ||position - frontier||

where gain is the unknown area [m^2] within ``info_radius`` of the frontier (no line of sight;
cells counted by their lower-left corner), minus a discount around every robot's last assigned
point, doubled (``hysteresis_gain``) within ``hysteresis_radius`` of the robot. The single best
pair wins, and the assigner then sleeps ``delay_after_assignement`` seconds. A robot is busy only
while its goal is ACTIVE. When all robots are busy they are re-auctioned among themselves, with the
undiscounted gain near each robot's own assigned point.

Quirks kept on purpose (reference notes, sections 1.7 and 4):

* the discount subtracts 1 per cell (``discount_unit="cell"``), not a cell's area;
* assigned points are never cleared, so a robot's reached or aborted goal keeps discounting;
* start-up sends every robot a goal at its own position once the first filtered list arrives.
"""

from __future__ import annotations

import math

import numpy as np

from mrexplore import _rrt
from mrexplore.grid import GridSpec, Point
from mrexplore.strategies.base import GoalStatus, Observation

_TIME_EPS = 1e-6  # [s] simulated clock noise when comparing against the cool-down end


def window_half_width(radius: float, resolution: float, float32_resolution: bool = True) -> int:
    """``R = int(r / res)``: half width of the square window the original visits [cells].

    ROS publishes ``MapMetaData.resolution`` as float32, so the Python nodes divide by
    ``float32(0.1) = 0.1000000015`` and get ``int(9.99999985) = 9`` for r = 1 m, not 10. The
    switch keeps that quirk (the window then misses the cells exactly R+1 away).

    Examples:
        >>> window_half_width(1.0, 0.1, float32_resolution=False)
        10
        >>> window_half_width(1.0, 0.1)
        9
    """
    res = float(np.float32(resolution)) if float32_resolution else float(resolution)
    return int(radius / res)


def information_gain(grid: np.ndarray, spec: GridSpec, points, radius: float,
                     float32_resolution: bool = True) -> np.ndarray:
    """``informationGain``: unknown area within ``radius`` of each point [m^2].

    The window is ``(2R+1)^2`` cells around the point's cell (``R`` from
    :func:`window_half_width`), clipped to the grid; an unknown cell counts when its lower-left
    corner ``(ox + col*res, oy + row*res)`` lies within ``radius``. No line of sight.

    Args:
        grid: (rows, cols) int8 map (-1 unknown).
        spec: geometry of ``grid``.
        points: (k, 2) points [m].
        radius: [m].
        float32_resolution: keep the ROS float32 window quirk.

    Returns:
        (k,) float64 gains [m^2].
    """
    pts = np.ascontiguousarray(np.asarray(points, dtype=float).reshape(-1, 2))
    half = window_half_width(radius, spec.resolution, float32_resolution)
    cells = np.ascontiguousarray(grid, dtype=np.int8)
    counts = _rrt.gain_counts(cells, spec.origin_x, spec.origin_y, spec.resolution, pts,
                              float(radius), half)
    return counts * spec.resolution**2


def discount(grid: np.ndarray, spec: GridSpec, assigned_point, centroids, gains, radius: float,
             unit: str = "cell", float32_resolution: bool = True) -> np.ndarray:
    """``discount``: lower the gains near one robot's assigned point.

    For each unknown cell within ``radius`` (by corner) of ``assigned_point`` and of centroid j,
    subtract one unit from ``gains[j]``: 1 for ``unit="cell"`` (the original, a count subtracted
    from an area), ``res^2`` for ``unit="area"`` (the author's stated intention).

    Args:
        grid: (rows, cols) int8 map.
        spec: geometry of ``grid``.
        assigned_point: (2,) [m].
        centroids: (k, 2) [m].
        gains: (k,) gains [m^2] before this robot's discount.
        radius: [m].
        unit: ``"cell"`` or ``"area"``.
        float32_resolution: keep the ROS float32 window quirk.

    Returns:
        (k,) float64 discounted gains (a new array).
    """
    pts = np.ascontiguousarray(np.asarray(centroids, dtype=float).reshape(-1, 2))
    half = window_half_width(radius, spec.resolution, float32_resolution)
    cells = np.ascontiguousarray(grid, dtype=np.int8)
    anchor = np.ascontiguousarray(assigned_point, dtype=float)
    counts = _rrt.discount_counts(cells, spec.origin_x, spec.origin_y, spec.resolution, anchor,
                                  pts, float(radius), half)
    step = 1.0 if unit == "cell" else spec.resolution**2
    return np.asarray(gains, dtype=float) - counts * step


def revenues(positions, centroids, gains, info_multiplier: float, hysteresis_radius: float,
             hysteresis_gain: float, assigned=None, raw_gains=None) -> np.ndarray:
    """Revenue of every (robot, centroid) pair.

    ``gain = gains[j]``, times ``hysteresis_gain`` when the robot is within
    ``hysteresis_radius`` (<=) of the centroid; in the all-busy branch (``assigned`` and
    ``raw_gains`` given) a centroid closer than ``hysteresis_radius`` (<) to the robot's own
    assigned point takes ``raw_gains[j] * hysteresis_gain`` instead. Revenue is
    ``info_multiplier * gain - distance``.

    Args:
        positions: (m, 2) robot positions [m].
        centroids: (k, 2) [m].
        gains: (k,) discounted gains [m^2].
        info_multiplier: [1/m] weight of the gain against the distance.
        hysteresis_radius: [m].
        hysteresis_gain: [-].
        assigned: (m, 2) assigned points of the robots, for the all-busy branch.
        raw_gains: (k,) undiscounted gains, for the all-busy branch.

    Returns:
        (m, k) float64 revenues, rows in the order of ``positions``.
    """
    pos = np.asarray(positions, dtype=float).reshape(-1, 2)
    cen = np.asarray(centroids, dtype=float).reshape(-1, 2)
    cost = np.sqrt((pos[:, None, 0] - cen[None, :, 0]) ** 2
                   + (pos[:, None, 1] - cen[None, :, 1]) ** 2)
    gain = np.broadcast_to(np.asarray(gains, dtype=float), cost.shape)
    gain = np.where(cost <= hysteresis_radius, gain * hysteresis_gain, gain)
    if assigned is not None:
        asg = np.asarray(assigned, dtype=float).reshape(-1, 2)
        to_own = np.sqrt((cen[None, :, 0] - asg[:, None, 0]) ** 2
                         + (cen[None, :, 1] - asg[:, None, 1]) ** 2)
        raw = np.broadcast_to(np.asarray(raw_gains, dtype=float) * hysteresis_gain, cost.shape)
        gain = np.where(to_own < hysteresis_radius, raw, gain)
    return gain * info_multiplier - cost


class Assigner:
    """The assigner node's state: assigned points, start-up and the cool-down after a goal.

    Args:
        n_robots: team size.
        info_radius: [m] gain and discount radius.
        info_multiplier: [1/m].
        hysteresis_radius: [m].
        hysteresis_gain: [-].
        delay: [s] simulated sleep after each assignment (``delay_after_assignement``).
        discount_unit: ``"cell"`` or ``"area"``.
        float32_resolution: keep the ROS float32 window quirk.
    """

    def __init__(self, n_robots: int, info_radius: float, info_multiplier: float,
                 hysteresis_radius: float, hysteresis_gain: float, delay: float,
                 discount_unit: str = "cell", float32_resolution: bool = True) -> None:
        self.n_robots = n_robots
        self.info_radius = info_radius
        self.info_multiplier = info_multiplier
        self.hysteresis_radius = hysteresis_radius
        self.hysteresis_gain = hysteresis_gain
        self.delay = delay
        self.discount_unit = discount_unit
        self.float32_resolution = float32_resolution
        self.assigned = np.zeros((n_robots, 2))
        self.started = False
        self.next_time = -math.inf
        self.history: list[tuple[float, int, float, float, float]] = []  # t, robot, x, y, revenue

    def tick(self, obs: Observation, centroids: np.ndarray) -> dict[int, Point]:
        """One assigner loop at ``obs.time`` that keeps the cool-down itself (no compute time)."""
        if self.started and (obs.time + _TIME_EPS < self.next_time or len(centroids) == 0):
            return {}
        goals = self.cycle(obs, centroids, obs.time)
        if len(centroids):
            self.next_time = obs.time + self.delay
        return goals

    def cycle(self, obs: Observation, centroids: np.ndarray, now: float) -> dict[int, Point]:
        """One pass of the assigner's loop body at time ``now`` [s]: the goals it sends.

        The first pass with a non-empty list first sends every robot its own position
        (assigner.py:74-75); every pass with centroids then assigns the single best pair.
        """
        goals: dict[int, Point] = {}
        if not self.started:
            if len(centroids) == 0:
                return goals  # still waiting for the first filtered list
            for i, pose in enumerate(obs.poses):
                goals[i] = Point(float(pose.x), float(pose.y))
                self.assigned[i] = (pose.x, pose.y)
            self.started = True
        if len(centroids) == 0:
            return goals
        robot, j, value = self.auction(obs, centroids)
        point = Point(float(centroids[j, 0]), float(centroids[j, 1]))
        goals[robot] = point
        self.assigned[robot] = point
        self.history.append((now, robot, point.x, point.y, value))
        return goals

    def gains(self, obs: Observation, centroids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(raw, discounted)`` gains [m^2] of ``centroids`` on the merged map."""
        raw = information_gain(obs.merged, obs.spec, centroids, self.info_radius,
                               self.float32_resolution)
        busy, free = self.split(obs)
        discounted = raw
        for i in busy + free:  # the original's order: busy robots first
            discounted = discount(obs.merged, obs.spec, self._assigned(obs, i), centroids,
                                  discounted, self.info_radius, self.discount_unit,
                                  self.float32_resolution)
        return raw, discounted

    def _assigned(self, obs: Observation, i: int) -> np.ndarray:
        """Where robot ``i`` was sent. This copy's record, except for a teammate under limited
        communication (``obs.me``): only robot ``me``'s goals are sent from this copy, so a
        teammate's is its goal as last heard (its position as heard when it has none)."""
        if obs.me is None or i == obs.me:
            return self.assigned[i]
        goal = obs.goals[i]
        return np.array((goal.x, goal.y) if goal is not None else (obs.poses[i].x, obs.poses[i].y))

    def split(self, obs: Observation) -> tuple[list[int], list[int]]:
        """``(busy, available)`` robot indices: busy if and only if the goal is ACTIVE."""
        busy = [i for i, s in enumerate(obs.statuses) if s == GoalStatus.ACTIVE]
        free = [i for i, s in enumerate(obs.statuses) if s != GoalStatus.ACTIVE]
        return busy, free

    def auction(self, obs: Observation, centroids: np.ndarray) -> tuple[int, int, float]:
        """The winning ``(robot, centroid index, revenue)``: the first maximum of the records."""
        raw, discounted = self.gains(obs, centroids)
        busy, free = self.split(obs)
        bidders = free if free else busy
        if obs.me is not None:
            # robot me's own copy (limited communication): only its own goal is used, so only
            # it bids; were teammates to win, no copy would ever send its own robot anywhere
            bidders = [obs.me]
        positions = np.array([(obs.poses[i].x, obs.poses[i].y) for i in bidders])
        extra = {} if free else {"assigned": self.assigned[bidders], "raw_gains": raw}
        table = revenues(positions, centroids, discounted, self.info_multiplier,
                         self.hysteresis_radius, self.hysteresis_gain, **extra)
        flat = int(np.argmax(table))  # row-major first maximum = the original's list order
        row, j = divmod(flat, table.shape[1])
        return bidders[row], j, float(table[row, j])
