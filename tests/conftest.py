"""Shared fixtures. Keep this file small: helpers used by one module belong in its test file."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import settings

from mrexplore.grid import FREE, OCCUPIED, GridSpec

# No example database: property tests must not write into the working tree (.hypothesis/).
settings.register_profile("mrexplore", database=None)
settings.load_profile("mrexplore")


@pytest.fixture
def room() -> tuple[np.ndarray, GridSpec]:
    """A known 4 m x 3 m room (0.1 m cells, origin at (0, 0)): free inside a one-cell wall."""
    spec = GridSpec(rows=30, cols=40, resolution=0.1, origin_x=0.0, origin_y=0.0)
    grid = np.full(spec.shape, FREE, dtype=np.int8)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = OCCUPIED
    return grid, spec
