"""Small image operations on grids: distance transform, connected components, dilation.

The distance transform and the labelling are compiled (``_kernels.pyx``) so that a run does not
import ``scipy.ndimage``, whose import alone costs about a third of a second: too much for a run
that takes one or two seconds. The tests check both against ``scipy.ndimage``.
"""

from __future__ import annotations

import numpy as np

from mrexplore import _kernels


def distance_to(feature: np.ndarray) -> np.ndarray:
    """float64 (rows, cols): Euclidean distance [cells] from each cell centre to the nearest
    True cell centre of ``feature`` (0 on it; ``inf`` everywhere when there is none).

    Examples:
        >>> distance_to(np.array([[True, False, False]]))
        array([[0., 1., 2.]])
    """
    return _kernels.distance_to(np.ascontiguousarray(feature, dtype=np.uint8))


def label8(mask: np.ndarray) -> tuple[np.ndarray, int]:
    """8-connected components of ``mask``: int32 labels 1..n in raster order (0 = background), n.

    The same labels as ``scipy.ndimage.label(mask, structure=np.ones((3, 3)))``.
    """
    return _kernels.label8(np.ascontiguousarray(mask, dtype=np.uint8))


def dilate8(mask: np.ndarray) -> np.ndarray:
    """bool: ``mask`` grown by one cell in all 8 directions (cells off the grid count as False)."""
    padded = np.pad(mask.astype(bool), 1)
    out = np.zeros(mask.shape, dtype=bool)
    rows, cols = mask.shape
    for dr in (0, 1, 2):
        for dc in (0, 1, 2):
            out |= padded[dr:dr + rows, dc:dc + cols]
    return out


def sliding_any(mask: np.ndarray, width: int) -> np.ndarray:
    """bool: True where any cell in a centred window of odd ``width`` along axis 1 is True.

    The window is clipped at the grid's edges (like ``maximum_filter1d`` with zero padding).
    """
    half = width // 2
    counts = np.cumsum(np.pad(mask.astype(np.int64), ((0, 0), (half + 1, half))), axis=1)
    return (counts[:, width:] - counts[:, :-width]) > 0
