"""CFE debug writer: per-decision JSON, an aggregated utility table, and map pictures.

Enabled by :meth:`mrexplore.strategies.cfe.CFE.enable_debug`. For every decision (every call of
``decide``) it writes ``decision_NNNN.json`` with the frontier cells, the detected centroids, the
filter's survivors, drops and merged centroids, and each robot's utility table (cost, discounts,
ig, utility per centroid, like the thesis' Appendix E) and choice; it appends the tables to
``utilities.csv``; and every ``plot_every`` decisions it draws ``decision_NNNN.png``: detected
(squares) and filtered centroids (arrows along their gradient) over the merged map, like the
thesis' Figures 5 and 7. Pictures use matplotlib's object API on the Agg canvas only.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from mrexplore.grid import OCCUPIED, UNKNOWN, GridSpec
from mrexplore.strategies.cfe.allocate import Candidate
from mrexplore.strategies.cfe.detect import Centroid, Detection
from mrexplore.strategies.cfe.filter import FilterResult

UTILITY_COLUMNS = (
    "decision", "time", "robot", "rank", "chosen", "x", "y", "row", "col", "free", "nonfree",
    "oob", "cost", "goal_discount", "pose_discount", "discount", "ig", "utility",
)
_ROBOT_COLOURS = ("tab:green", "tab:blue", "tab:orange", "tab:purple", "tab:brown", "tab:pink")


def _shade(merged: np.ndarray) -> np.ndarray:
    """Grey levels (rows, cols) of a map: free white, occupied black, unknown grey."""
    shade = np.full(merged.shape, 0.55)
    shade[merged == 0] = 1.0
    shade[merged == OCCUPIED] = 0.0
    shade[(merged != UNKNOWN) & (merged != 0) & (merged != OCCUPIED)] = 0.3
    return shade


def _centroid_dicts(centroids: list[Centroid]) -> list[dict[str, float]]:
    return [c._asdict() for c in centroids]


class DebugWriter:
    """Writes what CFE saw and decided into ``out_dir`` (created if missing)."""

    def __init__(self, out_dir: Path, plot_every: int) -> None:
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.plot_every = plot_every
        self._csv_path = self.out_dir / "utilities.csv"
        with self._csv_path.open("w", newline="") as handle:
            csv.writer(handle).writerow(UTILITY_COLUMNS)

    def write(
        self,
        decision: int,
        time: float,
        spec: GridSpec,
        merged: np.ndarray,
        detection: Detection,
        filtered: FilterResult,
        robots: list[dict[str, Any]],
    ) -> None:
        """Record one decision.

        Args:
            decision: 1-based decision counter.
            time: simulated time [s].
            spec: map geometry.
            merged: int8 (rows, cols) merged map.
            detection: the detector pass.
            filtered: the filter pass.
            robots: per robot ``{"robot", "pose", "state", "ranked", "table": [Candidate],
                "chosen": Candidate | None, "goal": (x, y) | None, "team_goals": [(x, y)]}``
                (``team_goals``: the teammates' goals the robot's discount used).
        """
        rows, cols = np.nonzero(detection.frontier)
        record = {
            "decision": decision,
            "time": time,
            "frontier_cells": np.stack([rows, cols], axis=1).tolist(),
            "clusters": [len(c) for c in detection.clusters],
            "detected": _centroid_dicts(detection.centroids),
            "survivors": _centroid_dicts(filtered.survivors),
            "dropped": [
                {**c._asdict(), "robot": robot, "reason": reason}
                for c, robot, reason in filtered.dropped
            ],
            "filtered": _centroid_dicts(filtered.merged),
            "robots": [self._robot_record(r) for r in robots],
        }
        path = self.out_dir / f"decision_{decision:04d}.json"
        path.write_text(json.dumps(record, indent=1))
        self._append_csv(decision, time, robots)
        if self.plot_every > 0 and (decision - 1) % self.plot_every == 0:
            self._plot(decision, time, spec, merged, detection, filtered, robots)

    @staticmethod
    def _robot_record(robot: dict[str, Any]) -> dict[str, Any]:
        chosen = robot["chosen"]
        return {
            "robot": robot["robot"],
            "pose": list(robot["pose"]),
            "state": robot["state"],
            "ranked": robot["ranked"],
            "goal": None if robot["goal"] is None else list(robot["goal"]),
            "team_goals": [list(g) for g in robot.get("team_goals", [])],
            "chosen": None if chosen is None else chosen._asdict(),
            "table": [c._asdict() for c in robot["table"]],
        }

    def _append_csv(self, decision: int, time: float, robots: list[dict[str, Any]]) -> None:
        with self._csv_path.open("a", newline="") as handle:
            writer = csv.writer(handle)
            for robot in robots:
                chosen: Candidate | None = robot["chosen"]
                for rank, c in enumerate(robot["table"], start=1):
                    writer.writerow([
                        decision, f"{time:.3f}", robot["robot"], rank,
                        int(chosen is not None and (c.row, c.col) == (chosen.row, chosen.col)),
                        f"{c.x:.3f}", f"{c.y:.3f}", c.row, c.col, f"{c.free:.3f}",
                        f"{c.nonfree:.3f}", f"{c.oob:.3f}", f"{c.cost:.5f}",
                        f"{c.goal_discount:.5f}", f"{c.pose_discount:.5f}",
                        f"{c.discount:.5f}", f"{c.ig:.5f}", f"{c.utility:.5f}",
                    ])

    def _plot(
        self,
        decision: int,
        time: float,
        spec: GridSpec,
        merged: np.ndarray,
        detection: Detection,
        filtered: FilterResult,
        robots: list[dict[str, Any]],
    ) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        x0, x1, y0, y1 = spec.bounds
        fig = Figure(figsize=(6, 6 * spec.rows / max(spec.cols, 1) + 0.5), dpi=110)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        ax.imshow(_shade(merged), cmap="gray", vmin=0, vmax=1, origin="lower",
                  extent=(x0, x1, y0, y1), interpolation="nearest")
        fr, fc = np.nonzero(detection.frontier)
        fx, fy = spec.point_of(fr, fc)
        ax.plot(fx, fy, ",", color="tab:cyan", label="frontier cells")
        if detection.centroids:
            ax.plot([c.x for c in detection.centroids], [c.y for c in detection.centroids], "s",
                    mfc="none", mec="tab:blue", ms=6, label="detected")
        for c in filtered.merged:
            ax.annotate("", xy=(c.x + 0.6 * math.cos(c.grad), c.y + 0.6 * math.sin(c.grad)),
                        xytext=(c.x, c.y), arrowprops={"arrowstyle": "->", "color": "red"})
        for robot in robots:
            colour = _ROBOT_COLOURS[robot["robot"] % len(_ROBOT_COLOURS)]
            px, py = robot["pose"][0], robot["pose"][1]
            ax.plot(px, py, "o", color=colour, ms=7)
            if robot["goal"] is not None:
                gx, gy = robot["goal"]
                ax.plot([px, gx], [py, gy], "--", color=colour, lw=1)
                ax.plot(gx, gy, "*", color=colour, ms=11)
        ax.set_title(f"CFE decision {decision}, t = {time:.1f} s: "
                     f"{len(detection.centroids)} detected, {len(filtered.merged)} filtered")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.legend(loc="upper right", fontsize="small")
        fig.savefig(self.out_dir / f"decision_{decision:04d}.png")
