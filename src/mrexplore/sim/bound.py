"""How fast could a team that knew the map explore it? A lower bound and a cover-and-tour estimate.

Both answer for one world, start set and team: the time [s] until the explorable cells
(:class:`mrexplore.evaluation.metrics.Explorable`, the evaluator's definition) are seen up to the
fraction ``f`` that ends a run as explored (``sim.stop_at``), by robots that know the truth. They
share one *model* of a robot: its centre moves at most ``robot.v_max``; its sensor sees every cell
that an exact ray on the truth (``truth != FREE`` blocks, as the simulator's lidar) passes through
or ends in within ``R = min(lidar.range_max, mapping.max_range)`` (readings beyond maxRange are
skipped), in every direction at once (no field of view, no turning, no acceleration, no map
publication delay, no teammates in the way). ``docs/bound.md`` says what each part leaves out.

**Lower bound** (:func:`lower_bound`). A cell ``c`` cannot be seen before some robot reaches a
place from which ``c`` is visible, so ``t_c >= min_r d_r(V(c)) / v_max`` with ``d_r`` the path
length from robot ``r``'s start and ``V(c)`` the places that see ``c``. At time ``T`` at most the
cells with ``t_c <= T`` are seen, so the time to see ``k = ceil(f N)`` of the ``N`` explorable
cells is at least the ``k``-th smallest ``t_c`` (for ``f = 1``: the largest, "the max over cells
of the min over robots"). To keep it below what a robot in continuous space can do, distances are
computed generously: on 16-connected moves between cells whose centre is within one cell of where
the robot's centre may be (clearance >= radius - resolution), divided by the worst ratio of that
metric to the Euclidean one (1 / cos(atan(1/2) / 2) = 1.0275), minus the sensor's offset ahead of
the centre and half a cell diagonal (the sensor is anywhere in its cell). Visibility is computed
from cell centres with :data:`LB_RAYS` rays: the one part that is sampled rather than bounded.

**Estimate** (:func:`estimate`). A feasible plan in the same model: viewpoints on a lattice of the
planner's free cells (:func:`mrexplore.robot.planning.costmap` on the truth: clearance >= radius),
a greedy partial set cover of ``k`` cells (the starts' views count for free), and a min-max open
multi-robot tour over the viewpoints (:mod:`mrexplore.sim.tour`) with 8-connected path lengths
through the planner's free cells. Its time is the longest route / ``v_max``. Being feasible, it is
at least the model's optimum, which is at least the lower bound: the model's best time lies between
the two. It is neither a bound nor optimistic for the simulator's robots: they see a 180 degree
fan, turn and accelerate (slower), but they also sense all along their paths, where the plan
senses only at its viewpoints, and its greedy cover is not the smallest. Real runs beat it on some
maps (``docs/bound.md``).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np

from mrexplore import _kernels
from mrexplore.config import Scenario
from mrexplore.evaluation.metrics import Explorable
from mrexplore.grid import FREE, OCCUPIED, OccupancyMap, Pose
from mrexplore.imaging import dilate8
from mrexplore.robot.planning import clearance, costmap, dijkstra
from mrexplore.sim.raycast import RayCaster
from mrexplore.sim.tour import Tours, solve_minmax

METHOD_VERSION = 3  # bump when a change alters any result (it is part of the cache key)
LB_RAYS = 4096  # ray spacing under half a cell at 32 m: the worlds' longest sight lines
COVER_RAYS = 2048
COVER_STRIDE_M = 0.5  # viewpoint lattice spacing of the estimate [m]
OCTILE16_FACTOR = 1.0 / math.cos(math.atan(0.5) / 2.0)  # 16-neighbour path / Euclidean, worst case
_RING = np.array([(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc])
_HIT_EXTENSION = 0.5  # [cells]: an exact range ends on the wall cell's edge; give the hit to it


@dataclass(frozen=True)
class Model:
    """What the bound reads of a scenario (and what its cache key is made of)."""

    radius: float  # [m]
    v_max: float  # [m/s]
    sense_range: float  # [m]
    sensor_offset: float  # [m]
    fraction: float  # share of the explorable cells to see

    @classmethod
    def of(cls, scenario: Scenario, fraction: float | None = None) -> Model:
        return cls(radius=scenario.robot.radius, v_max=scenario.robot.v_max,
                   sense_range=min(scenario.lidar.range_max, scenario.mapping.max_range),
                   sensor_offset=abs(scenario.lidar.offset_x),
                   fraction=scenario.sim.stop_at if fraction is None else fraction)


@dataclass(frozen=True)
class Bound:
    """The lower bound and the estimate of one scenario, with their parts.

    Attributes:
        fraction: share of the explorable cells to see.
        explorable_cells, target_cells: N and k = ceil(fraction N).
        lower_bound_s: the lower bound [s]; ``lower_bound_m`` the distance behind it [m].
        estimate_s: the cover-and-tour time [s] (longest route / v_max).
        cover_size: viewpoints of the cover (the starts not counted).
        route_lengths_m: per robot [m]; ``routes`` the viewpoints ``(x, y)`` [m] in order.
        tour_exact: whether the tour is proven optimal for the cover (small covers).
        compute_s: wall time of the computation [s] (not of loading it from a cache).
    """

    fraction: float
    explorable_cells: int
    target_cells: int
    lower_bound_s: float
    lower_bound_m: float
    estimate_s: float
    cover_size: int
    route_lengths_m: tuple[float, ...]
    routes: tuple[tuple[tuple[float, float], ...], ...]
    tour_exact: bool
    compute_s: float

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> Bound:
        data = dict(data)
        data["route_lengths_m"] = tuple(data["route_lengths_m"])
        data["routes"] = tuple(tuple(tuple(p) for p in route) for route in data["routes"])
        return cls(**data)


def corner_cells(truth: np.ndarray) -> np.ndarray:
    """bool (rows, cols): non-free cells that touch free space only at a corner.

    The evaluator counts them explorable (8-adjacent to a free cell), but a ray reaches one only
    through a corner point; the simulator's range noise lets a hit land in one now and then. The
    model counts such a cell seen with the first cell of its 3 x 3 block: generous, as a lower
    bound may be.
    """
    free = truth == FREE
    padded = np.pad(free, 1)
    edge = padded[:-2, 1:-1] | padded[2:, 1:-1] | padded[1:-1, :-2] | padded[1:-1, 2:]
    return ~free & ~edge & dilate8(free)


class Views:
    """Cells seen from points: exact rays on the truth, marked with the mapping kernel's walk."""

    def __init__(self, truth: OccupancyMap, sense_range: float, rays: int):
        self.spec = truth.spec
        self.corners = corner_cells(truth.data).ravel()
        self.caster = RayCaster(truth.data != FREE, truth.spec)
        self.range = sense_range
        self.angles = np.linspace(-math.pi, math.pi, rays, endpoint=False)
        self.scratch = np.full(truth.spec.shape, np.nan, dtype=np.float32)

    def seen(self, x: float, y: float, only: np.ndarray | None = None) -> np.ndarray:
        """int64 flat indices of the cells a full turn of rays from ``(x, y)`` [m] passes or hits.

        With ``only`` (int64 flat cell indices), only the rays whose direction falls within the
        angle one of those cells subtends are cast: a ray can enter a cell only in that angle, so
        the cells of ``only`` that are seen are the same as with every ray, for less work.
        """
        s = self.spec
        angles = self.angles if only is None else self.angles[self._toward(x, y, only)]
        ranges = self.caster.cast(x, y, angles, self.range)
        hit = np.isfinite(ranges)
        cells = np.where(hit, ranges, self.range) / s.resolution
        _kernels.integrate_scan(self.scratch, (x - s.origin_x) / s.resolution,
                                (y - s.origin_y) / s.resolution, angles, cells,
                                hit.astype(np.uint8), _HIT_EXTENSION, 1.0, 1.0, 1.0)
        flat = np.flatnonzero(~np.isnan(self.scratch))
        self.scratch.ravel()[flat] = np.nan
        return self._with_corners(flat)

    def _with_corners(self, flat: np.ndarray) -> np.ndarray:
        """``flat`` plus the corner cells (:func:`corner_cells`) next to one of its cells."""
        rows, cols = self.spec.shape
        r, c = np.divmod(flat, cols)
        near_r = (r[:, None] + _RING[None, :, 0]).ravel()
        near_c = (c[:, None] + _RING[None, :, 1]).ravel()
        inside = (near_r >= 0) & (near_r < rows) & (near_c >= 0) & (near_c < cols)
        near = near_r[inside] * cols + near_c[inside]
        near = near[self.corners[near]]
        return np.union1d(flat, near) if near.size else flat

    def _toward(self, x: float, y: float, cells: np.ndarray) -> np.ndarray:
        """bool (rays,): rays within the angle subtended by any of ``cells`` (its bounding circle)."""
        s, n = self.spec, self.angles.size
        cx, cy = s.point_of(*np.divmod(cells, s.cols))
        dist = np.hypot(cx - x, cy - y)
        half_diag = s.resolution * math.sqrt(0.5)
        if np.any(dist <= half_diag * 1.01):
            return np.ones(n, dtype=bool)
        centre = np.arctan2(cy - y, cx - x)
        half = np.arcsin(np.minimum(half_diag / dist, 1.0)) + 1e-9
        step = 2.0 * math.pi / n
        lo = np.ceil((centre - half + math.pi) / step).astype(np.int64)
        hi = np.floor((centre + half + math.pi) / step).astype(np.int64)
        width = hi - lo + 1
        lo %= n
        diff = np.zeros(2 * n + 1, dtype=np.int64)  # ranges may run past n: fold them back after
        np.add.at(diff, lo, 1)
        np.add.at(diff, lo + np.maximum(width, 0), -1)
        count = np.cumsum(diff)[:2 * n]
        return (count[:n] + count[n:]) > 0

