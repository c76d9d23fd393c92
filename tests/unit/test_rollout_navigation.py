"""Navigation with the default controller (``nav.controller=rollout``) in the real simulator, on
generated corridors: the acceleration ramp of TrajectoryPlannerROS without DWA, two robots that see
each other and pass in a 2 m corridor, a goal blocked by a parked teammate (ABORTED under move_base's
patience rules), planner patience, and PREEMPTED goals."""

from __future__ import annotations

import math

import numpy as np

from mrexplore.config import MappingConfig, NavConfig, Scenario, SimConfig, TimingConfig
from mrexplore.grid import FREE, OCCUPIED, GridSpec, OccupancyMap, Point, Pose
from mrexplore.robot.navigation import Navigator
from mrexplore.robot.status import GoalStatus
from mrexplore.sim.loop import Simulation
from mrexplore.world import World


def corridor_map(length: float = 20.0, width: float = 2.0, res: float = 0.1) -> OccupancyMap:
    """A straight corridor along x, centred on the origin, walls one cell thick."""
    cols, rows = round(length / res) + 2, round(width / res) + 2
    data = np.full((rows, cols), OCCUPIED, dtype=np.int8)
    data[1:-1, 1:-1] = FREE
    return OccupancyMap(data=data, spec=GridSpec(rows, cols, res, -cols * res / 2, -rows * res / 2))


class FixedGoals:
    """A strategy that sends each robot one goal at the start and records the statuses."""

    rate_hz = 10.0

    def __init__(self, goals: dict[int, tuple[float, float]]):
        self.goals = goals
        self.sent = False

    def reset(self, team, rng) -> None:
        self.sent = False

    def decide(self, obs):
        if self.sent:
            return {}
        self.sent = True
        return dict(self.goals)


def simulation(starts: str, goals: dict[int, tuple[float, float]], robots: int) -> Simulation:
    # maps as the world grid: with gmapping's larger extents the global plan's equal-cost ties
    # break differently and the marginal squeeze past a parked teammate can go either way
    # and exact timing and start poses: the squeeze is decided by millimetres
    scenario = Scenario(world="corridor", start=starts, robots=robots, strategy="nearest",
                        sim=SimConfig(max_time=200.0), mapping=MappingConfig(extent="world"),
                        timing=TimingConfig(vary=False))
    world = World(name="corridor", truth=corridor_map(), starts={}, source="test")
    return Simulation(scenario, world=world, strategy=FixedGoals(goals))


def advance(sim: Simulation, seconds: float, record=None) -> None:
    """Step ``sim`` for ``seconds`` of simulated time, ignoring the stop rule (the corridor is
    explored at once); FixedGoals decides at 10 Hz, every step."""
    sim.strategy.reset(None, sim.strategy_rng)
    for step in range(int(round(seconds / sim.dt)) + 1):
        t = step * sim.dt
        sim.step(step)
        if record is not None:
            record(t, sim)


def test_a_straight_run_reaches_a_quarter_metre_per_second_within_2_5_s():
    sim = simulation("-8,0,0", {0: (8.0, 0.0)}, robots=1)
    speeds: list[tuple[float, float]] = []
    advance(sim, 6.0, lambda t, s: speeds.append((t, s.robots[0].v)))
    reached = [t for t, v in speeds if v >= 0.25]
    assert reached and reached[0] <= 2.5  # the thesis logs: about 2 s; acc_lim_x alone: 5 s
    # no faster than the planner's window allows: acc_lim_x * sim_time per 0.2 s cycle
    window = sim.scenario.local.acc_lim_x * sim.scenario.local.sim_time
    assert all(v <= 0.3 + 1e-9 for _, v in speeds)
    assert max(b - a for (_, a), (_, b) in zip(speeds, speeds[1:], strict=False)) <= window + 1e-6
    assert sim.robots[0].nav.status == GoalStatus.ACTIVE


def test_two_robots_pass_each_other_in_a_2_m_corridor():
    # each goal 3 m short of the other's start: a goal on a teammate's mapped disc has no plan
    sim = simulation("-9,0.3,0;9,-0.3,3.14159", {0: (6.0, 0.0), 1: (-6.0, 0.0)}, robots=2)
    done: dict[int, float] = {}

    def record(t, s):
        for i, robot in enumerate(s.robots):
            if robot.nav.status == GoalStatus.SUCCEEDED and i not in done:
                done[i] = t
    advance(sim, 150.0, record)
    assert sorted(done) == [0, 1], [r.nav.status for r in sim.robots]
    # 14.5 m at 0.3 m/s is 48 s; passing and the ramps may cost some of the margin
    assert max(done.values()) < 120.0
    # each robot's map has had the other in it: lidars see teammates
    assert all(r.nav.results == [(r.nav.goal, GoalStatus.SUCCEEDED)] for r in sim.robots)


def test_a_goal_behind_a_parked_teammate_is_aborted():
    # robot 2 parks across the corridor's middle: 2 m wide, its disc plus inflation closes it
    sim = simulation("-5,0,0;0,0,1.5708", {0: (5.0, 0.0)}, robots=2)
    ends: list[float] = []

    def record(t, s):
        if s.robots[0].nav.status == GoalStatus.ABORTED and not ends:
            ends.append(t)
    advance(sim, 60.0, record)
    assert ends, sim.robots[0].nav.status
    # it never touched the teammate, and stopped short of it
    assert sim.robots[0].pose.x < -0.36


def test_planner_patience_then_aborted_and_a_replaced_goal_is_preempted():
    grid = corridor_map()
    nav = NavConfig()
    navigator = Navigator(grid.spec, Scenario().robot, nav)
    navigator.update_map(grid.data)
    pose = Pose(-5.0, 0.0, 0.0)
    navigator.send_goal(Point(0.0, 0.95), pose, 0.0)  # in the wall's lethal zone: no plan
    statuses = []
    for k in range(20):
        navigator.step(pose, k * 0.1, [], False)
        statuses.append(navigator.status)
    aborted_at = statuses.index(GoalStatus.ABORTED) * 0.1
    # move_base retries until planner_patience (1 s) has passed, then aborts (recoveries off)
    assert nav.planner_patience < aborted_at <= nav.planner_patience + 0.2 + 1e-9
    assert all(s == GoalStatus.ACTIVE for s in statuses[:int(round(aborted_at / 0.1))])
    navigator.send_goal(Point(3.0, 0.0), pose, 3.0)
    navigator.step(pose, 3.0, [], False)
    navigator.send_goal(Point(4.0, 0.0), pose, 3.1)
    assert navigator.status == GoalStatus.PENDING  # the strategy sees the new goal's status
    assert [s for _, s in navigator.results] == [GoalStatus.ABORTED, GoalStatus.PREEMPTED]
    assert math.isfinite(navigator.last_plan)
