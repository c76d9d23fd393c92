"""The radio model's links and reach, and the failure times (no simulation runs)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mrexplore.config import FailuresConfig, Scenario
from mrexplore.errors import InputError
from mrexplore.experiments.settings import apply_settings
from mrexplore.grid import FREE, OCCUPIED, GridSpec
from mrexplore.params import ParameterError
from mrexplore.sim.failures import failure_times
from mrexplore.sim.radio import links, reach
from mrexplore.sim.raycast import RayCaster


def walled_room() -> RayCaster:
    """A 10 m x 4 m room (0.1 m cells) cut by a wall at x = 5 m from y = 0 to 3 m (open above)."""
    spec = GridSpec(rows=40, cols=100, resolution=0.1, origin_x=0.0, origin_y=0.0)
    grid = np.full(spec.shape, FREE, dtype=np.int8)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = OCCUPIED
    grid[:30, 50] = OCCUPIED
    return RayCaster(grid != FREE, spec)


def test_out_of_range_is_no_link_and_in_range_is():
    points = np.array([(0.0, 0.0), (3.0, 4.0), (20.0, 0.0)])
    linked = links(points, [True] * 3, radius=5.0, caster=None)
    assert linked[0, 1] and linked[1, 0]  # exactly 5 m apart: in range
    assert not linked[0, 2] and not linked[1, 2]
    assert not linked.diagonal().any()
    assert links(points, [True] * 3, radius=0.0, caster=None).sum() == 6  # 0: no range limit


def test_line_of_sight_is_blocked_by_a_wall_and_not_above_it():
    caster = walled_room()
    through = np.array([(2.0, 1.5), (8.0, 1.5)])  # the segment crosses the wall
    assert not links(through, [True, True], radius=0.0, caster=caster)[0, 1]
    assert links(through, [True, True], radius=0.0, caster=None)[0, 1]  # no LOS test: linked
    above = np.array([(2.0, 3.5), (8.0, 3.5)])  # the segment passes over the wall's end
    assert links(above, [True, True], radius=0.0, caster=caster)[0, 1]


def test_a_robot_out_of_the_run_has_no_links():
    points = np.array([(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)])
    linked = links(points, [True, False, True], radius=5.0, caster=None)
    assert not linked[1].any() and not linked[:, 1].any() and linked[0, 2]


def test_relay_reaches_along_a_chain_and_direct_does_not():
    points = np.array([(0.0, 0.0), (4.0, 0.0), (8.0, 0.0)])  # 0 - 1 - 2, 0 and 2 are 8 m apart
    linked = links(points, [True] * 3, radius=5.0, caster=None)
    assert not linked[0, 2]
    assert reach(linked, relay=True)[0, 2]
    assert not reach(linked, relay=False)[0, 2]
    assert not reach(linked, relay=True).diagonal().any()


def test_schedule_and_rate_give_seeded_failure_times():
    assert failure_times(FailuresConfig(), 3, seed=1) == {}
    assert failure_times(FailuresConfig(schedule="2@60"), 3, seed=1) == {1: 60.0}
    drawn = failure_times(FailuresConfig(rate=0.01), 3, seed=1)
    assert sorted(drawn) == [0, 1, 2] and all(t > 0 for t in drawn.values())
    assert drawn == failure_times(FailuresConfig(rate=0.01), 3, seed=1)  # same seed, same times
    assert drawn != failure_times(FailuresConfig(rate=0.01), 3, seed=2)
    # with both, a robot fails at the earlier time
    both = failure_times(FailuresConfig(schedule="1@0.5", rate=0.01), 3, seed=1)
    assert both[0] == 0.5 and both[1] == drawn[1]
    # the mean time to failure is 1 / rate
    many = failure_times(FailuresConfig(rate=0.1), 4000, seed=5)
    assert np.mean(list(many.values())) == pytest.approx(10.0, rel=0.05)


@pytest.mark.parametrize("schedule", ["2", "x@3", "0@5", "2@-1", "2@nan", "2@inf"])
def test_a_malformed_schedule_is_refused_naming_the_key(schedule):
    with pytest.raises(ParameterError, match=r"failures\.schedule"):
        FailuresConfig(schedule=schedule)


def test_a_schedule_naming_a_robot_the_team_lacks_is_refused():
    with pytest.raises(InputError, match="robot 4, but the team has 3 robots"):
        failure_times(FailuresConfig(schedule="4@1"), 3, seed=1)


def test_conditions_are_off_by_default_and_set_by_one_key():
    default = Scenario()
    assert not default.comms.enabled and not default.failures.enabled
    assert apply_settings(default, {"comms.radius": "10"}).comms.enabled
    assert apply_settings(default, {"comms.line_of_sight": "true"}).comms.enabled
    assert apply_settings(default, {"failures.rate": "0.001"}).failures.enabled
    assert apply_settings(default, {"failures.schedule": "2@60"}).failures.scheduled() == {1: 60.0}
    with pytest.raises(ParameterError, match="comms.radius"):
        apply_settings(default, {"comms.radius": "-1"})
    assert math.isclose(Scenario().to_dict()["comms"]["radius"], 0.0)


def test_a_decision_before_the_first_exchange_sees_the_robots_own_map():
    # with the timing variation the strategy's first decision may come before the merge's first
    # exchange: each robot then knows its own map and nothing of its teammates'
    from mrexplore.config import CommsConfig, SimConfig, TimingConfig
    from mrexplore.grid import UNKNOWN
    from mrexplore.robot.merge import paste
    from mrexplore.sim.loop import Simulation

    scenario = Scenario(world="warehouse", strategy="nearest", comms=CommsConfig(radius=5.0),
                        sim=SimConfig(max_time=1.0), timing=TimingConfig(vary=False))
    sim = Simulation(scenario)
    sim._publish(0.0)
    assert sim.radio is not None and sim.radio.last_exchange is None
    obs = sim.radio.observe(sim, 0.0, 1)
    own = paste(sim.robots[1].belief.published, sim.robots[1].belief.published_spec, obs.spec)
    assert np.array_equal(obs.merged, np.maximum(own, np.full_like(own, UNKNOWN)))
    assert obs.heard[0] == -math.inf and obs.heard[2] == -math.inf
