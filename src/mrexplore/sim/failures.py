"""Robot failures: when each robot stops for good (``docs/conditions.md``).

Off by default. ``failures.schedule`` names robots and times (``'2@60'``: robot 2 at 60 s);
``failures.rate`` gives every robot an exponential time to failure of rate lambda [1/s], drawn
from its own stream of the run seed, so that the same seed fails the same robots at the same
times in any process. With both, a robot fails at the earlier of its two times. The loop takes
a robot out (:meth:`mrexplore.sim.loop.Simulation.take_out`) at the first step at or after its
time: it stops where it is, stays an obstacle, its last published map stays, it senses,
publishes and sends nothing more, and teammates see it as failed (``obs.alive``).
"""

from __future__ import annotations

import numpy as np

from mrexplore.config import FailuresConfig
from mrexplore.errors import InputError

# Spawn key of the failure stream: the loop's own streams are the SeedSequence's children 0..n
# (strategy, then each robot's sensor noise), so this key never meets them, and drawing the
# failure times changes no other random number of the run.
FAILURE_STREAM = 0xFA11


def failure_times(cfg: FailuresConfig, n_robots: int, seed: int) -> dict[int, float]:
    """``{robot index: failure time [s]}`` for the robots that fail (none when off).

    Raises:
        InputError: the schedule names a robot the team does not have.
    """
    times = cfg.scheduled()
    unknown = sorted(i + 1 for i in times if i >= n_robots)
    if unknown:
        raise InputError(f"failures.schedule names robot {unknown[0]}, but the team has "
                         f"{n_robots} robot{'s' if n_robots != 1 else ''}")
    if cfg.rate > 0:
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(FAILURE_STREAM,)))
        drawn = rng.exponential(1.0 / cfg.rate, size=n_robots)
        for i, at in enumerate(drawn):
            times[i] = min(float(at), times.get(i, float(at)))
    return dict(sorted(times.items()))
