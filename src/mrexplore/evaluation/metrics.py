"""The evaluator's functions: explorable cells, completeness, overlap, accuracy, the trace.

Pure functions of maps, truth and trace; :mod:`mrexplore.evaluation.record` defines each metric
of a run from them. Only the evaluator and the simulator read the ground truth.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mrexplore.grid import FREE, OCCUPIED, UNKNOWN
from mrexplore.imaging import dilate8, label8

NOT_EXPLORABLE = -2  # Explorable.target outside the explorable cells: equal to no map value

THRESHOLDS = (0.5, 0.75, 0.9, 0.95, 0.99)


def explorable_mask(truth: np.ndarray, start_cells: list[tuple[int, int]]) -> np.ndarray:
    """bool (rows, cols): what a perfect explorer could map from the starts.

    Free truth cells 8-connected to a start cell, plus the occupied cells 8-adjacent to them.
    """
    free = truth == FREE
    labels, _ = label8(free)
    start_labels = {int(labels[r, c]) for r, c in start_cells if labels[r, c] > 0}
    reachable = np.isin(labels, sorted(start_labels)) if start_labels else np.zeros_like(free)
    walls = dilate8(reachable) & (truth == OCCUPIED)
    return reachable | walls


@dataclass(frozen=True)
class Explorable:
    """The explorable cells of a world and start set, flattened for fast completeness checks."""

    index: np.ndarray  # int64 (n,) flat indices
    truth_values: np.ndarray  # int8 (n,)
    # int8 (rows, cols): the truth at the explorable cells, NOT_EXPLORABLE (no map value) elsewhere
    target: np.ndarray

    @classmethod
    def of(cls, truth: np.ndarray, start_cells: list[tuple[int, int]]) -> Explorable:
        mask = explorable_mask(truth, start_cells)
        index = np.flatnonzero(mask)
        target = np.where(mask, truth, NOT_EXPLORABLE).astype(np.int8)
        return cls(index=index, truth_values=truth.ravel()[index], target=target)

    @property
    def count(self) -> int:
        return int(self.index.size)

    def correct(self, merged: np.ndarray) -> int:
        """Explorable cells that ``merged`` knows with the right state."""
        return int(np.count_nonzero(merged.ravel()[self.index] == self.truth_values))

    def correct_part(self, part: np.ndarray, rows: slice, cols: slice) -> int:
        """:meth:`correct` of a map on the truth's grid that holds ``part`` at the cells
        ``[rows, cols]`` and is unknown elsewhere (no explorable cell is unknown in the truth),
        by one dense comparison instead of a gather (the same count)."""
        return int(np.count_nonzero(part == self.target[rows, cols]))

    def completeness(self, merged: np.ndarray) -> float:
        return self.correct(merged) / self.count if self.count else 0.0


def known_cells(grid: np.ndarray) -> int:
    return int(np.count_nonzero(grid != UNKNOWN))


def map_accuracy(merged: np.ndarray, truth: np.ndarray) -> float:
    """Known merged cells (over known truth) whose state matches the truth / those cells."""
    known = (merged != UNKNOWN) & (truth != UNKNOWN)
    n = int(np.count_nonzero(known))
    return float(np.count_nonzero(merged[known] == truth[known]) / n) if n else 0.0


def map_overlap(robot_maps: list[np.ndarray], merged: np.ndarray) -> dict[str, float]:
    """Thesis Appendix C: the share of known cells known by two or more robots with the same value.

    A cell of robot map ``i`` is an overlap when another robot's map holds the same known value
    there; a merged cell is an overlap when two robot maps agree on it and it is known in the
    merged map. Each ratio divides by that map's known cells.
    """
    n = len(robot_maps)
    overlap = [np.zeros(merged.shape, dtype=bool) for _ in range(n)]
    merged_overlap = np.zeros(merged.shape, dtype=bool)
    for i in range(n):
        known_i = robot_maps[i] != UNKNOWN
        for j in range(i + 1, n):
            same = known_i & (robot_maps[i] == robot_maps[j])
            overlap[i] |= same
            overlap[j] |= same
            merged_overlap |= same
    out = {}
    for i in range(n):
        known = known_cells(robot_maps[i])
        out[f"robot_{i + 1}"] = float(np.count_nonzero(overlap[i]) / known) if known else 0.0
    merged_known = merged != UNKNOWN
    total = int(np.count_nonzero(merged_known))
    out["merged"] = float(np.count_nonzero(merged_overlap & merged_known) / total) if total else 0.0
    return out


@dataclass
class Trace:
    """Time series sampled at the evaluator rate."""

    n_robots: int
    time: list[float] = field(default_factory=list)
    completeness: list[float] = field(default_factory=list)
    explored_area: list[float] = field(default_factory=list)
    thesis_ratio: list[float] = field(default_factory=list)
    poses: list[tuple[float, ...]] = field(default_factory=list)  # x1, y1, yaw1, x2, ...
    distances: list[tuple[float, ...]] = field(default_factory=list)
    # columns a condition adds (pose error under drift ...), one value per sample, after the rest
    extra: dict[str, list[float]] = field(default_factory=dict)

    def add(self, t: float, completeness: float, area: float, ratio: float,
            poses: list[tuple[float, float, float]], distances: list[float]) -> None:
        self.time.append(t)
        self.completeness.append(completeness)
        self.explored_area.append(area)
        self.thesis_ratio.append(ratio)
        self.poses.append(tuple(v for pose in poses for v in pose))
        self.distances.append(tuple(distances))

    def add_extra(self, values: dict[str, float]) -> None:
        """The extra columns of the sample just added (every sample has the same ones)."""
        for name, value in values.items():
            self.extra.setdefault(name, []).append(value)

    def columns(self) -> list[str]:
        cols = ["time_s", "completeness", "explored_area_m2", "thesis_explored_ratio"]
        for i in range(1, self.n_robots + 1):
            cols += [f"r{i}_x", f"r{i}_y", f"r{i}_yaw", f"r{i}_dist_m"]
        return cols + list(self.extra)

    def rows(self) -> list[list[float]]:
        out = []
        for k, t in enumerate(self.time):
            row = [t, self.completeness[k], self.explored_area[k], self.thesis_ratio[k]]
            for i in range(self.n_robots):
                row += [*self.poses[k][3 * i:3 * i + 3], self.distances[k][i]]
            out.append(row + [values[k] for values in self.extra.values()])
        return out


def time_to(trace: Trace, threshold: float) -> float | None:
    """First evaluator time [s] at which completeness >= threshold, or None."""
    for t, c in zip(trace.time, trace.completeness, strict=True):
        if c >= threshold:
            return t
    return None
