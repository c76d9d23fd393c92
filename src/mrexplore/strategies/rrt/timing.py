"""Start-up and compute time of rrt_exploration's Python nodes, in simulated time.

The original's filter and assigner are Python loops whose work takes real time, and ROS runs on
simulated time, so a slow loop is a slow loop in the simulation too. This module schedules the two
nodes' cycles on the simulated clock (docs/fidelity.md, RRT section, lists every source):

* **filter** (filter.py:186-241): a cycle starting at ``s`` copies the store plus every point that
  arrived before ``s`` (190), runs MeanShift for ``meanshift_s_per_point * n`` seconds, then
  overwrites the store with the centres (199): points that arrive while MeanShift runs are lost.
  The checks take ``filter_s_per_centroid`` per centre; the list is published at the end, and the
  next cycle starts ``max(1 / node_rate, work)`` after ``s`` (``rospy.Rate`` does not sleep after
  an overrun). The filter's loop starts when its first point arrives (filter.py:117-118).
* **assigner** (assigner.py:79-149): a cycle starting at ``s`` reads the latest published list,
  works ``assign_s_base + assign_s_per_centroid * m`` seconds, sends at most one goal, then
  sleeps ``delay_after_assignement``. Its loop starts at the first non-empty list (61-62); the
  tf, action-server and service waits that follow take no simulated time here, since all of
  them are up from the first step of our simulator.

A cycle is carried out at the first strategy step at or after the moment its result exists, with
the maps and poses of that step (at most one step, 0.1 s, later than in the original).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from mrexplore.grid import GridSpec, Point
from mrexplore.strategies.base import Observation
from mrexplore.strategies.rrt.assign import Assigner, window_half_width
from mrexplore.strategies.rrt.filter import FrontierFilter

REF_RESOLUTION = 0.1  # [m] map cell size at which the per-centroid constants were measured


@dataclasses.dataclass(frozen=True)
class ComputeTime:
    """Work-time model of the two Python nodes (constants: see RRTParams).

    Attributes:
        meanshift_s_per_point: [s] sklearn MeanShift per input point.
        filter_s_per_centroid: [s] filter checks per centre at 0.1 m cells.
        assign_s_base: [s] assigner cycle without centroids.
        assign_s_per_centroid: [s] assigner per centroid at 0.1 m cells.
        gain_s_per_cell: [s] informationGain per window cell (scales the two per-centroid costs
            to other resolutions).
        period: [s] ``1 / rate`` of both loops.
        info_radius: [m] gain radius of the assigner (the filter uses half of it).
        float32_resolution: the gain windows' float32 quirk.
    """

    meanshift_s_per_point: float
    filter_s_per_centroid: float
    assign_s_base: float
    assign_s_per_centroid: float
    gain_s_per_cell: float
    period: float
    info_radius: float
    float32_resolution: bool = True

    def _cells(self, radius: float, resolution: float) -> int:
        half = window_half_width(radius, resolution, self.float32_resolution)
        return (2 * half + 1) ** 2

    def _rescaled(self, per_centroid: float, radius: float, resolution: float) -> float:
        """A per-centroid cost measured at 0.1 m cells, moved to ``resolution``."""
        extra = self._cells(radius, resolution) - self._cells(radius, REF_RESOLUTION)
        return per_centroid + self.gain_s_per_cell * extra

    def meanshift_s(self, n_points: int) -> float:
        """[s] MeanShift over ``n_points`` points (nothing for fewer than 2, filter.py:191)."""
        return self.meanshift_s_per_point * n_points if n_points > 1 else 0.0

    def checks_s(self, n_centres: int, resolution: float) -> float:
        """[s] the filter's costmap and gain checks of ``n_centres`` centres."""
        return n_centres * self._rescaled(self.filter_s_per_centroid, 0.5 * self.info_radius,
                                          resolution)

    def assign_s(self, n_centroids: int, resolution: float) -> float:
        """[s] one assigner cycle over ``n_centroids`` centroids."""
        return self.assign_s_base + n_centroids * self._rescaled(
            self.assign_s_per_centroid, self.info_radius, resolution)


