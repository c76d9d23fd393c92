"""When periodic activities fire: at the first step at or after each of their scheduled times.

A node of the original system runs at its own rate (map publication every 2 s, CFE's 1.35 s
iteration, the evaluator ...). The loop advances in steps of ``dt``; a :class:`Periodic` activity
with period ``T`` and phase ``p`` is scheduled at ``p + k T`` for ``k = 0, 1, 2, ...`` and fires at
the first step whose time is at or after that, so nothing is rounded: a 1.35 s period fires at 0,
1.4, 2.7, 4.1, 5.4 s with ``dt`` 0.1 s (on average every 1.35 s), not every 1.4 s. If one step
passes several scheduled times (a period shorter than ``dt``) the activity fires once for them.

Gazebo's nodes do not tick like clocks. A ``ros::Rate`` keeps its schedule (a late wake-up does
not move the next one), but each wake-up comes late or early by a random amount. With
``wake_sd`` > 0 the ``k``-th firing is scheduled at ``p + k T + e_k``, ``e_k`` Gaussian with standard
deviation ``wake_sd`` [s] (cut at 3 sigma and at a third of the period, so the firings keep their
order), drawn from the activity's own generator: the same seed gives the same firings. That is the
signature of the seed's logs: their sample intervals have a lag-1 autocorrelation of -0.46 (-0.5
for a fixed schedule with independent wake-up noise, 0 for intervals that jitter independently),
see ``docs/calibration.md``.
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
        phase: [s] time of the first scheduled firing.
        wake_sd: [s] standard deviation of each firing's offset from its schedule (0: exact).
        rng: the generator of the offsets (needed when ``wake_sd`` > 0).
    """

    def __init__(self, period: float, what: str, phase: float = 0.0, wake_sd: float = 0.0,
                 rng: np.random.Generator | None = None):
        if not (period > 0 and math.isfinite(period)):
            raise InputError(f"{what} must give a positive period, got {period!r} s")
        if wake_sd and rng is None:
            raise ValueError("an activity with wake-up noise needs its generator")
        self.period = period
        self.phase = phase
        self.wake_sd = wake_sd
        self.rng = rng
        self.next_k = 0  # the next scheduled firing
        self.next_time = phase + self._offset()  # [s] time of that firing

    def _offset(self) -> float:
        """[s] the next firing's offset from its schedule."""
        if not self.wake_sd:
            return 0.0
        assert self.rng is not None
        cut = min(3.0 * self.wake_sd, self.period / 3.0)
        return float(np.clip(self.rng.normal(0.0, self.wake_sd), -cut, cut))

    def due(self, t: float) -> bool:
        """Whether the activity fires at step time ``t`` [s] (call once per step, in order)."""
        if t + EPS < self.next_time:
            return False
        if not self.wake_sd:
            self.next_k = math.floor((t + EPS - self.phase) / self.period) + 1
            self.next_time = self.phase + self.next_k * self.period
            return True
        while self.next_time <= t + EPS:  # one firing for every scheduled time passed by now
            self.next_k += 1
            self.next_time = self.phase + self.next_k * self.period + self._offset()
        return True
