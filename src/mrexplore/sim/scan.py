"""A scan, as every sensor returns it and the mapper integrates it."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Scan(NamedTuple):
    """One scan: sensor position [m], beam angles [rad] (world frame) and ranges [m] (inf: none)."""

    x: float
    y: float
    angles: np.ndarray
    ranges: np.ndarray
