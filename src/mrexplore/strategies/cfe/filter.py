"""CFE filter: gradient walk, ``exclude``, and metric clustering of centroids (thesis 4.2).

As the seed's ``assigner.cpp`` really behaves (``reference/cfe_as_implemented.md`` 4.3):

1. Every detector's centroid list is gathered (identical points collapse later, in step 3).
2. Each centroid is checked against each robot's own published map in turn, on that map's own
   geometry (its gmapping extent and origin), when its cell lies in that map (a centroid outside
   a robot's map passes that robot's check, as the original's ``inMap`` test):

   * **Gradient walk** (``isFrontier``): step ``walk_steps`` cells forward along the centroid's
     gradient, then ``walk_steps`` back from the start. A visited cell with a Sobel magnitude above
     ``upper_thres`` (obstacle near) drops the centroid. Otherwise the cell tested next is moved by
     ``trunc(-best * cos)``, ``trunc(-best * sin)``, where ``best`` is the last step (1..walk_steps,
     of either leg) at which the magnitude rose above the previous step's: the original always
     applies that shift with the backward sign. The shift only moves the cell tested by
     ``exclude``; the published centroid keeps its position.
   * **exclude**: a map-border cell is kept; a magnitude above ``upper_thres`` is dropped; a
     magnitude of at least ``frontier_thres`` is kept (still a frontier: the original hard-codes 4,
     the default here); otherwise the centroid survives only if more than ``unknown_thres`` of its
     8 neighbours are unknown. With ``unknown_thres`` or fewer, that robot has explored it.

3. The survivors, keyed and sorted by ``(x, y)`` (duplicates collapse), are clustered: two
   centroids link when they are within ``cluster_rad_m`` metres and their gradient angles differ
   by at most ``cluster_grad`` radians (a plain difference, no wrap-around). Linking is transitive,
   with the same pop-the-last-pushed search quirk as the detector. A merged centroid is the plain
   mean of position, ig and grad of its members.

The caller keeps the last non-empty result (the assigner publishes only non-empty lists).
Off-grid neighbours count as unknown (see :mod:`mrexplore.strategies.cfe.detect`).

A centroid the detector pushed past a building's outer wall lies, on gmapping's maps, in unknown
cells a few cells beyond the wall and inside the robot maps (they reach 10 m or more past every
wall seen): the walk's legs cross the wall's Sobel band (above ``upper_thres``) and drop it, as
in the original. (On maps that end at the outer wall such a centroid would lie off every map,
pass the filter, and be projected by the allocator onto the border, into the wall.)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from mrexplore import _kernels
from mrexplore.grid import GridSpec
from mrexplore.strategies.cfe.detect import Centroid


class FilterResult(NamedTuple):
    """Output of one filter pass.

    Attributes:
        survivors: centroids that passed every robot map's checks, in input order.
        dropped: ``(centroid, robot index, reason)`` with reason ``"walk"`` or ``"exclude"``.
        merged: the metrically clustered survivors (what the assigner publishes).
    """

    survivors: list[Centroid]
    dropped: list[tuple[Centroid, int, str]]
    merged: list[Centroid]


def gradient_walk(
    magnitude: np.ndarray, row: int, col: int, angle: float, walk_steps: int, upper_thres: float
) -> tuple[int, int] | None:
    """The original's ``isFrontier`` walk from ``(row, col)`` along ``angle``.

    The rule as written; :func:`check_against_maps` runs it, with :func:`excluded`, compiled
    (``_kernels.cfe_check``, held equal to these two by ``tests/strategies/test_cfe_compiled.py``).

    Args:
        magnitude: float (rows, cols) Sobel magnitude of the robot's map.
        row, col: the centroid's cell (inside the map).
        angle: the centroid's gradient angle [rad].
        walk_steps: steps of each leg [cells].
        upper_thres: a magnitude above this means an obstacle is near.

    Returns:
        None when an obstacle was met (drop), else the cell that ``exclude`` tests.

    Examples:
        >>> mag = np.zeros((9, 9)); mag[4, 6] = 100.0   # an obstacle two cells east
        >>> gradient_walk(mag, 4, 4, 0.0, 3, 8.0) is None
        True
    """
    rows, cols = magnitude.shape

    def value(r: int, c: int) -> float:
        # off the map the C++ reads past its array; 0 never counts as a rise
        return float(magnitude[r, c]) if 0 <= r < rows and 0 <= c < cols else 0.0

    dx, dy = math.cos(angle), math.sin(angle)
    raw_x, raw_y = float(col), float(row)
    r, c = row, col
    count, best, sign, flipped, previous = 0, 0, 1, False, 0.0
    while 0 <= r < rows and 0 <= c < cols:
        if value(r, c) > upper_thres:
            return None
        if flipped and count == walk_steps:
            return row + int(sign * best * dy), col + int(sign * best * dx)
        if count == walk_steps:
            flipped, count, sign = True, 0, -1
            raw_x, raw_y = float(col), float(row)
        raw_x += sign * dx
        raw_y += sign * dy
        c, r = int(raw_x), int(raw_y)
        count += 1
        current = value(r, c)
        if current > previous:
            best = count
        previous = current
    return row, col


def excluded(
    magnitude: np.ndarray,
    unknown_count: np.ndarray,
    row: int,
    col: int,
    frontier_thres: float,
    upper_thres: float,
    unknown_thres: int,
) -> bool:
    """The original's ``exclude``: True when this robot's map says the cell is no longer a target.

    Args:
        magnitude: float (rows, cols) Sobel magnitude of the robot's map.
        unknown_count: int (rows, cols) unknown neighbours in that map.
        row, col: the cell to test (may lie on or past the border: then it is kept).
        frontier_thres: magnitude at or above which the cell is still a frontier (kept).
        upper_thres: magnitude above which the cell is next to an obstacle (dropped).
        unknown_thres: keep only with more than this many unknown neighbours.
    """
    rows, cols = magnitude.shape
    if row <= 0 or row >= rows - 1 or col <= 0 or col >= cols - 1:
        return False
    g = magnitude[row, col]
    if g > upper_thres:
        return True
    if g >= frontier_thres:
        return False
    return bool(unknown_count[row, col] <= unknown_thres)


def _specs(spec: GridSpec | Sequence[GridSpec], n: int) -> list[GridSpec]:
    return [spec] * n if isinstance(spec, GridSpec) else list(spec)


def check_against_maps(
    centroids: Sequence[Centroid],
    robot_maps: Sequence[np.ndarray],
    spec: GridSpec | Sequence[GridSpec],
    *,
    walk_steps: int,
    frontier_thres: float,
    upper_thres: float,
    unknown_thres: int,
) -> tuple[list[Centroid], list[tuple[Centroid, int, str]]]:
    """Step 2: check each centroid against each robot map in turn (first rejection drops it).

    Args:
        spec: the geometry of every robot map, or of each in turn.

    Returns:
        ``(survivors, dropped)`` as in :class:`FilterResult`.
    """
    alive = list(centroids)
    dropped: list[tuple[Centroid, int, str]] = []
    for index, (grid, own) in enumerate(zip(robot_maps, _specs(spec, len(robot_maps)), strict=True)):
        if not alive:
            break
        # compiled: gradient_walk and excluded per centroid, the Sobel magnitude and unknown
        # counts read only where they look (tests compare it with the two functions above)
        rows, cols = own.cell_of(np.array([c.x for c in alive]), np.array([c.y for c in alive]))
        codes = _kernels.cfe_check(np.ascontiguousarray(grid, dtype=np.int8),
                                   np.ascontiguousarray(np.stack([rows, cols], axis=1)),
                                   np.array([c.grad for c in alive], dtype=np.float64),
                                   int(walk_steps), float(frontier_thres), float(upper_thres),
                                   int(unknown_thres))
        kept = []
        for centroid, code in zip(alive, codes.tolist(), strict=True):
            if code == 0:
                kept.append(centroid)
            else:
                dropped.append((centroid, index, _DROPPED[code]))
        alive = kept
    return alive, dropped


_DROPPED = {1: "walk", 2: "exclude"}  # cfe_check's codes


def merge_centroids(
    centroids: Sequence[Centroid], cluster_rad_m: float, cluster_grad: float
) -> list[Centroid]:
    """Step 3: transitive clustering by distance and gradient; members are averaged.

    The rule as written; :func:`filter_centroids` runs :func:`merge_centroids_compiled`.

    Args:
        centroids: the survivors.
        cluster_rad_m: link distance [m] (inclusive).
        cluster_grad: link gradient difference [rad] (inclusive, no wrap-around).

    Examples:
        >>> a, b = Centroid(0.0, 0.0, 1.0, 0.0), Centroid(0.5, 0.0, 0.5, 0.2)
        >>> merge_centroids([a, b], 1.0, 0.5)
        [Centroid(x=0.25, y=0.0, ig=0.75, grad=0.1)]
    """
    by_key = {(c.x, c.y): c for c in centroids}
    remaining = [by_key[key] for key in sorted(by_key)]
    merged: list[Centroid] = []
    while remaining:
        members = [remaining.pop(0)]
        stack = [members[0]]
        while stack:
            current = stack[-1]
            found = [
                c for c in remaining
                if math.hypot(c.x - current.x, c.y - current.y) <= cluster_rad_m
                and abs(c.grad - current.grad) <= cluster_grad
            ]
            if found:
                remaining = [c for c in remaining if c not in found]
                members.extend(found)
                stack.extend(found)
            stack.pop()
        values = np.array(members, dtype=np.float64)
        mean = values.mean(axis=0)
        merged.append(Centroid(*(float(v) for v in mean)))
    return merged


def merge_centroids_compiled(
    centroids: Sequence[Centroid], cluster_rad_m: float, cluster_grad: float
) -> list[Centroid]:
    """:func:`merge_centroids`, its linking compiled (``_kernels.cfe_merge_members``, the same
    members in the same order; ``tests/strategies/test_cfe_compiled.py`` holds the two equal)."""
    by_key = {(c.x, c.y): c for c in centroids}
    remaining = [by_key[key] for key in sorted(by_key)]
    if not remaining:
        return []
    values = np.array(remaining, dtype=np.float64)
    members, starts = _kernels.cfe_merge_members(
        np.ascontiguousarray(values[:, 0]), np.ascontiguousarray(values[:, 1]),
        np.ascontiguousarray(values[:, 3]), float(cluster_rad_m), float(cluster_grad))
    bounds = starts.tolist()
    return [Centroid(*(float(v) for v in values[members[a:b]].mean(axis=0)))
            for a, b in zip(bounds[:-1], bounds[1:], strict=True)]


def filter_centroids(
    centroids: Sequence[Centroid],
    robot_maps: Sequence[np.ndarray],
    spec: GridSpec | Sequence[GridSpec],
    *,
    walk_steps: int,
    frontier_thres: float,
    upper_thres: float,
    unknown_thres: int,
    cluster_rad_m: float,
    cluster_grad: float,
) -> FilterResult:
    """One filter pass: check against every robot map, then cluster metrically.

    Args:
        centroids: every detector's centroids.
        robot_maps: int8 published map of each robot.
        spec: geometry of every robot map, or of each robot map in turn.
        walk_steps, frontier_thres, upper_thres, unknown_thres: see :func:`check_against_maps`.
        cluster_rad_m, cluster_grad: see :func:`merge_centroids`.
    """
    survivors, dropped = check_against_maps(
        centroids,
        robot_maps,
        spec,
        walk_steps=walk_steps,
        frontier_thres=frontier_thres,
        upper_thres=upper_thres,
        unknown_thres=unknown_thres,
    )
    merged = merge_centroids_compiled(survivors, cluster_rad_m, cluster_grad)
    return FilterResult(survivors, dropped, merged)
