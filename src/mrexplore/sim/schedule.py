"""When periodic activities fire: at the first step at or after each multiple of their period.

A node of the original system runs at its own rate (map publication every 2 s, CFE's 1.35 s
iteration, the evaluator at 2 Hz ...). The loop advances in steps of ``dt``; a :class:`Periodic`
activity with period ``T`` and phase ``p`` fires at the first step whose time is at or after
``p + k T`` for each ``k = 0, 1, 2, ...``, so nothing is rounded: a 1.35 s period fires at 0, 1.4,
2.7, 4.1, 5.4 s with ``dt`` 0.1 s (on average every 1.35 s), not every 1.4 s. If one step passes
several multiples (a period shorter than ``dt``) the activity fires once for them.

Gazebo's nodes do not tick like clocks: their periods jitter and their phases differ from run to
run. With ``jitter`` > 0 each interval is ``period * (1 + e)``, ``e`` Gaussian with standard
deviation ``jitter`` (cut at 3 sigma, so an interval stays positive for jitter < 1/3), drawn from
the activity's own generator, so the same seed gives the same firings.
"""

from __future__ import annotations

import math

import numpy as np

from mrexplore.errors import InputError

# [s] float tolerance: step times are k * dt, multiples of periods are k * T
EPS = 1e-9


class Periodic:
    """An activity of period ``period`` [s] and phase ``phase`` [s]; :meth:`due` at each step.

    Args:
        period: [s] > 0.
        what: the parameter that set the period, for the error message.
        phase: [s] time of the first firing.
        jitter: standard deviation of each interval as a share of ``period`` (0: exact).
        rng: the generator of the jitter (needed when ``jitter`` > 0).
    """

    def __init__(self, period: float, what: str, phase: float = 0.0, jitter: float = 0.0,
                 rng: np.random.Generator | None = None):
        if not (period > 0 and math.isfinite(period)):
            raise InputError(f"{what} must give a positive period, got {period!r} s")
        if jitter and rng is None:
            raise ValueError("a jittered activity needs its generator")
        self.period = period
        self.phase = phase
        self.jitter = jitter
        self.rng = rng
        self.next_k = 0  # the next multiple to fire for (exact clock)
        self.next_time = phase  # [s] nominal time of the next firing

    def due(self, t: float) -> bool:
        """Whether the activity fires at step time ``t`` [s] (call once per step, in order)."""
        if t + EPS < self.next_time:
            return False
        if not self.jitter:
            self.next_k = math.floor((t + EPS - self.phase) / self.period) + 1
            self.next_time = self.phase + self.next_k * self.period
            return True
        assert self.rng is not None
        while self.next_time <= t + EPS:  # one firing for every interval that ended by now
            e = float(np.clip(self.rng.normal(0.0, self.jitter), -3 * self.jitter,
                              3 * self.jitter))
            self.next_time += self.period * (1.0 + e)
        return True
