"""Generated worlds for tests and benchmarks on maps nobody tuned on: buildings, loops, corridors.

Every generator is seeded and returns a ground-truth :class:`~mrexplore.grid.OccupancyMap` whose
free space is one 8-connected region (every room reachable), with the origin at the map's centre.

* :func:`building`: rooms and corridors. Corridors run on a grid (so the building has loops);
  the blocks between them are split into one or two rows of rooms of random widths, each with one
  door onto a corridor.
* :func:`loop`: a ring corridor around a solid core, where robots meet head-on.
* :func:`corridor`: one straight corridor.
"""

from __future__ import annotations

import numpy as np

from mrexplore.errors import InputError
from mrexplore.grid import FREE, OCCUPIED, GridSpec, OccupancyMap

RESOLUTION = 0.1  # [m] the seed maps' cell size (gmapping delta)


def _canvas(width_m: float, height_m: float, wall_m: float) -> tuple[np.ndarray, GridSpec, int]:
    if min(width_m, height_m) <= 4 * wall_m:
        raise InputError(f"generate: a {width_m:g} m x {height_m:g} m map is too small")
    cols, rows = round(width_m / RESOLUTION), round(height_m / RESOLUTION)
    spec = GridSpec(rows=rows, cols=cols, resolution=RESOLUTION, origin_x=-cols * RESOLUTION / 2,
                    origin_y=-rows * RESOLUTION / 2)
    wall = max(1, round(wall_m / RESOLUTION))
    data = np.full((rows, cols), FREE, dtype=np.int8)
    data[:wall, :] = data[-wall:, :] = data[:, :wall] = data[:, -wall:] = OCCUPIED
    return data, spec, wall


def _spans(total: int, low: int, high: int, rng: np.random.Generator) -> list[int]:
    """Cut ``total`` cells into spans of ``low``..``high`` cells (the last one absorbs the rest)."""
    spans, left = [], total
    while left > high:
        span = int(rng.integers(low, high + 1))
        if left - span < low:
            span = left - low
        spans.append(span)
        left -= span
    spans.append(left)
    return spans


def building(width_m: float = 60.0, height_m: float = 40.0, seed: int = 0, *,
             corridor_m: float = 2.0, room_m: tuple[float, float] = (4.0, 8.0),
             wall_m: float = 0.2, door_m: float = 1.0) -> OccupancyMap:
    """Rooms off a grid of corridors.

    Args:
        width_m, height_m: outer size [m].
        seed: the same seed gives the same building.
        corridor_m: corridor width [m].
        room_m: smallest and largest room side [m].
        wall_m: wall thickness [m].
        door_m: door width [m].
    """
    rng = np.random.default_rng(seed)
    data, spec, wall = _canvas(width_m, height_m, wall_m)
    cell = RESOLUTION
    corridor, door = round(corridor_m / cell), round(door_m / cell)
    lo, hi = round(room_m[0] / cell), round(room_m[1] / cell)
    if not 0 < door < lo or corridor < 1:
        raise InputError("generate: need 0 < door_m < smallest room side and corridor_m > 0")
    inner_rows, inner_cols = data.shape[0] - 2 * wall, data.shape[1] - 2 * wall
    # blocks of one or two rooms deep between corridors, along each axis
    band_rows = _spans(inner_rows - corridor, lo + corridor, 2 * hi + corridor, rng)
    band_cols = _spans(inner_cols - corridor, lo + corridor, 2 * hi + corridor, rng)
    r0 = wall + corridor
    for band_h in band_rows:
        c0 = wall + corridor
        block_h = band_h - corridor
        for band_w in band_cols:
            block_w = band_w - corridor
            _block(data, (r0, c0, block_h, block_w), wall, door, (lo, hi), rng)
            c0 += band_w
        r0 += band_h
    return OccupancyMap(data=data, spec=spec)


def _block(data: np.ndarray, box: tuple[int, int, int, int], wall: int, door: int,
           room: tuple[int, int], rng: np.random.Generator) -> None:
    """Walls around one block, split into rows of rooms, each room with a door onto a corridor."""
    r0, c0, h, w = box
    if h < room[0] or w < room[0]:
        return  # a sliver: leave it corridor
    data[r0:r0 + h, c0:c0 + w] = OCCUPIED
    rows = [(r0, h)] if h < 2 * room[0] else [(r0, h // 2), (r0 + h // 2, h - h // 2)]
    for k, (rr, rh) in enumerate(rows):
        cc = c0
        for rw in _spans(w, room[0], room[1], rng):
            data[rr + wall:rr + rh - wall, cc + wall:cc + rw - wall] = FREE  # the room
            lo_c = cc + wall + int(rng.integers(0, max(1, rw - 2 * wall - door)))
            if k == 0:  # doors of the first row face the corridor below, of the second above
                data[rr - 1:rr + wall + 1, lo_c:lo_c + door] = FREE
            else:
                data[rr + rh - wall - 1:rr + rh + 1, lo_c:lo_c + door] = FREE
            cc += rw


def loop(size_m: float = 25.0, corridor_m: float = 2.0, wall_m: float = 0.2) -> OccupancyMap:
    """A square ring corridor of ``corridor_m`` width around a solid core, ``size_m`` a side."""
    data, spec, wall = _canvas(size_m, size_m, wall_m)
    ring = wall + round(corridor_m / RESOLUTION)
    if 2 * ring >= min(data.shape):
        raise InputError(f"generate: a {corridor_m:g} m ring does not fit in {size_m:g} m")
    data[ring:-ring, ring:-ring] = OCCUPIED
    return OccupancyMap(data=data, spec=spec)


def corridor(length_m: float = 20.0, width_m: float = 2.0, wall_m: float = 0.2) -> OccupancyMap:
    """One straight corridor along x, ``length_m`` long and ``width_m`` wide inside its walls."""
    walls = 2 * max(1, round(wall_m / RESOLUTION)) * RESOLUTION
    data, spec, _ = _canvas(length_m + walls, width_m + walls, wall_m)
    return OccupancyMap(data=data, spec=spec)


GENERATORS = {"building": building, "loop": loop, "corridor": corridor}
