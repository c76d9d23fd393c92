"""Same seed and same observations give the same goals and trees; another seed does not."""

from __future__ import annotations

import numpy as np

from mrexplore.grid import FREE, OCCUPIED, UNKNOWN, GridSpec, Pose
from mrexplore.strategies import make_strategy
from mrexplore.strategies.base import GoalStatus, Observation, TeamInfo

SPEC = GridSpec(rows=60, cols=80, resolution=0.1, origin_x=-2.0, origin_y=-3.0)
STARTS = (Pose(0.0, 0.0, 0.0), Pose(0.0, -1.0, 0.0), Pose(0.0, 1.0, 0.0))


def maps(step: int) -> tuple[np.ndarray, tuple[np.ndarray, ...]]:
    """A room that the robots 'see' a little further into every 10 steps (8 m x 6 m)."""
    merged = np.full(SPEC.shape, UNKNOWN, dtype=np.int8)
    reach = 25 + 2 * (step // 10)  # known columns
    merged[5:55, 5:reach] = FREE
    merged[5, 5:reach] = merged[54, 5:reach] = OCCUPIED
    merged[5:55, 5] = OCCUPIED
    merged[25:35, 15] = OCCUPIED  # a pillar
    own = []
    for i in range(3):
        grid = merged.copy()
        grid[:, reach - 3 * i:] = UNKNOWN  # each robot knows a little less than the team
        own.append(grid)
    merged.flags.writeable = False
    return merged, tuple(own)


def run(seed: int, steps: int = 60):
    strategy = make_strategy("rrt")
    team = TeamInfo(3, STARTS, SPEC.resolution, robot_radius=0.18, sensor_range=10.0, goal_tolerance=0.5)
    strategy.reset(team, np.random.default_rng(seed))
    goals = []
    statuses = [GoalStatus.NONE] * 3
    for step in range(steps):
        merged, own = maps(step)
        # from 15 s on: after the operator's clicks (clicked_point_delay 9.5 +- 3 s)
        obs = Observation(time=round(15.0 + 0.1 * step, 10), merged=merged, robot_maps=own,
                          poses=STARTS, goals=(None,) * 3, statuses=tuple(statuses), spec=SPEC,
                          map_stamp=step // 10)
        sent = strategy.decide(obs)
        goals.append(sorted((i, (g.x, g.y)) for i, g in sent.items()))
        for i in sent:  # a goal becomes ACTIVE, and succeeds a second later
            statuses[i] = GoalStatus.ACTIVE
        if step % 10 == 9:
            statuses = [GoalStatus.SUCCEEDED] * 3
    trees = [strategy.global_tree, *strategy.local_trees]
    return goals, [t.vertices.copy() for t in trees], [t.parents.copy() for t in trees]


def test_same_seed_same_goals_and_trees():
    a, b = run(4), run(4)
    assert a[0] == b[0]
    assert any(a[0])  # goals were sent
    for va, vb, pa, pb in zip(a[1], b[1], a[2], b[2], strict=True):
        assert np.array_equal(va, vb) and np.array_equal(pa, pb)


def test_different_seeds_differ():
    a, b = run(4), run(5)
    assert not np.array_equal(a[1][0], b[1][0])  # the global trees
    assert a[0] != b[0]


def test_detectors_draw_from_independent_streams():
    strategy = make_strategy("rrt")
    team = TeamInfo(3, STARTS, SPEC.resolution, robot_radius=0.18, sensor_range=10.0, goal_tolerance=0.5)
    strategy.reset(team, np.random.default_rng(0))
    draws = [rng.random(4) for rng in strategy._rngs]  # 4 detectors + start-up and timing
    assert len({tuple(d) for d in draws}) == 5


def test_debug_output_is_written(tmp_path):
    strategy = make_strategy("rrt", {"debug_every": 2.0, "clicked_point_delay": 0.0,
                                     "clicked_point_spread": 0.0})
    strategy.enable_debug(tmp_path)
    team = TeamInfo(3, STARTS, SPEC.resolution, robot_radius=0.18, sensor_range=10.0, goal_tolerance=0.5)
    strategy.reset(team, np.random.default_rng(1))
    for step in range(25):
        merged, own = maps(step)
        strategy.decide(Observation(time=round(0.1 * step, 10), merged=merged, robot_maps=own,
                                    poses=STARTS, goals=(None,) * 3,
                                    statuses=(GoalStatus.NONE,) * 3, spec=SPEC))
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == ["rrt_0001.npz", "rrt_0001.png", "rrt_0002.npz", "rrt_0002.png",
                     "rrt_assignments.csv", "rrt_snapshots.csv"]
    with np.load(tmp_path / "rrt_0002.npz") as data:
        assert len(data["global_vertices"]) == len(data["global_parents"]) > 0
        assert data["poses"].shape == (3, 3)
    rows = (tmp_path / "rrt_assignments.csv").read_text().splitlines()
    assert rows[0] == "time_s,robot,x,y,kind" and len(rows) > 3