def _blocked_as_walls(truth: OccupancyMap) -> np.ndarray:
    """The truth with every non-free cell a wall (imported maps hold unknown truth cells)."""
    return np.where(truth.data == FREE, FREE, OCCUPIED).astype(np.int8)


def _graph16(allowed: np.ndarray):
    """scipy csr graph of 16-neighbour moves between ``allowed`` cells, weights in cells.

    A knight move must pass two allowed cells (the ones its segment crosses); diagonal moves
    need nothing more (generous, which a lower bound may be).
    """
    from scipy.sparse import csr_matrix

    rows, cols = allowed.shape
    index = np.arange(rows * cols).reshape(rows, cols)
    ok = np.pad(allowed, 2)
    sources, targets, weights = [], [], []
    moves = [(0, 1), (1, 0), (1, 1), (1, -1), (1, 2), (2, 1), (1, -2), (2, -1)]
    for dr, dc in moves:
        both = allowed & ok[2 + dr:2 + dr + rows, 2 + dc:2 + dc + cols]
        if abs(dr) + abs(dc) == 3:  # knight: the two cells its segment crosses
            sr, sc = (0, np.sign(dc)) if abs(dc) == 2 else (np.sign(dr), 0)
            for ar, ac in ((sr, sc), (dr - sr, dc - sc)):
                both &= ok[2 + ar:2 + ar + rows, 2 + ac:2 + ac + cols]
        src = index[both]
        sources.append(src)
        targets.append(src + dr * cols + dc)
        weights.append(np.full(src.size, math.hypot(dr, dc)))
    s, t, w = (np.concatenate(x) for x in (sources, targets, weights))
    n = rows * cols
    return csr_matrix((np.concatenate([w, w]), (np.concatenate([s, t]), np.concatenate([t, s]))),
                      shape=(n, n))


