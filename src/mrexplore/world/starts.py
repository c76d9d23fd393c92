"""Start poses: parsed from text, checked against the truth, or placed by a seeded rule.

The thesis' worlds name their start sets (``near``, ``far``); other team sizes and imported maps
get poses placed by a seeded rule (near: packed around a point; far: spread over the free space).
"""

from __future__ import annotations

import math

import numpy as np

from mrexplore.errors import InputError, StartError
from mrexplore.grid import FREE, OCCUPIED, GridSpec, OccupancyMap, Pose
from mrexplore.imaging import distance_to, label8, sliding_any
from mrexplore.world.builtin import World

NEAR_SPACING_M = 1.0  # the seed's "near" configurations put neighbouring robots 1 m apart
PLACE_CLEARANCE_M = 0.55  # placed robots prefer cells this far from walls (move_base's inflation)


def parse_poses(text: str) -> tuple[Pose, ...]:
    """Poses from ``"x,y,yaw; x,y,yaw; ..."`` [m, m, rad]; a missing yaw is 0.

    Examples:
        >>> parse_poses("0,0; -1, 2.5, 1.57")
        (Pose(x=0.0, y=0.0, yaw=0.0), Pose(x=-1.0, y=2.5, yaw=1.57))
    """
    if not text.strip(" \t\n;"):
        raise InputError("start poses: none given (expected 'x,y,yaw;x,y,yaw;...')")
    poses = []
    for number, item in enumerate(text.strip().rstrip(";").split(";"), start=1):
        try:
            values = [float(part) for part in item.split(",")]
        except ValueError:
            values = []
        if len(values) not in (2, 3) or not all(map(math.isfinite, values)):
            raise InputError(f"start poses: item {number} {item.strip()!r} is not x,y or x,y,yaw")
        poses.append(Pose(*values))
    return tuple(poses)


def clear_cells(free: np.ndarray, radius_cells: float) -> np.ndarray:
    """Cells where a robot disc on the cell centre overlaps no non-free cell and stays on the map.

    Uses the disc-overlap rule (a disc overlaps a cell when the distance from its centre to the
    cell's square is < radius) exactly: one row-wise maximum filter per row offset.

    Args:
        free: bool ``(rows, cols)``, True on free cells.
        radius_cells: disc radius in cells (radius [m] / resolution).

    Returns:
        bool ``(rows, cols)``.
    """
    reach = math.ceil(radius_cells + 0.5)
    blocked = np.pad(~free, reach, constant_values=True).astype(np.uint8)
    rows, cols = free.shape
    hit = np.zeros(free.shape, dtype=bool)
    for di in range(-reach, reach + 1):
        room = radius_cells**2 - max(abs(di) - 0.5, 0.0) ** 2
        if room > 0:
            half = math.ceil(math.sqrt(room) + 0.5) - 1  # largest j with j - 0.5 < sqrt(room)
            band = blocked[reach + di : reach + di + rows]
            hit |= sliding_any(band, 2 * half + 1)[:, reach:-reach]
    return ~hit


def _xy(pose: Pose) -> str:
    return f"({pose.x:g}, {pose.y:g})"


