"""Frontier cells and clusters (Yamauchi 1998): free cells that touch unknown space.

A *frontier cell* is a free cell with at least one 4-neighbour that is unknown. Frontier clusters
are the 8-connected components of frontier cells.
"""

from __future__ import annotations

import numpy as np

from mrexplore import _kernels
from mrexplore.grid import FREE, UNKNOWN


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

    One compiled call (``_kernels.frontier_labels``): the cells of :func:`frontier_mask`, the
    labels of :func:`mrexplore.imaging.label8`, the small clusters dropped and the others
    numbered 1..n in the order of their labels (the numpy version is ``tests/reference.py``'s
    ``frontier_clusters_reference``; the tests hold them equal).

    Returns:
        ``(labels, n)``: int32 (rows, cols) with 1..n for the kept clusters, 0 elsewhere.
    """
    return _kernels.frontier_labels(np.ascontiguousarray(grid, dtype=np.int8), int(min_size))
