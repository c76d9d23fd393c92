"""The stop rule: when a run ends, and why (DESIGN.md "stop reason").

``explored`` when completeness reaches ``stop_at``; ``time_limit`` at ``max_time``; ``stalled``
when no newly known explorable cell came for ``stall_time`` while no live robot has an active goal,
for three times that in any case, or at once when no robot is left in the run. Like Gymnasium's
*terminated* vs *truncated*, the reason is applied by the runner, not inside the dynamics.
"""

from __future__ import annotations

from collections.abc import Sequence

from mrexplore.config import SimConfig
from mrexplore.robot.status import GoalStatus

UNDER_WAY = (GoalStatus.ACTIVE, GoalStatus.PENDING)


class StopRule:
    """Keeps the time of the last progress and answers the stop reason at each evaluation."""

    def __init__(self, sim: SimConfig):
        self.sim = sim
        self.last_correct = -1
        self.last_progress_t = 0.0

    def check(self, t: float, completeness: float, correct: int,
              live_statuses: Sequence[GoalStatus]) -> str | None:
        """The stop reason at evaluator time ``t`` [s], or None to go on.

        Args:
            t: simulated time [s].
            completeness: the merged map's completeness now.
            correct: explorable cells known right now (progress is any increase).
            live_statuses: goal status of each robot still in the run.
        """
        if correct > self.last_correct:
            self.last_correct, self.last_progress_t = correct, t
        sim = self.sim
        if completeness >= sim.stop_at:
            return "explored"
        if t >= sim.max_time - 1e-9:
            return "time_limit"
        if not live_statuses:
            return "stalled"
        idle = all(status not in UNDER_WAY for status in live_statuses)
        quiet = t - self.last_progress_t
        if (idle and quiet >= sim.stall_time) or quiet >= 3.0 * sim.stall_time:
            return "stalled"
        return None
