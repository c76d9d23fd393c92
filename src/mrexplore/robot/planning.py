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
from mrexplore.grid import OCCUPIED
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


def too_close_reach(resolution: float, min_clearance: float) -> int:
    """The cells [cells] within which :func:`too_close` looks for an occupied cell: a cell's
    value depends on its own row and column offsets up to this far, no farther."""
    return int(np.ceil((max(min_clearance, 0.0) + resolution / 2.0) / resolution)) + 1


def too_close(grid: np.ndarray, resolution: float, min_clearance: float) -> np.ndarray:
    """bool (rows, cols): ``clearance(grid, resolution) < min_clearance`` [m], without a
    whole-grid distance transform: the comparison depends only on the squared distance to the
    nearest occupied cell, so it is read from a table by squared distance over a search no
    farther than ``min_clearance`` reaches (the same floats and comparison as :func:`clearance`).
    """
    reach = too_close_reach(resolution, min_clearance)
    d2 = np.arange(reach * reach + 1, dtype=np.float64)
    centre = np.append(np.sqrt(d2), np.inf) * resolution
    near = (np.maximum(centre - resolution / 2.0, 0.0).astype(np.float32) < min_clearance).astype(np.float64)
    return _kernels.navfn_costmap(np.ascontiguousarray(grid, dtype=np.int8), near, near, reach) > 0.0


def costmap(grid: np.ndarray, resolution: float, radius: float, nav: NavConfig) -> np.ndarray:
    """Step cost of entering each cell (float64, ``inf`` = lethal) for a robot of ``radius``.

    Args:
        grid: int8 (rows, cols) occupancy map (-1 / 0 / 100).
        resolution: [m].
        radius: inscribed radius of the robot [m].
        nav: navigation parameters (inflation radius, cost scaling, neutral cost, and the least
            cost of an unknown cell).

    A cell's cost depends only on its squared distance [cells^2] to the nearest occupied cell
    and on whether it is unknown, and it is the same for every distance past the inflation
    radius: the costs come from two tables by squared distance (:func:`cost_tables`, the
    numpy formula as first written, over a whole-grid distance transform) and a compiled distance
    search that looks no farther than the tables reach: the result is the formula's bit for bit
    (``tests/reference.py`` keeps it as ``costmap_reference``).
    """
    known, unknown, reach = cost_tables(resolution, radius, nav)
    return _kernels.navfn_costmap(np.ascontiguousarray(grid, dtype=np.int8), known, unknown, reach)


def changed_box(old: np.ndarray, new: np.ndarray) -> tuple[tuple[int, int], tuple[int, int]] | None:
    """The least box ``(rows, cols)`` (inclusive cell ranges) holding every cell where the grids
    ``old`` and ``new`` (same shape) differ; None where they are equal."""
    differ = old != new
    rows = np.flatnonzero(differ.any(axis=1))
    if rows.size == 0:
        return None
    cols = np.flatnonzero(differ[rows[0]:rows[-1] + 1].any(axis=0))
    return (int(rows[0]), int(rows[-1])), (int(cols[0]), int(cols[-1]))


