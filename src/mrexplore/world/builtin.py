"""Built-in worlds: the thesis' four Gazebo worlds re-drawn as short text files of primitives.

The built-in worlds re-draw the seed thesis' Gazebo worlds (blocks, maze, office, warehouse) as
short lists of primitives in metres, in ``world/data/<name>.txt`` (see :func:`_parse_world_text`).
Imported maps use the ROS map_server format (:mod:`mrexplore.world.mapserver`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from mrexplore.errors import InputError, MapError
from mrexplore.grid import FREE, OCCUPIED, GridSpec, OccupancyMap, Pose
from mrexplore.params import did_you_mean
from mrexplore.world.mapserver import read_map_yaml

BUILTIN_WORLDS: tuple[str, ...] = ("blocks", "maze", "office", "warehouse")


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
    where = f"world/data/{name}.txt"
    text = resources.files("mrexplore").joinpath("world", "data", f"{name}.txt").read_text("utf-8")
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
