"""What the rrt strategy saw and decided, written as data and pictures (``--debug DIR``).

Files under the debug folder:

* ``rrt_assignments.csv``: one row per goal sent: time [s], robot (1-based), x, y [m], kind
  (``startup`` or ``auction``);
* ``rrt_snapshots.csv``: one row per snapshot: time, tree sizes, points detected since the last
  snapshot, store size, published centres;
* ``rrt_NNNN.npz``: the snapshot's arrays: trees (``global_vertices``, ``global_parents``,
  ``local{i}_vertices``, ``local{i}_parents``; parent -1 is a root), ``detected`` (points since
  the last snapshot, at most ``MAX_DETECTED``), ``store``, ``published``, ``assigned``, ``poses``;
* ``rrt_NNNN.png``: the same over the merged map.

A snapshot is taken every ``every`` simulated seconds, so the cost stays bounded on long runs.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from mrexplore.grid import OCCUPIED, UNKNOWN, GridSpec
from mrexplore.strategies.base import Observation


class RRTParts(Protocol):
    """What the writer reads of an :class:`~mrexplore.strategies.rrt.strategy.RRTExploration`."""

    detections: np.ndarray
    global_tree: Any
    local_trees: list
    filter: Any
    assigner: Any

MAX_DETECTED = 20000  # detections kept per snapshot (early on the trees find ~400 per second)


class RRTDebugWriter:
    """Collects detections and assignments, and writes a snapshot every ``every`` seconds."""

    def __init__(self, out_dir: Path, every: float) -> None:
        self.out_dir = Path(out_dir)
        self.every = float(every)
        self.reset()

    def reset(self) -> None:
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self._next = -np.inf
        self._count = 0
        self._detected: list[np.ndarray] = []
        self._n_detected = 0
        self._assignments = self.out_dir / "rrt_assignments.csv"
        self._snapshots = self.out_dir / "rrt_snapshots.csv"
        self._write_row(self._assignments, ["time_s", "robot", "x", "y", "kind"], mode="w")
        self._write_row(self._snapshots, ["time_s", "snapshot", "global_vertices",
                                          "local_vertices", "detected", "store", "published"],
                        mode="w")

    def observe(self, strategy: RRTParts, obs: Observation, goals: dict) -> None:
        """Record one decide call; write a snapshot when one is due."""
        if len(strategy.detections):
            self._n_detected += len(strategy.detections)
            kept = sum(len(d) for d in self._detected)
            if kept < MAX_DETECTED:
                self._detected.append(strategy.detections[: MAX_DETECTED - kept].copy())
        assigner = strategy.assigner
        auctioned = assigner.history[-1] if assigner is not None and assigner.history else None
        for robot, point in sorted(goals.items()):
            won = auctioned is not None and auctioned[0] == obs.time and auctioned[1] == robot
            self._write_row(self._assignments, [f"{obs.time:.2f}", robot + 1, f"{point.x:.4f}",
                                                f"{point.y:.4f}", "auction" if won else "startup"])
        if obs.time + 1e-9 >= self._next:
            self._snapshot(strategy, obs)
            self._next = obs.time + self.every

    def _snapshot(self, strategy: RRTParts, obs: Observation) -> None:
        self._count += 1
        data = self._arrays(strategy, obs)
        stem = self.out_dir / f"rrt_{self._count:04d}"
        arrays: dict[str, Any] = data  # savez's **kwds share a namespace with allow_pickle
        np.savez_compressed(stem.with_suffix(".npz"), **arrays)
        local = sum(len(data[f"local{i}_vertices"]) for i in range(len(strategy.local_trees)))
        self._write_row(self._snapshots, [
            f"{obs.time:.2f}", self._count, len(data["global_vertices"]), local,
            self._n_detected, len(data["store"]), len(data["published"])])
        draw_snapshot(stem.with_suffix(".png"), obs.merged, obs.spec, data, obs.time)
        self._detected, self._n_detected = [], 0

    def _arrays(self, strategy: RRTParts, obs: Observation) -> dict[str, np.ndarray]:
        assert strategy.global_tree is not None and strategy.filter is not None
        assert strategy.assigner is not None
        data = {
            "time": np.array(obs.time),
            "global_vertices": strategy.global_tree.vertices.copy(),
            "global_parents": strategy.global_tree.parents.copy(),
            "detected": np.concatenate(self._detected) if self._detected else np.zeros((0, 2)),
            "store": strategy.filter.store.copy(),
            "published": strategy.filter.published.copy(),
            "assigned": strategy.assigner.assigned.copy(),
            "poses": np.array([tuple(p) for p in obs.poses], dtype=float),
        }
        for i, tree in enumerate(strategy.local_trees):
            data[f"local{i}_vertices"] = tree.vertices.copy()
            data[f"local{i}_parents"] = tree.parents.copy()
        return data

    @staticmethod
    def _write_row(path: Path, row: list, mode: str = "a") -> None:
        with path.open(mode, newline="") as handle:
            csv.writer(handle).writerow(row)


def _segments(vertices: np.ndarray, parents: np.ndarray) -> list[np.ndarray]:
    """Tree edges as a list of (2, 2) segments ``[parent_xy, child_xy]``."""
    child = np.flatnonzero(parents >= 0)
    return list(np.stack([vertices[parents[child]], vertices[child]], axis=1))


def draw_snapshot(path: Path, merged: np.ndarray, spec: GridSpec, data: dict, time: float) -> None:
    """A PNG of the merged map with trees, detections, store, published centres and goals."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure

    x0, x1, y0, y1 = spec.bounds
    width = 8.0
    height = min(max(3.0, width * (y1 - y0) / max(x1 - x0, 1e-9)), 16.0)
    fig = Figure(figsize=(width, height), dpi=100, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    shade = np.full(merged.shape, 0.6)
    shade[merged == OCCUPIED] = 0.0
    shade[(merged != OCCUPIED) & (merged != UNKNOWN)] = 1.0
    ax.imshow(shade, cmap="gray", vmin=0, vmax=1, origin="lower", extent=(x0, x1, y0, y1),
              interpolation="nearest")
    ax.add_collection(LineCollection(_segments(data["global_vertices"], data["global_parents"]),
                                     colors="tab:blue", linewidths=0.4, label="global tree"))
    i = 0
    while f"local{i}_vertices" in data:
        ax.add_collection(LineCollection(
            _segments(data[f"local{i}_vertices"], data[f"local{i}_parents"]), colors="tab:red",
            linewidths=0.6, label="local trees" if i == 0 else None))
        i += 1
    for key, size, colour, marker in (("detected", 2, "gold", "o"),
                                      ("store", 10, "tab:orange", "x"),
                                      ("published", 22, "tab:green", "o")):
        points = data[key]
        if len(points):
            ax.scatter(points[:, 0], points[:, 1], s=size, c=colour, marker=marker, label=key)
    poses, assigned = data["poses"], data["assigned"]
    ax.scatter(poses[:, 0], poses[:, 1], s=30, c="black", marker="o", label="robots")
    ax.scatter(assigned[:, 0], assigned[:, 1], s=60, c="magenta", marker="*", label="assigned")
    for pose, goal in zip(poses, assigned, strict=True):
        ax.plot([pose[0], goal[0]], [pose[1], goal[1]], c="magenta", lw=0.8)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_title(f"rrt at t = {time:.1f} s")
    ax.legend(loc="upper right", fontsize=6, markerscale=0.8)
    fig.savefig(path)