def lower_bound(truth: OccupancyMap, starts: tuple[Pose, ...], model: Model,
                explorable: Explorable) -> tuple[float, int]:
    """The lower bound's distance [m] (see the module docstring) and the target cell count k."""
    from scipy.sparse.csgraph import dijkstra as csgraph_dijkstra

    spec, res = truth.spec, truth.spec.resolution
    target = math.ceil(model.fraction * explorable.count - 1e-9)
    allowed = clearance(_blocked_as_walls(truth), res) >= model.radius - res
    start_cells = [spec.cell_of(p.x, p.y) for p in starts]
    for r, c in start_cells:
        allowed[r, c] = True
    flat_starts = [r * spec.cols + c for r, c in start_cells]
    dist = csgraph_dijkstra(_graph16(allowed), indices=flat_starts, min_only=True)
    slack = model.sensor_offset + res * math.sqrt(0.5)
    reach = np.maximum(dist * res / OCTILE16_FACTOR - slack, 0.0)  # [m], inf unreachable
    order = np.argsort(reach, kind="stable")
    order = order[np.isfinite(reach[order])]
    wanted = np.zeros(spec.rows * spec.cols, dtype=bool)
    wanted[explorable.index] = True
    seen = np.zeros_like(wanted)
    count = 0
    views = Views(truth, model.sense_range, LB_RAYS)
    for flat in order:
        x, y = spec.point_of(*divmod(int(flat), spec.cols))
        unseen = None if count < target // 2 else explorable.index[~seen[explorable.index]]
        cells = views.seen(x, y, unseen)
        new = cells[wanted[cells] & ~seen[cells]]
        seen[new] = True
        count += new.size
        if count >= target:
            return float(reach[flat]), target
    return math.inf, target  # never: every explorable cell is seen from a reachable cell