def _pose_problem(grid: OccupancyMap, pose: Pose, radius: float) -> str | None:
    """Why a robot disc at ``pose`` cannot stand there (off the map, in a wall), or None."""
    spec, x, y = grid.spec, pose.x, pose.y
    x0, x1, y0, y1 = spec.bounds
    bounds = f"(bounds x [{x0:g}, {x1:g}], y [{y0:g}, {y1:g}])"
    if not (x0 <= x < x1 and y0 <= y < y1):  # also refuses nan
        return f"is off the map {bounds}"
    inside = (
        radius - 1e-9
    )  # a disc that just touches a cell does not overlap it, despite float noise
    if min(x - x0, x1 - x, y - y0, y1 - y) < inside:
        return f"is off the map: a robot of radius {radius:g} m there crosses the edge {bounds}"
    (r0, c0), (r1, c1) = spec.cell_of(x - radius, y - radius), spec.cell_of(x + radius, y + radius)
    r1, c1 = min(r1, spec.rows - 1), min(c1, spec.cols - 1)
    left = spec.origin_x + np.arange(c0, c1 + 1) * spec.resolution  # cell edges [m]
    low = spec.origin_y + np.arange(r0, r1 + 1) * spec.resolution
    dx = np.maximum(np.maximum(left - x, x - left - spec.resolution), 0.0)
    dy = np.maximum(np.maximum(low - y, y - low - spec.resolution), 0.0)
    touched = grid.data[r0 : r1 + 1, c0 : c1 + 1][dy[:, None] ** 2 + dx[None, :] ** 2 < inside**2]
    if (touched != FREE).any():
        what = "an occupied" if (touched == OCCUPIED).any() else "an unknown"
        return f"is inside a wall (a robot of radius {radius:g} m there overlaps {what} cell)"
    return None


def _regions(labels: np.ndarray, spec: GridSpec, pose: Pose) -> set[int]:
    """Labels of the clear regions among the pose's cell and its 8 neighbours."""
    row, col = spec.cell_of(pose.x, pose.y)
    patch = labels[max(row - 1, 0) : row + 2, max(col - 1, 0) : col + 2]
    return set(patch[patch > 0].tolist())


def _check_starts(grid: OccupancyMap, labels: np.ndarray, poses, radius: float) -> None:
    for number, pose in enumerate(poses, start=1):
        problem = _pose_problem(grid, pose, radius)
        if problem:
            raise StartError(f"start pose {number} {_xy(pose)} {problem}")
    for i, a in enumerate(poses):
        for j, b in enumerate(poses[i + 1 :], start=i + 2):
            gap = math.hypot(a.x - b.x, a.y - b.y)
            if gap < 2 * radius:
                raise StartError(
                    f"start poses {i + 1} {_xy(a)} and {j} {_xy(b)} overlap: centres {gap:g} m "
                    f"apart, robots of radius {radius:g} m need {2 * radius:g} m"
                )
    home = _regions(labels, grid.spec, poses[0])
    if not home:
        raise StartError(f"start pose 1 {_xy(poses[0])} has no room to move (radius {radius:g} m)")
    for number, pose in enumerate(poses[1:], start=2):
        if not _regions(labels, grid.spec, pose) & home:
            raise StartError(
                f"start pose {number} {_xy(pose)} cannot be reached from start pose 1 "
                f"{_xy(poses[0])} through free space (robot radius {radius:g} m)"
            )


