"""Navigation costmaps and grid shortest paths (NavFn-like Dijkstra, 8-connected).

The costmap follows costmap_2d + navfn: cells whose clearance to a known obstacle is below the
inscribed radius are lethal; within the inflation radius the cost decays as
``252 exp(-cost_scaling (clearance - inscribed))``; navfn turns a costmap value ``c`` into a step cost
``neutral + 0.8 c``. An unknown cell costs what a free cell there costs, or ``unknown_cost`` if
that is more. The default ``unknown_cost`` is the neutral cost, so unknown costs like free: in the
seed's global costmap (pre-Hydro parameters: static layer, obstacle layer, inflation) the static
layer writes NO_INFORMATION for unknown (static_layer.cpp:153-154), but the obstacle layer, with
``track_unknown_space`` unset (false), starts FREE everywhere (obstacle_layer.cpp:62-67) and
``updateWithMax`` writes it wherever the master holds NO_INFORMATION (costmap_layer.cpp:76-84);
the inflation layer then inflates over those cells as over free ones. ``unknown_cost = 253`` is
navfn's ``allow_unknown`` cost for a costmap that keeps NO_INFORMATION.
Clearance is measured from a cell's centre to the nearest occupied cell's *edge* (centre distance
minus half a cell), so a path through non-lethal cells keeps the robot's disc off mapped walls.
"""

from __future__ import annotations

import numpy as np

from mrexplore import _kernels
from mrexplore.config import NavConfig
from mrexplore.grid import OCCUPIED, UNKNOWN
from mrexplore.imaging import distance_to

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
    centre = distance_to(occupied) * resolution
    return np.maximum(centre - resolution / 2.0, 0.0).astype(np.float32)


def costmap(grid: np.ndarray, resolution: float, radius: float, nav: NavConfig) -> np.ndarray:
    """Step cost of entering each cell (float64, ``inf`` = lethal) for a robot of ``radius``.

    Args:
        grid: int8 (rows, cols) occupancy map (-1 / 0 / 100).
        resolution: [m].
        radius: inscribed radius of the robot [m].
        nav: navigation parameters (inflation radius, cost scaling, neutral cost, and the least
            cost of an unknown cell).
    """
    dist = clearance(grid, resolution)
    inflated = _INFLATED_MAX * np.exp(-nav.cost_scaling * np.maximum(dist - radius, 0.0))
    inflated[dist > nav.inflation_radius] = 0.0
    cost = nav.neutral_cost + _NAVFN_FACTOR * inflated.astype(np.float64)
    unknown = grid == UNKNOWN
    cost[unknown] = np.maximum(cost[unknown], nav.unknown_cost)
    cost[dist < radius] = np.inf
    return cost


def dijkstra(cost: np.ndarray, start: tuple[int, int], goal: tuple[int, int] = (-1, -1),
             labels: np.ndarray | None = None, max_labels: int = 0
             ) -> tuple[np.ndarray, np.ndarray]:
    """Shortest 8-connected paths from one start cell over step costs.

    Moving into cell ``v`` costs ``cost[v]`` times the step length in cells (1 or sqrt 2);
    ``inf`` cells are never entered; the start cell is always allowed.

    Args:
        cost: float64 (rows, cols).
        start: start cell (row, col).
        goal: stop as soon as this cell is settled ((-1, -1): none).
        labels: int32 (rows, cols) region labels (0 = none); with ``max_labels > 0`` the search
            stops once cells of ``max_labels`` distinct labels are settled (the nearest regions).
        max_labels: see ``labels``.

    Returns:
        ``(dist, parent)``: float64 (rows, cols) path cost, ``inf`` where not settled or reached;
        int64 (rows * cols,) flat index of each cell's predecessor (-1: start or unreached).
    """
    lab = _NO_LABELS if labels is None or max_labels <= 0 else np.ascontiguousarray(
        labels, dtype=np.int32)
    return _kernels.dijkstra(np.ascontiguousarray(cost, dtype=np.float64), start[0], start[1],
                             goal[0], goal[1], lab, max_labels)


_NO_LABELS = np.zeros((1, 1), dtype=np.int32)


def distance_field(cost: np.ndarray, start: tuple[int, int], labels: np.ndarray | None = None,
                   max_labels: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Path costs from ``start`` to every cell (see :func:`dijkstra`), optionally cut short."""
    return dijkstra(cost, start, (-1, -1), labels, max_labels)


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
    dist, parent = dijkstra(cost, start, goal)
    if not np.isfinite(dist[goal]):
        return None
    return extract_path(parent, cols, goal)
