"""Ground-truth worlds: the built-in maps, map_server I/O, area stats and start poses.

The built-in worlds re-draw the seed thesis' Gazebo worlds (blocks, maze, office, warehouse) as
short lists of primitives in metres, in ``worlds_data/<name>.txt`` (see :func:`_parse_world_text`).
Imported maps use the ROS map_server format: a ``.yaml`` naming a PGM/PNG image. Image row 0 is the
*top* (max y) while grid row 0 is the *south* edge (:mod:`mrexplore.grid`); the one flip between
the two is here, in :func:`read_map_yaml` and :func:`write_map`.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
from PIL import Image, UnidentifiedImageError

from mrexplore.errors import InputError, MapError, StartError
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, OccupancyMap, Pose
from mrexplore.imaging import distance_to, label8, sliding_any
from mrexplore.params import did_you_mean

BUILTIN_WORLDS: tuple[str, ...] = ("blocks", "maze", "office", "warehouse")

# map_saver (noetic): cells 0..25 are saved free 254, >= 65 occupied 0, the rest unknown 205; read
# back with its thresholds 0.65 / 0.196 (205 -> p = 0.19608 > 0.196: unknown), they round-trip.
SAVE_FREE, SAVE_OCCUPIED, SAVE_UNKNOWN = 254, 0, 205
SAVER_FREE_MAX, SAVER_OCCUPIED_MIN = 25, 65
SAVE_OCCUPIED_THRESH, SAVE_FREE_THRESH = 0.65, 0.196

NEAR_SPACING_M = 1.0  # the seed's "near" configurations put neighbouring robots 1 m apart
PLACE_CLEARANCE_M = 0.55  # placed robots prefer cells this far from walls (move_base's inflation)


def _poses(*triples: tuple[float, float, float]) -> tuple[Pose, ...]:
    return tuple(Pose(float(x), float(y), float(yaw)) for x, y, yaw in triples)


# Start poses (x, y, yaw) of robots 1, 2, 3 from the seed's init scripts (DESIGN.md); blocks-far
# uses the thesis' yaw -pi/2 (its Fig. B1(b)) rather than the scripts' 0.
_SEED_STARTS: dict[str, dict[str, tuple[Pose, ...]]] = {
    "blocks": {"near": _poses((0, 0, 0), (0, -1, 0), (0, 1, 0)),
               "far": _poses((0, 0, 0), (-6, 11, -math.pi / 2), (6, 11, -math.pi / 2))},
    "maze": {"near": _poses((0, 0, 0), (-1, 0, 0), (1, 0, 0)),
             "far": _poses((0, 0, 0), (12, 6, 0), (-12, 6, 0))},
    "office": {"near": _poses((0, 0, 0), (0, -1, 0), (0, 1, 0)),
               "far": _poses((0, 0, 0), (-4, -9, 0), (5, 8, 0))},
    "warehouse": {"near": _poses((0, 0, 0), (-2, 0, 0), (1, 0, 0)),
                  "far": _poses((0, 0, 0), (-6, -11, 0), (5, 10, 0))},
}  # fmt: skip


@dataclass(frozen=True)
class World:
    """A ground-truth map with its named start configurations.

    Attributes:
        name: ``"office"`` etc. for built-ins, the yaml file stem for imported maps.
        truth: int8 grid of FREE / OCCUPIED (and UNKNOWN in imported maps), row 0 = south.
        starts: ``{"near": poses, "far": poses}`` (3 robots) for built-ins, ``{}`` otherwise.
        source: ``"builtin"`` or the yaml path.
    """

    name: str
    truth: OccupancyMap
    starts: dict[str, tuple[Pose, ...]]
    source: str


# --------------------------------------------------------------------------------------------------
# Built-in worlds


def _parse_world_text(text: str, where: str) -> OccupancyMap:
    """Rasterise a world description into a FREE/OCCUPIED grid.

    Format: one statement per line, ``#`` starts a comment, lengths in metres::

        size 15 25               # width height of the map
        resolution 0.1           # cell size
        origin -7.5 -12.5        # world (x, y) of the map's lower-left corner
        frame x0 y0 x1 y1 t      # walls t thick just inside the box [x0, x1] x [y0, y1]
        rect x0 y0 x1 y1         # a filled axis-aligned box
        disc cx cy r             # a filled disc

    Rule: a cell is occupied when its *centre* lies inside or on a primitive, so a box whose edges
    lie on cell edges covers exactly the cells inside it.
    """
    arity = {"size": 2, "resolution": 1, "origin": 2, "frame": 5, "rect": 4, "disc": 3}
    header: dict[str, list[float]] = {}
    shapes: list[tuple[str, list[float]]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        words = line.split("#", 1)[0].split()
        here = f"{where} line {number}"
        if not words:
            continue
        if words[0] not in arity:
            raise MapError(f"{here}: unknown statement {words[0]!r}{did_you_mean(words[0], arity)}")
        try:
            values = [float(w) for w in words[1:]]
        except ValueError:
            values = []
        if len(values) != arity[words[0]] or not all(map(math.isfinite, values)):
            raise MapError(f"{here}: {words[0]} needs {arity[words[0]]} numbers, got {words[1:]}")
        if words[0] in ("rect", "frame") and (values[2] < values[0] or values[3] < values[1]):
            raise MapError(f"{here}: {words[0]} needs x0 <= x1 and y0 <= y1")
        if words[0] in ("size", "resolution", "origin"):
            header[words[0]] = values
        else:
            shapes.append((words[0], values))
    missing = [key for key in ("size", "resolution", "origin") if key not in header]
    if missing:
        raise MapError(f"{where}: no '{missing[0]}' line")
    (width, height), (res,), (ox, oy) = header["size"], header["resolution"], header["origin"]
    rows, cols = round(height / res) if res > 0 else 0, round(width / res) if res > 0 else 0
    if min(rows, cols) < 1 or abs(rows * res - height) + abs(cols * res - width) > 1e-6:
        raise MapError(f"{where}: size {width:g} x {height:g} m is not whole {res:g} m cells")
    xs = ox + (np.arange(cols) + 0.5) * res  # cell centres [m]
    ys = oy + (np.arange(rows) + 0.5) * res
    eps = 1e-9  # centres are never on a 0.1 m edge; eps only absorbs float noise

    def box(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
        in_y = (ys >= y0 - eps) & (ys <= y1 + eps)
        return in_y[:, None] & ((xs >= x0 - eps) & (xs <= x1 + eps))[None, :]

    occupied = np.zeros((rows, cols), dtype=bool)
    for keyword, v in shapes:
        if keyword == "disc":
            occupied |= (ys[:, None] - v[1]) ** 2 + (xs[None, :] - v[0]) ** 2 <= v[2] ** 2 + eps
        elif keyword == "rect":
            occupied |= box(*v)
        else:  # frame: the box minus its inside, shrunk by t (2 eps keep the inner edge closed)
            t = v[4] + 2 * eps
            occupied |= box(*v[:4]) & ~box(v[0] + t, v[1] + t, v[2] - t, v[3] - t)
    spec = GridSpec(rows=rows, cols=cols, resolution=res, origin_x=ox, origin_y=oy)
    return OccupancyMap(data=np.where(occupied, OCCUPIED, FREE).astype(np.int8), spec=spec)


def _builtin_world(name: str) -> World:
    where = f"worlds_data/{name}.txt"
    text = resources.files("mrexplore").joinpath("worlds_data", f"{name}.txt").read_text("utf-8")
    truth = _parse_world_text(text, where)
    return World(name=name, truth=truth, starts=dict(_SEED_STARTS[name]), source="builtin")


def load_world(name_or_path: str | Path) -> World:
    """A built-in world by name, or an imported map_server map by the path of its ``.yaml``.

    Raises:
        InputError: an unknown name (with a "did you mean").
        MapError: an imported map that is missing or malformed.
    """
    text = str(name_or_path)
    if text in BUILTIN_WORLDS:
        return _builtin_world(text)
    path = Path(text)
    if path.suffix.lower() in (".yaml", ".yml") or path.is_file() or "/" in text or "\\" in text:
        return World(name=path.stem, truth=read_map_yaml(path), starts={}, source=str(path))
    hint = did_you_mean(text, BUILTIN_WORLDS)
    if not hint:
        hint = f" (built-in worlds: {', '.join(BUILTIN_WORLDS)}; or a path to a map_server .yaml)"
    raise InputError(f"unknown world {text!r}{hint}")


# --------------------------------------------------------------------------------------------------
# map_server files


def _meta_number(meta: dict, key: str, where: str, default: float | None = None) -> float:
    value = meta.get(key, default)
    if value is None:
        raise MapError(f"{where}: no '{key}' given")
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise MapError(f"{where}: '{key}' must be a number, not {value!r}")
    return float(value)


def _map_meta(meta: dict, where: str) -> tuple[str, float, float, float, bool, float, float]:
    """Checked ``(image, resolution, origin_x, origin_y, negate, occupied_th, free_th)``."""
    image = meta.get("image")
    if not isinstance(image, str) or not image.strip():
        raise MapError(f"{where}: no 'image' given (the file name of the PGM/PNG)")
    res = _meta_number(meta, "resolution", where)
    if res <= 0:
        raise MapError(f"{where}: 'resolution' must be > 0, not {res:g}")
    origin = meta.get("origin")
    if not isinstance(origin, list) or len(origin) not in (2, 3):
        raise MapError(f"{where}: 'origin' must be [x, y, yaw], not {origin!r}")
    ox, oy, yaw = (_meta_number({"origin": v}, "origin", where) for v in [*origin, 0.0][:3])
    if yaw != 0.0:
        raise MapError(f"{where}: origin yaw {yaw:g} is not supported (only unrotated maps)")
    negate = meta.get("negate", 0)
    if negate not in (0, 1):
        raise MapError(f"{where}: 'negate' must be 0 or 1, not {negate!r}")
    occupied = _meta_number(meta, "occupied_thresh", where, SAVE_OCCUPIED_THRESH)
    free = _meta_number(meta, "free_thresh", where, SAVE_FREE_THRESH)
    if not 0.0 <= free <= occupied <= 1.0:
        raise MapError(
            f"{where}: bad thresholds free_thresh {free:g}, occupied_thresh {occupied:g} "
            "(need 0 <= free_thresh <= occupied_thresh <= 1)"
        )
    if meta.get("mode", "trinary") != "trinary":
        raise MapError(f"{where}: mode {meta['mode']!r} is not supported (only 'trinary')")
    return image.strip(), res, ox, oy, bool(negate), occupied, free


def _read_grey(path: Path, where: str) -> np.ndarray:
    """Grey levels ``(H, W)`` 0..255 of an 8-bit image, row 0 at the top (colour: band mean)."""
    name = f"image {str(path)!r}"
    try:
        with Image.open(path) as img:
            img.load()
            mode = img.mode
            usable = (
                img
                if mode in ("L", "LA", "RGB", "RGBA") or mode[0] in "IF"
                else img.convert("RGBA")
            )
            pixels, bands = np.asarray(usable, dtype=np.float64), usable.getbands()
    except FileNotFoundError:
        raise MapError(f"{where}: {name} not found") from None
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as exc:
        raise MapError(f"{where}: {name} is truncated or unreadable ({exc})") from None
    if mode.startswith(("I", "F")):
        raise MapError(f"{where}: {name} has {mode} pixels (only 8-bit images)")
    if pixels.ndim == 3:  # map_server averages the colour channels and ignores alpha (trinary)
        pixels = pixels[:, :, [i for i, band in enumerate(bands) if band != "A"]].mean(axis=2)
    return pixels


def read_map_yaml(path: Path | str) -> OccupancyMap:
    """Read a map_server map (``.yaml`` + PGM/PNG image), thresholded as map_server does.

    A pixel ``v`` has occupancy ``p = (255 - v) / 255`` (``v / 255`` if ``negate`` is 1): occupied
    if ``p > occupied_thresh``, free if ``p < free_thresh``, else unknown (mode ``trinary``, the
    only one supported). ``image`` is relative to the yaml's folder; ``negate``,
    ``occupied_thresh`` and ``free_thresh`` default to map_saver's 0, 0.65 and 0.196.

    Raises:
        MapError: naming the file and the problem, for anything that is not a readable map.
    """
    path = Path(path)
    where = f"map {str(path)!r}"
    import yaml  # only map and scenario files need it

    try:
        meta = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise MapError(f"{where}: file not found") from None
    except yaml.YAMLError as exc:
        raise MapError(f"{where}: not valid YAML ({' '.join(str(exc).split())})") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise MapError(f"{where}: cannot be read ({exc})") from None
    if not isinstance(meta, dict):
        raise MapError(f"{where}: not a map_server YAML mapping (image, resolution, origin, ...)")
    image, res, ox, oy, negate, occupied_thresh, free_thresh = _map_meta(meta, where)
    grey = _read_grey(path.parent / image, where)
    p = grey / 255.0 if negate else (255.0 - grey) / 255.0
    data: np.ndarray = np.full(grey.shape, UNKNOWN, dtype=np.int8)
    data[p > occupied_thresh] = OCCUPIED
    data[p < free_thresh] = FREE
    rows, cols = data.shape
    spec = GridSpec(rows=rows, cols=cols, resolution=res, origin_x=ox, origin_y=oy)
    return OccupancyMap(data=np.ascontiguousarray(data[::-1]), spec=spec)  # the one flip


def write_map(stem: Path | str, grid: OccupancyMap) -> tuple[Path, Path]:
    """Write ``stem.pgm`` (P5) + ``stem.yaml`` as map_saver does; returns both paths.

    A FREE/OCCUPIED/UNKNOWN grid reads back from :func:`read_map_yaml` unchanged.
    """
    stem = Path(stem)
    if stem.suffix.lower() in (".pgm", ".yaml", ".yml"):
        stem = stem.with_suffix("")
    pgm, yml = stem.with_name(stem.name + ".pgm"), stem.with_name(stem.name + ".yaml")
    spec, values = grid.spec, grid.data
    pixels = np.full(values.shape, SAVE_UNKNOWN, dtype=np.uint8)
    pixels[(values >= 0) & (values <= SAVER_FREE_MAX)] = SAVE_FREE
    pixels[values >= SAVER_OCCUPIED_MIN] = SAVE_OCCUPIED
    header = f"P5\n# CREATOR: mrexplore {spec.resolution:.3f} m/pix\n{spec.cols} {spec.rows}\n255\n"
    pgm.parent.mkdir(parents=True, exist_ok=True)
    pgm.write_bytes(header.encode("ascii") + np.ascontiguousarray(pixels[::-1]).tobytes())
    image = pgm.name if re.fullmatch(r"[\w.\-]+", pgm.name, re.ASCII) else json.dumps(pgm.name)
    res, ox, oy = float(spec.resolution), float(spec.origin_x), float(spec.origin_y)
    yml.write_text(
        f"image: {image}\nresolution: {res!r}\norigin: [{ox!r}, {oy!r}, 0.0]\nnegate: 0\n"
        f"occupied_thresh: {SAVE_OCCUPIED_THRESH}\nfree_thresh: {SAVE_FREE_THRESH}\n",
        encoding="utf-8",
    )
    return pgm, yml


def world_stats(grid: OccupancyMap) -> dict[str, float]:
    """Areas [m^2], the thesis' env_stats rule: free cells, occupied cells, all cells x res^2."""
    cell = grid.spec.resolution**2
    free, occupied = (int(np.count_nonzero(grid.data == v)) for v in (FREE, OCCUPIED))
    return {
        "Free_Area": round(free * cell, 6),
        "Occupied_Area": round(occupied * cell, 6),
        "Total_Area": round(grid.spec.rows * grid.spec.cols * cell, 6),
    }


def list_worlds() -> list[dict]:
    """One row per built-in world: name, size_m (w, h), cells (rows, cols), resolution, areas."""
    rows = []
    for name in BUILTIN_WORLDS:
        truth = _builtin_world(name).truth
        spec = truth.spec
        size = (round(spec.width_m, 6), round(spec.height_m, 6))
        rows.append(
            {"name": name, "size_m": size, "cells": spec.shape, "resolution": spec.resolution}
            | world_stats(truth)
        )
    return rows


# --------------------------------------------------------------------------------------------------
# Start poses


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
    while len(placed) < robots:
        gaps = np.min([np.hypot(xs - p.x, ys - p.y) for p in placed], axis=0)
        if key == "far":  # farthest-point sampling
            score = np.where(gaps >= least, -gaps, np.inf)
        else:  # the cell nearest to robot 1 that keeps the spacing to everyone
            score = np.where(gaps >= spacing, np.hypot(xs - placed[0].x, ys - placed[0].y), np.inf)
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