def changed_tiles(old: np.ndarray, new: np.ndarray, tile: int
                  ) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """The ``tile`` x ``tile`` blocks (inclusive cell ranges ``(rows, cols)``, the last ones cut
    at the grid's edge) that hold a cell where the grids ``old`` and ``new`` (same shape)
    differ, row by row: the changes of many robots far apart, without the box spanning them."""
    differ = old != new
    n_rows, n_cols = differ.shape
    rows = -(-n_rows // tile) * tile
    cols = -(-n_cols // tile) * tile
    padded = np.zeros((rows, cols), dtype=bool)
    padded[:n_rows, :n_cols] = differ
    hit = padded.reshape(rows // tile, tile, cols // tile, tile).any(axis=(1, 3))
    blocks_r, blocks_c = np.nonzero(hit)
    return [((int(i) * tile, min((int(i) + 1) * tile, n_rows) - 1),
             (int(j) * tile, min((int(j) + 1) * tile, n_cols) - 1))
            for i, j in zip(blocks_r, blocks_c, strict=True)]


def update_costmap(cost: np.ndarray, grid: np.ndarray, resolution: float, radius: float,
                   nav: NavConfig, rows: tuple[int, int], cols: tuple[int, int],
                   in_place: bool = False) -> np.ndarray:
    """:func:`costmap` of ``grid`` when only cells within ``rows`` x ``cols`` (inclusive cell
    ranges, may reach past the grid) differ from the grid ``cost`` was made from: a new array
    (``in_place``: ``cost`` itself, unless the box is done whole) with the cells within the
    tables' ``reach`` of that box computed again, from the grid within ``2 reach`` of it, and
    ``cost``'s values elsewhere.

    A cell's cost depends only on its own state and on the occupied cells within ``reach`` of
    it (farther distances all read the tables' last entry), and :func:`costmap` sees nothing
    past a grid's edge: so the window gives every recomputed cell the value the whole grid
    would, and no other cell's value changes. A box covering most of the grid is done whole.
    """
    reach = cost_tables(resolution, radius, nav)[2]
    n_rows, n_cols = grid.shape
    r0, r1 = max(rows[0] - reach, 0), min(rows[1] + reach, n_rows - 1)
    c0, c1 = max(cols[0] - reach, 0), min(cols[1] + reach, n_cols - 1)
    if r1 < r0 or c1 < c0:
        return cost  # the box lies off the grid: nothing of it changed
    i0, i1 = max(r0 - reach, 0), min(r1 + reach, n_rows - 1)
    j0, j1 = max(c0 - reach, 0), min(c1 + reach, n_cols - 1)
    if 2 * (i1 - i0 + 1) * (j1 - j0 + 1) > grid.size:
        return costmap(grid, resolution, radius, nav)
    part = costmap(grid[i0:i1 + 1, j0:j1 + 1], resolution, radius, nav)
    out = cost if in_place else cost.copy()
    out[r0:r1 + 1, c0:c1 + 1] = part[r0 - i0:r1 - i0 + 1, c0 - j0:c1 - j0 + 1]
    return out


def cost_tables(resolution: float, radius: float, nav: NavConfig) -> tuple[np.ndarray, np.ndarray, int]:
    """The costs of a known and of an unknown cell by squared distance [cells^2] to the nearest
    occupied cell, ``0 .. reach^2``, then one entry for every farther cell; and ``reach`` [cells].

    ``reach`` is the least distance at which every cell is past both the inflation radius and
    the robot radius (clearance only grows with distance), so farther cells all cost alike.
    """
    key = (resolution, radius, nav.inflation_radius, nav.cost_scaling, nav.neutral_cost,
           nav.unknown_cost)
    if key not in _TABLES:
        margin = max(nav.inflation_radius, radius)
        reach = int(np.ceil((margin + resolution / 2.0) / resolution)) + 1
        d2 = np.arange(reach * reach + 1, dtype=np.float64)
        centre = np.append(np.sqrt(d2), np.inf)
        _TABLES[key] = (*_formula(centre * resolution, None, resolution, radius, nav), reach)
    return _TABLES[key]


_TABLES: dict[tuple, tuple[np.ndarray, np.ndarray, int]] = {}


def _formula(centre: np.ndarray, unknown: np.ndarray | None, resolution: float, radius: float,
             nav: NavConfig) -> tuple[np.ndarray, np.ndarray]:
    """costmap_2d's inflation and navfn's step cost from the centre distances [m] to the nearest
    occupied cell centre: the costs as known cells and with the unknown rule applied (to the
    cells of ``unknown``; None: to every cell)."""
    dist = np.maximum(centre - resolution / 2.0, 0.0).astype(np.float32)
    inflated = _INFLATED_MAX * np.exp(-nav.cost_scaling * np.maximum(dist - radius, 0.0))
    inflated[dist > nav.inflation_radius] = 0.0
    cost = nav.neutral_cost + _NAVFN_FACTOR * inflated.astype(np.float64)
    if unknown is None:
        with_unknown = np.maximum(cost, nav.unknown_cost)
    else:
        with_unknown = cost
        with_unknown[unknown] = np.maximum(cost[unknown], nav.unknown_cost)
    cost[dist < radius] = np.inf
    with_unknown[dist < radius] = np.inf
    return cost, with_unknown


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
    # dijkstra and extract_path in one compiled call that touches only the cells it reaches
    cells = _kernels.plan_cells(np.ascontiguousarray(cost, dtype=np.float64), start[0], start[1],
                                goal[0], goal[1])
    return cells if len(cells) else None