def _cover(views: Views, candidates: list[tuple[float, float]], free_views: list[np.ndarray],
           explorable: Explorable, target: int, nearness: np.ndarray) -> list[int]:
    """Greedy partial set cover: candidate indices until ``target`` explorable cells are seen.

    Each step takes the candidate that sees the most unseen cells; of equal ones, the one with the
    least ``nearness`` (the path length from the nearest start), which a tour reaches soonest.
    """
    from scipy.sparse import csr_matrix

    column = np.full(views.spec.rows * views.spec.cols, -1, dtype=np.int64)
    column[explorable.index] = np.arange(explorable.count)
    covered = np.zeros(explorable.count, dtype=bool)
    for cells in free_views:
        covered[column[cells][column[cells] >= 0]] = True
    rows, cols = [], []
    for i, (x, y) in enumerate(candidates):
        c = column[views.seen(x, y)]
        c = c[c >= 0]
        rows.append(np.full(c.size, i))
        cols.append(c)
    sees = csr_matrix((np.ones(sum(c.size for c in cols), dtype=np.float32),
                       (np.concatenate(rows), np.concatenate(cols))),
                      shape=(len(candidates), explorable.count))
    chosen: list[int] = []
    while covered.sum() < target:
        gain = sees @ (~covered).astype(np.float32)
        tied = np.flatnonzero(gain == gain.max())
        best = int(tied[np.argmin(nearness[tied])])  # the first of equal ones: deterministic
        if gain[best] <= 0:
            break  # nothing left to see from the lattice: the estimate covers less
        chosen.append(best)
        covered[sees.indices[sees.indptr[best]:sees.indptr[best + 1]]] = True
    return chosen


def estimate(truth: OccupancyMap, starts: tuple[Pose, ...], scenario: Scenario, model: Model,
             explorable: Explorable, target: int) -> tuple[list[tuple[float, float]], Tours]:
    """The cover-and-tour plan: viewpoints (x, y) [m] and the tours over them [m]."""
    spec, res = truth.spec, truth.spec.resolution
    cost = costmap(_blocked_as_walls(truth), res, model.radius, scenario.nav)
    unit = np.where(np.isfinite(cost), 1.0, np.inf)  # path length, not the planner's preference
    start_cells = [spec.cell_of(p.x, p.y) for p in starts]
    from_start = [dijkstra(unit, cell)[0] for cell in start_cells]
    reachable = np.isfinite(np.minimum.reduce(from_start))
    stride = max(1, round(COVER_STRIDE_M / res))
    lattice = np.zeros(spec.shape, dtype=bool)
    lattice[stride // 2::stride, stride // 2::stride] = True
    rows, cols = np.nonzero(reachable & lattice)
    xs, ys = spec.point_of(rows, cols)
    candidates = list(zip(xs.tolist(), ys.tolist(), strict=True))
    views = Views(truth, model.sense_range, COVER_RAYS)
    sensor = [(p.x, p.y) for p in starts]
    nearness = np.minimum.reduce(from_start)[rows, cols]
    chosen = _cover(views, candidates, [views.seen(x, y) for x, y in sensor], explorable, target,
                    nearness)
    cells = [(int(rows[i]), int(cols[i])) for i in chosen]
    between = np.array([[d[c] for c in cells] for d in (dijkstra(unit, a)[0] for a in cells)])
    start_dist = np.array([[d[c] for c in cells] for d in from_start])
    tours = solve_minmax(start_dist.reshape(len(starts), len(cells)) * res,
                         between.reshape(len(cells), len(cells)) * res)
    return [candidates[i] for i in chosen], tours


def exploration_bound(truth: OccupancyMap, starts: tuple[Pose, ...], scenario: Scenario,
                      fraction: float | None = None) -> Bound:
    """The lower bound and the estimate of a world, start poses and scenario parameters.

    Args:
        truth: the ground truth.
        starts: the team's start poses (:func:`mrexplore.world.resolve_starts`).
        scenario: robot radius and speed, lidar and mapping ranges, nav (the planner's costmap).
        fraction: share of the explorable cells to see (default ``scenario.sim.stop_at``).
    """
    began = time.perf_counter()
    model = Model.of(scenario, fraction)
    spec = truth.spec
    explorable = Explorable.of(truth.data, [spec.cell_of(p.x, p.y) for p in starts])
    lb_m, target = lower_bound(truth, starts, model, explorable)
    points, tours = estimate(truth, starts, scenario, model, explorable, target)
    routes = tuple(tuple(points[i] for i in route) for route in tours.routes)
    return Bound(fraction=model.fraction, explorable_cells=explorable.count, target_cells=target,
                 lower_bound_s=lb_m / model.v_max, lower_bound_m=lb_m,
                 estimate_s=tours.makespan / model.v_max, cover_size=len(points),
                 route_lengths_m=tuple(float(x) for x in tours.lengths), routes=routes,
                 tour_exact=tours.exact, compute_s=time.perf_counter() - began)
