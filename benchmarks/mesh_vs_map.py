"""How much free space the Gazebo world has that its map_server map calls wall.

Run: ``python benchmarks/mesh_vs_map.py --stl blocks.stl --map blocks.yaml [--height 0.4]``

The thesis' explored ratio divides the known area of the merged gmapping map by the known area of
the world's map_server map (free + occupied). The Gazebo world itself is a mesh (for blocks,
``gazebo/models/blocks/meshes/blocks.stl`` in github:takoyakee/mrs_env_simulator, the map in its
``maps/blocks.{yaml,pgm}``). This script slices the mesh at the laser's height, rasterises the
slice at 0.02 m (even-odd rule over the slice's segments), keeps the free space connected to the
map's free cells, and reports, in m²: the map's free and occupied area, the mesh's solid area at
that height, its reachable free area, and how much of that free area lies in cells the map calls
occupied: space a robot in Gazebo can see as free that a map-based world does not have.
"""

from __future__ import annotations

import argparse
import struct
import sys
from pathlib import Path

import numpy as np
from scipy import ndimage

from mrexplore.grid import OCCUPIED
from mrexplore.world import read_map_yaml

FINE = 0.02  # [m] raster of the mesh slice


def read_stl(path: Path) -> np.ndarray:
    """Triangles (n, 3, 3) [m] of a binary STL file."""
    data = path.read_bytes()
    count = struct.unpack("<I", data[80:84])[0]
    if len(data) != 84 + 50 * count:
        sys.exit(f"error: {path} is not a binary STL file")
    kind = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    return np.frombuffer(data, dtype=kind, count=count, offset=84)["v"].astype(np.float64)


def slice_segments(triangles: np.ndarray, z: float) -> np.ndarray:
    """(m, 2, 2) segments where the plane at height ``z`` cuts the triangles."""
    segments = []
    for tri in triangles:
        points = []
        for a, b in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            if (a[2] - z) * (b[2] - z) < 0:
                s = (z - a[2]) / (b[2] - a[2])
                points.append(a[:2] + s * (b[:2] - a[:2]))
        if len(points) == 2:
            segments.append(points)
    return np.array(segments).reshape(-1, 2, 2)


def solid_raster(segments: np.ndarray, origin: tuple[float, float], shape: tuple[int, int]) -> np.ndarray:
    """Cells (row 0 at the bottom) inside the slice's closed outlines, by the even-odd rule."""
    x1, y1, x2, y2 = segments[:, 0, 0], segments[:, 0, 1], segments[:, 1, 0], segments[:, 1, 1]
    rows, cols = shape
    xs = origin[0] + (np.arange(cols) + 0.5) * FINE
    solid = np.zeros(shape, dtype=bool)
    for r in range(rows):
        y = origin[1] + (r + 0.5) * FINE
        cut = (y1 > y) != (y2 > y)
        xi = x1[cut] + (y - y1[cut]) * (x2[cut] - x1[cut]) / (y2[cut] - y1[cut])
        solid[r] = (xi[None, :] > xs[:, None]).sum(axis=1) % 2 == 1
    return solid


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--stl", type=Path, required=True)
    parser.add_argument("--map", type=Path, required=True, help="the map_server .yaml of the world")
    parser.add_argument("--height", type=float, default=0.4, help="slice height [m] (the laser's)")
    args = parser.parse_args()
    grid = read_map_yaml(args.map)
    spec = grid.spec
    k = round(spec.resolution / FINE)
    occupied = grid.data == OCCUPIED
    free = grid.data == 0
    solid = solid_raster(slice_segments(read_stl(args.stl), args.height),
                         (spec.origin_x, spec.origin_y), (spec.rows * k, spec.cols * k))
    labels, _ = ndimage.label(~solid)
    fine_free = np.kron(free, np.ones((k, k), dtype=bool)) & ~solid
    ids, counts = np.unique(labels[fine_free], return_counts=True)
    reach = labels == ids[np.argmax(counts)]
    in_walls = reach & np.kron(occupied, np.ones((k, k), dtype=bool))
    cell, fine = spec.resolution**2, FINE**2
    print(f"map: free {free.sum() * cell:.1f} m², occupied {occupied.sum() * cell:.1f} m² "
          f"(known {(free | occupied).sum() * cell:.1f} m²)")
    print(f"mesh at {args.height:g} m: solid {solid.sum() * fine:.1f} m², free and reachable "
          f"{reach.sum() * fine:.1f} m², of it in cells the map calls occupied "
          f"{in_walls.sum() * fine:.1f} m²")


if __name__ == "__main__":
    main()
