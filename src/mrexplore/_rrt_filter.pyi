"""Type stubs of the compiled rrt filter kernels (see _rrt_filter.pyx)."""

import numpy as np

def mean_shift(X: np.ndarray, bandwidth: float, max_iter: int, stop: float
               ) -> tuple[np.ndarray, np.ndarray]: ...
def near_obstacle(grid: np.ndarray, ox: float, oy: float, res: float, points: np.ndarray,
                  offsets: np.ndarray) -> np.ndarray: ...