class FilterClock:
    """Runs a :class:`FrontierFilter` cycle by cycle on the simulated clock.

    Args:
        frontier_filter: the filter whose store and validity tests are used.
        cost: the work-time model.
    """

    def __init__(self, frontier_filter: FrontierFilter, cost: ComputeTime) -> None:
        self.filter = frontier_filter
        self.cost = cost
        self.next_start: float | None = None
        self.arrived = 0
        self.lost = 0
        self.cycles: list[tuple[float, float, float, int]] = []  # start, MeanShift end, publish, n
        self._times = np.zeros(0)
        self._points = np.zeros((0, 2))
        self._lists: list[tuple[float, np.ndarray]] = []  # (publish time, centres), ascending

    def add(self, points: np.ndarray, times: np.ndarray) -> None:
        """Points (k, 2) [m] that reach the filter at ``times`` (k,) [s], ascending."""
        if len(points):
            self._points = np.concatenate([self._points, np.asarray(points, float).reshape(-1, 2)])
            self._times = np.concatenate([self._times, np.asarray(times, float)])
            self.arrived += len(points)

    def advance(self, time: float, merged: np.ndarray, robot_maps, spec: GridSpec,
                map_stamp: int | None = None) -> None:
        """Carry out every cycle whose MeanShift has ended by ``time`` [s]."""
        if self.next_start is None:
            if not len(self._times):
                return  # busy-waiting for the first point
            self.next_start = float(self._times.min())
        while self.next_start <= time:
            start = self.next_start
            before = self._times <= start
            n = len(self.filter.store) + int(before.sum())
            end = start + self.cost.meanshift_s(n)
            if end > time:
                return  # MeanShift still running: arrivals up to ``end`` are not known yet
            during = ~before & (self._times < end)  # overwritten at filter.py:199
            self.lost += int(during.sum())
            self.filter.add(self._points[before])
            keep = ~(before | during)
            self._points, self._times = self._points[keep], self._times[keep]
            published = self.filter.cycle(merged, robot_maps, spec, map_stamp)
            publish = end + self.cost.checks_s(self.filter.n_centres, spec.resolution)
            self._lists.append((publish, published))
            self.cycles.append((start, end, publish, n))
            self.next_start = start + max(self.cost.period, publish - start)

    def latest(self, time: float) -> np.ndarray | None:
        """The last list published at or before ``time`` [s] (None before the first)."""
        while len(self._lists) > 1 and self._lists[1][0] <= time:
            self._lists.pop(0)
        if self._lists and self._lists[0][0] <= time:
            return self._lists[0][1]
        return None

    def first_list_time(self) -> float | None:
        """Publish time [s] of the oldest kept non-empty list."""
        return next((t for t, c in self._lists if len(c)), None)


class AssignerClock:
    """Runs an :class:`Assigner` cycle by cycle on the simulated clock.

    Args:
        assigner: the auction state.
        cost: the work-time model.
        delay: [s] ``delay_after_assignement``.
    """

    def __init__(self, assigner: Assigner, cost: ComputeTime, delay: float) -> None:
        self.assigner = assigner
        self.cost = cost
        self.delay = delay
        self.next_start: float | None = None

    def advance(self, obs: Observation, filter_clock: FilterClock) -> dict[int, Point]:
        """Goals sent by the cycles that end by ``obs.time``; later goals overwrite earlier."""
        goals: dict[int, Point] = {}
        if self.next_start is None:
            first = filter_clock.first_list_time()
            if first is None or first > obs.time:
                return goals  # assigner.py:61-62 waits for a non-empty list
            self.next_start = first
        while self.next_start <= obs.time:
            start = self.next_start
            centroids = filter_clock.latest(start)
            if centroids is None:
                centroids = np.zeros((0, 2))
            send = start + self.cost.assign_s(len(centroids), obs.spec.resolution)
            if send > obs.time:
                break
            sent = self.assigner.cycle(obs, centroids, send)
            goals.update(sent)
            assigned = len(centroids) > 0
            self.next_start = max(send + (self.delay if assigned else 0.0), start + self.cost.period)
        return goals
