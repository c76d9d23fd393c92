"""The numbers of ``mrexplore run``'s progress bar and the overrides line of its summary."""

from __future__ import annotations

import pytest

from mrexplore.cli.run import progress_fields, scenario_overrides
from mrexplore.config import Scenario
from mrexplore.experiments.settings import apply_settings


def test_the_bar_is_completeness_over_the_stop_threshold():
    assert progress_fields(5.0, 0.475, 0.95, 100.0, 1.0)["fraction"] == pytest.approx(0.5)
    assert progress_fields(5.0, 0.99, 0.95, 100.0, 1.0)["fraction"] == 1.0  # past the threshold
    assert progress_fields(0.0, 0.0, 0.95, 100.0, 0.0)["fraction"] == 0.0


def test_eta_follows_the_completeness_rate_when_that_ends_first():
    # from (wall 1 s, t 0, c 0.3) to (wall 3 s, t 20 s, c 0.5): 0.1 per wall second -> 4.5 s
    # to 0.95; sim time 10 s per wall second -> 8 s to 100 s
    fields = progress_fields(20.0, 0.5, 0.95, 100.0, 3.0, since=(1.0, 0.0, 0.3))
    assert fields["eta_by"] == "completeness" and fields["eta_s"] == pytest.approx(4.5)
    assert "ETA 4.5 s (rate toward stop_at 0.95)" in fields["text"]
    assert "sim 20.0/100 s" in fields["text"] and "wall 3.0 s" in fields["text"]
    slow = progress_fields(20.0, 0.5, 0.95, 1e5, 3000.0, since=(1000.0, 0.0, 0.3))
    assert "ETA 1:15:00 (rate toward stop_at 0.95)" in slow["text"]  # 4500 s
    assert "wall 0:50:00" in slow["text"]


def test_eta_follows_the_time_limit_when_that_ends_first():
    # completeness barely grows: 0.01 per wall second -> 43 s; time 50 s per wall s -> 1.2 s
    fields = progress_fields(100.0, 0.52, 0.95, 160.0, 3.0, since=(1.0, 0.0, 0.5))
    assert fields["eta_by"] == "time limit" and fields["eta_s"] == pytest.approx(1.2)
    assert "(rate toward max_time 160 s)" in fields["text"]


def test_no_eta_before_there_is_a_rate_and_none_once_the_run_ended():
    first = progress_fields(0.0, 0.3, 0.95, 100.0, 1.0, since=(1.0, 0.0, 0.3))
    assert first["eta_s"] is None and "ETA -" in first["text"]
    stalled = progress_fields(50.0, 0.3, 0.95, 100.0, 2.0, since=(1.0, 0.0, 0.3))
    assert stalled["eta_by"] == "time limit"  # no completeness gained: only the clock counts
    done = progress_fields(80.0, 0.96, 0.95, 100.0, 4.0, ended="explored")
    assert done["eta_s"] is None and "done: explored" in done["text"]


def test_overrides_name_every_changed_parameter_and_nothing_else():
    assert scenario_overrides(Scenario().to_dict()) == {}
    changed = apply_settings(Scenario(strategy="cfe", world="maze", seed=5), {
        "nav.goal_tolerance": "0.3", "lidar.beams": 360, "robots": 2, "cfe.c_weight": 7,
        "sim.stop_at": 0.95})  # the default value given explicitly is no override
    assert scenario_overrides(changed.to_dict()) == {
        "robots": 2, "lidar.beams": 360, "nav.goal_tolerance": 0.3, "cfe.c_weight": 7.0}
