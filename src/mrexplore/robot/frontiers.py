"""Frontier cells and clusters (Yamauchi 1998): free cells that touch unknown space.

A *frontier cell* is a free cell with at least one 4-neighbour that is unknown. Frontier clusters
are the 8-connected components of frontier cells.
"""

from __future__ import annotations

import numpy as np

from mrexplore.grid import FREE, UNKNOWN
from mrexplore.imaging import label8


def frontier_mask(grid: np.ndarray) -> np.ndarray:
    """bool (rows, cols): free cells with an unknown 4-neighbour (cells off the grid do not count).

    Examples:
        >>> g = np.array([[0, 0, -1], [0, 100, -1]], dtype=np.int8)
        >>> frontier_mask(g).astype(int)
        array([[0, 1, 0],
               [0, 0, 0]])
    """
    unknown = grid == UNKNOWN
    touch = np.zeros_like(unknown)
    touch[1:, :] |= unknown[:-1, :]
    touch[:-1, :] |= unknown[1:, :]
    touch[:, 1:] |= unknown[:, :-1]
    touch[:, :-1] |= unknown[:, 1:]
    return (grid == FREE) & touch


def frontier_clusters(grid: np.ndarray, min_size: int = 1) -> tuple[np.ndarray, int]:
    """Label the 8-connected frontier clusters of at least ``min_size`` cells.

    Returns:
        ``(labels, n)``: int32 (rows, cols) with 1..n for the kept clusters, 0 elsewhere.
    """
    labels, n = label8(frontier_mask(grid))
    if n == 0:
        return labels.astype(np.int32), 0
    sizes = np.bincount(labels.ravel())
    keep = sizes >= min_size
    keep[0] = False
    relabel = np.zeros(n + 1, dtype=np.int32)
    relabel[keep] = np.arange(1, int(keep.sum()) + 1, dtype=np.int32)
    return relabel[labels], int(keep.sum())
