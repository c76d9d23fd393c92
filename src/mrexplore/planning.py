"""Navigation costmaps and grid shortest paths (NavFn-like Dijkstra, 8-connected).

The costmap follows costmap_2d + navfn: cells whose clearance to a known obstacle is below the
inscribed radius are lethal; within the inflation radius the cost decays as
``252 exp(-cost_scaling (clearance - inscribed))``; navfn turns a costmap value ``c`` into a step cost
``neutral + 0.8 c``; unknown cells are traversable at ``unknown_cost`` (navfn ``allow_unknown``).
Clearance is measured from a cell's centre to the nearest occupied cell's *edge* (centre distance
minus half a cell), so a path through non-lethal cells keeps the robot's disc off mapped walls.
"""

from __future__ import annotations

import heapq
import math

import numba
import numpy as np
from scipy import ndimage

from mrexplore.config import NavConfig
from mrexplore.grid import OCCUPIED, UNKNOWN

# costmap_2d: INSCRIBED_INFLATED_OBSTACLE - 1; navfn: COST_FACTOR
_INFLATED_MAX = 252.0
_NAVFN_FACTOR = 0.8


def clearance(grid: np.ndarray, resolution: float) -> np.ndarray:
    """Distance [m] from each cell centre to the nearest occupied cell's edge (float32).

    ``inf`` everywhere when the grid has no occupied cell.
    """
    occupied = grid == OCCUPIED
    if not occupied.any():
        return np.full(grid.shape, np.inf, dtype=np.float32)
    centre = ndimage.distance_transform_edt(~occupied) * resolution
    return np.maximum(centre - resolution / 2.0, 0.0).astype(np.float32)


def costmap(grid: np.ndarray, resolution: float, radius: float, nav: NavConfig) -> np.ndarray:
    """Step cost of entering each cell (float64, ``inf`` = lethal) for a robot of ``radius``.

    Args:
        grid: int8 (rows, cols) occupancy map (-1 / 0 / 100).
        resolution: [m].
        radius: inscribed radius of the robot [m].
        nav: navigation parameters (inflation radius, cost scaling, neutral and unknown costs).
    """
    dist = clearance(grid, resolution)
    inflated = _INFLATED_MAX * np.exp(-nav.cost_scaling * np.maximum(dist - radius, 0.0))
    inflated[dist > nav.inflation_radius] = 0.0
    cost = nav.neutral_cost + _NAVFN_FACTOR * inflated.astype(np.float64)
    cost[grid == UNKNOWN] = nav.unknown_cost
    cost[dist < radius] = np.inf
    return cost


@numba.njit(cache=True)
def dijkstra(cost, start_r, start_c, goal_r, goal_c, stop_labels, labels, max_labels):
    """Shortest 8-connected paths from one start cell over step costs.

    Moving into cell ``v`` costs ``cost[v]`` times the step length in cells (1 or sqrt 2);
    ``inf`` cells are never entered; the start cell is always allowed.

    Args:
        cost: float64 (rows, cols).
        start_r, start_c: start cell.
        goal_r, goal_c: stop as soon as this cell is settled (pass -1, -1 for none).
        stop_labels: if True, stop once cells of ``max_labels`` distinct positive ``labels`` are
            settled (the nearest ``max_labels`` regions have been found).
        labels: int32 (rows, cols), region labels (0 = none); only read when ``stop_labels``.
        max_labels: see ``stop_labels``.

    Returns:
        ``(dist, parent)``: float64 (rows, cols) path cost, ``inf`` where not reached; int64 flat
        index of each settled cell's predecessor (-1 for the start and unreached cells).
    """
    rows, cols = cost.shape
    dist = np.full((rows, cols), np.inf)
    parent = np.full(rows * cols, -1, dtype=np.int64)
    done = np.zeros((rows, cols), dtype=np.bool_)
    seen = np.zeros(labels.max() + 1 if stop_labels else 1, dtype=np.bool_)
    n_seen = 0
    dr = np.array([-1, -1, -1, 0, 0, 1, 1, 1])
    dc = np.array([-1, 0, 1, -1, 1, -1, 0, 1])
    step = np.array([math.sqrt(2.0), 1.0, math.sqrt(2.0), 1.0, 1.0, math.sqrt(2.0), 1.0,
                     math.sqrt(2.0)])
    dist[start_r, start_c] = 0.0
    queue = [(0.0, start_r * cols + start_c)]
    while len(queue) > 0:
        d, flat = heapq.heappop(queue)
        r = flat // cols
        c = flat - r * cols
        if done[r, c]:
            continue
        done[r, c] = True
        if r == goal_r and c == goal_c:
            break
        if stop_labels:
            lab = labels[r, c]
            if lab > 0 and not seen[lab]:
                seen[lab] = True
                n_seen += 1
                if n_seen >= max_labels:
                    break
        for k in range(8):
            nr = r + dr[k]
            nc = c + dc[k]
            if nr < 0 or nr >= rows or nc < 0 or nc >= cols or done[nr, nc]:
                continue
            w = cost[nr, nc]
            if not (w < np.inf):
                continue
            nd = d + w * step[k]
            if nd < dist[nr, nc]:
                dist[nr, nc] = nd
                parent[nr * cols + nc] = flat
                heapq.heappush(queue, (nd, nr * cols + nc))
    return dist, parent


_NO_LABELS = np.zeros((1, 1), dtype=np.int32)


def distance_field(cost: np.ndarray, start: tuple[int, int], labels: np.ndarray | None = None,
                   max_labels: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Path costs from ``start`` to every cell (see :func:`dijkstra`), optionally cut short."""
    use_labels = labels is not None and max_labels > 0
    lab = labels.astype(np.int32, copy=False) if use_labels else _NO_LABELS
    return dijkstra(cost, start[0], start[1], -1, -1, use_labels, lab, max(max_labels, 1))


def extract_path(parent: np.ndarray, cols: int, goal: tuple[int, int]) -> np.ndarray:
    """Cells ``(n, 2)`` (row, col) from the start to ``goal`` following ``parent``."""
    flat = goal[0] * cols + goal[1]
    cells = [flat]
    while parent[flat] >= 0:
        flat = int(parent[flat])
        cells.append(flat)
    cells.reverse()
    arr = np.asarray(cells, dtype=np.int64)
    return np.stack([arr // cols, arr % cols], axis=1)


def plan(cost: np.ndarray, start: tuple[int, int], goal: tuple[int, int]) -> np.ndarray | None:
    """The cheapest cell path ``(n, 2)`` from ``start`` to ``goal``, or None if there is none."""
    rows, cols = cost.shape
    if not (0 <= goal[0] < rows and 0 <= goal[1] < cols) or not np.isfinite(cost[goal]):
        return None
    dist, parent = dijkstra(cost, start[0], start[1], goal[0], goal[1], False, _NO_LABELS, 1)
    if not np.isfinite(dist[goal]):
        return None
    return extract_path(parent, cols, goal)
