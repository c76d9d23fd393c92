"""Periodic activities fire at the first step at or after each multiple of their period."""

from __future__ import annotations

import numpy as np
import pytest

from mrexplore.errors import InputError
from mrexplore.sim.schedule import Periodic


def firings(period: float, dt: float = 0.1, until: float = 6.0, phase: float = 0.0) -> list[float]:
    clock = Periodic(period, "x", phase)
    steps = round(until / dt)
    return [round(k * dt, 6) for k in range(steps + 1) if clock.due(k * dt)]


def test_a_period_that_is_a_multiple_of_the_step_fires_on_it():
    assert firings(2.0) == [0.0, 2.0, 4.0, 6.0]
    assert firings(0.5, until=2.0) == [0.0, 0.5, 1.0, 1.5, 2.0]


def test_a_period_that_is_not_a_multiple_of_the_step_is_not_rounded():
    # CFE's 1.35 s: 0, 1.35 -> 1.4, 2.7, 4.05 -> 4.1, 5.4; on average every 1.35 s, not 1.4 s
    assert firings(1.35) == [0.0, 1.4, 2.7, 4.1, 5.4]
    many = firings(1.35, until=1350.0)
    assert len(many) == 1001  # k = 0..1000


def test_a_period_shorter_than_the_step_fires_once_per_step():
    assert firings(0.04, until=0.3) == [0.0, 0.1, 0.2, 0.3]


def test_a_phase_delays_the_first_firing():
    assert firings(1.0, until=3.0, phase=0.25) == [0.3, 1.3, 2.3]


@pytest.mark.parametrize("period", [0.0, -1.0, float("nan"), float("inf")])
def test_a_period_that_is_not_positive_is_refused(period):
    with pytest.raises(InputError, match="positive period"):
        Periodic(period, "sim.merge_hz")


def test_wake_up_noise_keeps_the_schedule_and_the_same_seed_repeats():
    def times(seed):
        clock = Periodic(1.0, "x", wake_sd=0.07, rng=np.random.default_rng(seed))
        return np.array([k * 0.01 for k in range(100051) if clock.due(k * 0.01)])  # to 1000.5 s

    first = times(5)
    assert len(first) == 1001  # no firing lost or added: the schedule is kept
    offsets = first - np.arange(len(first))
    assert offsets[1:].std() == pytest.approx(0.07, abs=0.006)  # k = 0 may not fire early
    gaps = np.diff(first)
    lag1 = np.corrcoef(gaps[1:], gaps[:-1])[0, 1]
    assert lag1 == pytest.approx(-0.5, abs=0.08)  # the logs' signature (-0.46)
    assert np.array_equal(times(5), first) and not np.array_equal(times(6), first)


def test_wake_up_noise_never_reorders_the_firings_of_a_short_period():
    clock = Periodic(0.2, "x", wake_sd=0.5, rng=np.random.default_rng(0))
    fired = [k * 0.01 for k in range(10001) if clock.due(k * 0.01)]
    assert len(fired) in (500, 501) and np.all(np.diff(fired) > 0)  # 0, 0.2, ... 100 s


def test_no_wake_up_noise_without_a_generator():
    with pytest.raises(ValueError, match="generator"):
        Periodic(1.0, "x", wake_sd=0.1)
