"""CFE team coordination as the original's message flow and allocator make it.

* A goal chosen in one decision reaches the teammates' discount at the next decision (the
  original's ``execute`` takes the whole iteration and publishes at its end; teammates snapshot
  ``teamGoalPose`` at the start of theirs), never within the same decision.
* A robot's own goal and pose are not in its own discount (``teamGoalCallBack`` drops its own
  frame; ``getTeamPoses`` skips its own name).
* There is no goal exclusivity: a robot takes a teammate's goal when it still ranks first after
  the full discount, and the robot that held it may then leave it. That pair of rankings is what
  makes robots swap goals where it flips.
"""

from __future__ import annotations

import numpy as np
import pytest

from mrexplore.grid import FREE, UNKNOWN, GridSpec, Point, Pose
from mrexplore.strategies import GoalStatus, Observation, TeamInfo
from mrexplore.strategies.cfe.allocate import Candidate, rank
from mrexplore.strategies.cfe.strategy import CFE, CFEParams, allocator_weights

RES = 0.1


def spec_of(rows: int, cols: int) -> GridSpec:
    return GridSpec(rows=rows, cols=cols, resolution=RES, origin_x=0.0, origin_y=0.0)


def candidate(x: float, y: float) -> Candidate:
    return Candidate(0, 0, x, y, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def observation(spec: GridSpec, t: int, poses, goals) -> Observation:
    maps = np.full(spec.shape, UNKNOWN, dtype=np.int8)
    return Observation(time=float(t), merged=maps, robot_maps=(maps,) * len(poses),
                       poses=tuple(poses), goals=tuple(goals),
                       statuses=(GoalStatus.ACTIVE,) * len(poses), spec=spec, map_stamp=t)


def test_a_goal_reaches_the_teammates_discount_one_decision_later(monkeypatch):
    # No staggered start: all three robots select at decision 1, robot 0 first. Each robot's
    # scripted ranking is [its own point (10 + i, 1)], and the teammates' goals it was ranked
    # against are recorded. At decision 1 nobody has published yet, so every robot ranks against
    # no goals, even robots 1 and 2, which decide after robot 0 in the same call. At decision 2
    # each robot ranks against the other two robots' decision-1 goals, in robot order.
    spec = spec_of(30, 30)
    poses = [Pose(1.0 + i, 1.0) for i in range(3)]
    cfe = CFE(CFEParams(staggered_start=False, resend_goals=False, startup_delay=0.0))
    cfe.reset(TeamInfo(3, tuple(poses), spec.resolution, 0.18, 50.0, 0.5), np.random.default_rng(0))
    seen: dict[tuple[int, int], list[Point]] = {}

    def ranking(i, obs, detection):
        seen[(cfe._decision, i)] = cfe._teammates(i, obs)[0]
        return [candidate(10.0 + i, 1.0)]

    monkeypatch.setattr(cfe, "_ranking", ranking)
    goals: list[Point | None] = [None, None, None]
    first = cfe.decide(observation(spec, 1, poses, goals))
    assert first == {0: Point(10.0, 1.0), 1: Point(11.0, 1.0), 2: Point(12.0, 1.0)}
    assert [seen[(1, i)] for i in range(3)] == [[], [], []]
    for i, goal in first.items():
        goals[i] = goal
    assert cfe.decide(observation(spec, 2, poses, goals)) == {}  # goals kept (counter 2 < 4)
    assert seen[(2, 0)] == [Point(11.0, 1.0), Point(12.0, 1.0)]
    assert seen[(2, 1)] == [Point(10.0, 1.0), Point(12.0, 1.0)]
    assert seen[(2, 2)] == [Point(10.0, 1.0), Point(11.0, 1.0)]


def test_the_discount_uses_the_teammates_goals_and_poses_only():
    spec = spec_of(30, 30)
    poses = (Pose(1.0, 1.0), Pose(2.0, 1.0), Pose(1.0, 2.0))
    goals = (Point(0.5, 2.5), None, Point(2.5, 0.5))
    cfe = CFE(CFEParams(startup_delay=0.0))
    cfe.reset(TeamInfo(3, poses, spec.resolution, 0.18, 50.0, 0.5), np.random.default_rng(0))
    cfe.decide(observation(spec, 1, poses, goals))  # remembers the published goals
    mates_goals, mates_poses = cfe._teammates(0, observation(spec, 2, poses, goals))
    assert mates_goals == [Point(2.5, 0.5)]  # robot 1 has none; robot 0's own goal is left out
    assert mates_poses == [poses[1], poses[2]]
    assert cfe._teammates(2, observation(spec, 2, poses, goals))[0] == [Point(0.5, 2.5)]


def test_a_teammates_goal_is_taken_when_it_still_ranks_first_and_its_holder_then_leaves_it():
    # A 50 x 300 free grid whose columns 250-299 are unknown; every cell of interest is on
    # row 25. Diagonal int(sqrt(300^2 + 50^2)) = 304 cells; R = 8 m (7.5 read into an int).
    # Targets: N at col 200, F at col 290 (ig 1 both). N and F are 9 m apart (> R), so a goal on
    # one does not discount the other; the robots stand more than R from both (no pose term).
    # Robot B at col 100, robot A at col 40.
    #   B -> N: 100 free cells, cost 100/304. B -> F: 149 free + 41 unknown cells,
    #   (149 + 7 * 41) / 304 > 1 -> cost 1.  A -> N: 160 cells, cost 160/304; A -> F: cost 1.
    # 1. A holds N, B holds F. B re-selects: N discounted by A's goal (gd = d = 1):
    #    u_N = -3 * 100/304 + 0.4 - 1.5 = -2.08684; u_F = -3 + 0.4 = -2.6 -> B takes N too.
    # 2. A re-selects with B's goal on N: u_N = -3 * 160/304 + 0.4 - 1.5 = -2.67895 < -2.6
    #    -> A leaves N for F (its own current goal N is not in its own discount; B's is).
    # 3. Had B been 60 cells farther (col 40, A's place), it would have kept F: the flip is
    #    at cost 0.5 (-3c + 0.4 - 1.5 = -2.6), i.e. 152 cells from N.
    spec = spec_of(50, 300)
    g = np.full(spec.shape, FREE, dtype=np.int8)
    g[:, 250:] = UNKNOWN
    weights = allocator_weights(CFEParams(), spec)
    assert (weights.radius, weights.diag) == (8.0, 304.0)
    n_xy, f_xy = spec.point_of(25, 200), spec.point_of(25, 290)
    targets = {(200, 25): 1.0, (290, 25): 1.0}
    a, b = Pose(*spec.point_of(25, 40)), Pose(*spec.point_of(25, 100))
    n_goal, f_goal = Point(*n_xy), Point(*f_xy)

    b_ranks = rank(targets, g, spec, b, [n_goal], [a], weights)
    assert [(c.col, round(c.utility, 5)) for c in b_ranks] == [(200, -2.08684), (290, -2.6)]
    assert (b_ranks[0].goal_discount, b_ranks[0].pose_discount) == (1.0, 0.0)

    a_ranks = rank(targets, g, spec, a, [n_goal], [b], weights)
    assert [(c.col, round(c.utility, 5)) for c in a_ranks] == [(290, -2.6), (200, -2.67895)]

    # A's own goal N, with B's goal still on F: N undiscounted for A, A keeps it.
    a_alone = rank(targets, g, spec, a, [f_goal], [b], weights)
    assert a_alone[0].col == 200 and a_alone[0].discount == 0.0
    assert a_alone[0].utility == pytest.approx(-3 * 160 / 304 + 0.4)

    far_b = rank(targets, g, spec, Pose(*spec.point_of(25, 40)), [n_goal], [a], weights)
    assert far_b[0].col == 290