def _place(grid, labels, key: str, table, robots: int, radius: float, rng) -> tuple[Pose, ...]:
    """Keep the usable table poses, then pack ("near") or spread ("far") the rest on free cells."""
    spec = grid.spec
    if not labels.any():
        raise StartError(f"no free space on the map for a robot of radius {radius:g} m")
    walls_away = distance_to(~np.pad(grid.data == FREE, 1))[1:-1, 1:-1]
    roomy = walls_away * spec.resolution >= PLACE_CLEARANCE_M
    if table:
        placed, home = [table[0]], _regions(labels, spec, table[0])
    else:  # robot 1: the largest clear region's (roomiest) cell nearest the free-space centroid
        home = {int(np.argmax(np.bincount(labels.ravel())[1:])) + 1}
        region = labels == min(home)
        fy, fx = (axis.mean() for axis in np.nonzero(grid.data == FREE))
        rows, cols = np.nonzero(region & roomy if (region & roomy).any() else region)
        first = int(np.argmin((rows - fy) ** 2 + (cols - fx) ** 2))
        x, y = spec.point_of(rows[first], cols[first])
        placed = [Pose(round(x, 6), round(y, 6), 0.0)]
    _check_starts(grid, labels, placed, radius)  # robot 1 must stand and move
    for pose in table[1:robots]:  # keep those that fit with the ones kept so far
        apart = all(math.hypot(pose.x - p.x, pose.y - p.y) >= 2 * radius for p in placed)
        if apart and not _pose_problem(grid, pose, radius) and _regions(labels, spec, pose) & home:
            placed.append(pose)
    reachable = np.isin(labels, list(home))
    cells = np.flatnonzero(reachable & roomy if (reachable & roomy).any() else reachable)
    cells = rng.permutation(cells)  # the seed only breaks ties between equally good cells
    xs, ys = spec.point_of(*np.unravel_index(cells, spec.shape))
    least = 2 * radius + spec.resolution  # neighbours at least a cell apart, never touching
    spacing = max(NEAR_SPACING_M, least) if key == "near" else least
    # each cell's distance to the nearest robot placed so far, kept as a running minimum (one
    # pass per robot placed, not one per robot per placement: the minimum is exact either way)
    gaps = np.min([np.hypot(xs - p.x, ys - p.y) for p in placed], axis=0)
    to_first = np.hypot(xs - placed[0].x, ys - placed[0].y)  # "near" ranks by it
    while len(placed) < robots:
        if key == "far":  # farthest-point sampling
            score = np.where(gaps >= least, -gaps, np.inf)
        else:  # the cell nearest to robot 1 that keeps the spacing to everyone
            score = np.where(gaps >= spacing, to_first, np.inf)
        best = int(np.argmin(score))
        if np.isinf(score[best]) and spacing > least:
            spacing = least  # no room at the seed's spacing: pack tighter
        elif np.isinf(score[best]):
            raise StartError(
                f"cannot place {robots} robots of radius {radius:g} m: only {len(placed)} fit in "
                "the free space reachable from start pose 1"
            )
        else:
            placed.append(Pose(round(float(xs[best]), 6), round(float(ys[best]), 6), 0.0))
            gaps = np.minimum(gaps, np.hypot(xs - placed[-1].x, ys - placed[-1].y))
    return tuple(placed)


def resolve_starts(
    world: World, start: str, robots: int, radius: float, seed: int
) -> tuple[Pose, ...]:
    """The start poses of a team, checked: on the map, out of walls, apart and mutually reachable.

    Args:
        world: the world to start in.
        start: ``"near"``, ``"far"`` or explicit poses ``"x,y,yaw;..."`` (:func:`parse_poses`).
        robots: team size; explicit poses must give exactly this many.
        radius: robot disc radius [m].
        seed: seeds the placement rule used when the world has no table for this team size.

    "near"/"far" take the world's table when it is for ``robots`` robots (the seed's 3). Otherwise
    the usable table poses are kept (an imported map puts robot 1 near its free-space centroid) and
    the rest are placed on reachable free cells, preferably ``PLACE_CLEARANCE_M`` from walls:
    "near" packs them around robot 1, ``NEAR_SPACING_M`` apart if they fit; "far" spreads them by
    farthest-point sampling.

    Raises:
        StartError: a pose off the map, in a wall, overlapping another or unreachable; no room.
        InputError: malformed poses, team size or radius.
    """
    if isinstance(robots, bool) or not isinstance(robots, int | np.integer) or robots < 1:
        raise InputError(f"robots must be a whole number >= 1, not {robots!r}")
    if isinstance(radius, bool) or not isinstance(radius, int | float) or not 0 < radius < math.inf:
        raise InputError(f"robot radius must be a number > 0, not {radius!r}")
    grid = world.truth
    clear = clear_cells(grid.data == FREE, radius / grid.spec.resolution)
    labels, _ = label8(clear)
    key = start.strip().lower()
    if key in ("near", "far"):
        table = world.starts.get(key, ())
        if len(table) == robots:
            poses = tuple(table)
        else:
            poses = _place(grid, labels, key, table, robots, radius, np.random.default_rng(seed))
    else:
        poses = parse_poses(start)
        if len(poses) != robots:
            raise StartError(f"{len(poses)} start poses given for a team of {robots} robots")
    _check_starts(grid, labels, poses, radius)
    return poses
