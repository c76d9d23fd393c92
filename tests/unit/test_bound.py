"""The exploration bound: hand-worked maps, the tour solvers against brute force, the cache, the CLI,
the report's table, and real runs that must never beat the bound."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from click.testing import CliRunner

from mrexplore.analysis.bound import bound_markdown
from mrexplore.cli import app
from mrexplore.config import Scenario
from mrexplore.evaluation.metrics import Explorable
from mrexplore.experiments.bound import scenario_bound
from mrexplore.experiments.settings import apply_settings
from mrexplore.grid import FREE, OCCUPIED, GridSpec, OccupancyMap, Pose
from mrexplore.sim.bound import OCTILE16_FACTOR, Views, corner_cells, exploration_bound
from mrexplore.sim.tour import exact_minmax, heuristic_minmax, route_length
from mrexplore.world import write_map
from mrexplore.world.generate import corridor

V_MAX, OFFSET, HALF_DIAGONAL = 0.3, 0.115, 0.1 * math.sqrt(0.5)


def short_range(robots: int = 1, sense: float = 3.0) -> Scenario:
    return apply_settings(Scenario(robots=robots), {"lidar.range_max": sense})


def test_a_straight_corridor_needs_length_minus_range_over_v_max():
    # inner corridor x in [-5, 5]; the robot at x = -4.5 must bring the far end wall (face at
    # x = 5) within 3 m: (5 - (-4.5) - 3) / 0.3 s. The bound may give away only its stated margins:
    # the sensor offset, half a cell diagonal and the 16-neighbour metric factor.
    hand_m = 5.0 + 4.5 - 3.0
    found = exploration_bound(corridor(10.0, 1.0), (Pose(-4.5, 0.0, 0.0),), short_range(), 1.0)
    margin = OFFSET + HALF_DIAGONAL + hand_m * (1 - 1 / OCTILE16_FACTOR) + 0.05
    assert hand_m / V_MAX - margin / V_MAX <= found.lower_bound_s <= hand_m / V_MAX
    # the estimate drives to a lattice viewpoint that sees the end: at most one stride more
    assert hand_m / V_MAX <= found.estimate_s <= (hand_m + 0.5) / V_MAX
    assert found.cover_size >= 1 and found.tour_exact and found.target_cells == found.explorable_cells


def test_two_robots_in_the_middle_of_a_corridor_halve_it():
    # each robot sees one end: (5 - 3) / v each, and the bound is the larger (the same) one
    starts = (Pose(-0.5, 0.0, 0.0), Pose(0.5, 0.0, 0.0))
    found = exploration_bound(corridor(10.0, 1.0), starts, short_range(2), 1.0)
    hand_m = 5.0 - 0.5 - 3.0
    assert (hand_m - OFFSET - HALF_DIAGONAL - 0.1) / V_MAX <= found.lower_bound_s <= hand_m / V_MAX
    assert found.lower_bound_s <= found.estimate_s <= (hand_m + 0.5) / V_MAX


def test_a_room_seen_from_the_start_has_a_zero_bound():
    found = exploration_bound(corridor(4.0, 2.0), (Pose(0.0, 0.0, 0.0),), Scenario(robots=1), 1.0)
    assert found.lower_bound_s == 0.0 and found.estimate_s == 0.0 and found.cover_size == 0


def test_a_smaller_fraction_never_needs_more_time():
    grid, starts = corridor(6.0, 1.0), (Pose(-2.5, 0.0, 0.0),)
    times = [exploration_bound(grid, starts, short_range(), f).lower_bound_s for f in (0.5, 0.9, 1.0)]
    assert times == sorted(times) and times[0] < times[-1]


def test_corner_cells_are_the_walls_that_touch_free_space_only_diagonally():
    truth = np.full((4, 4), OCCUPIED, dtype=np.int8)
    truth[1:3, 1:3] = FREE
    corners = corner_cells(truth)
    assert corners.sum() == 4 and corners[0, 0] and corners[3, 3] and not corners[0, 1]


def test_rays_cast_only_toward_some_cells_see_those_cells_as_every_ray_does():
    grid = corridor(6.0, 3.0)
    grid.data[10:20, 45:48] = OCCUPIED  # a pillar casting shadows
    views = Views(grid, 50.0, 2048)
    explorable = Explorable.of(grid.data, [grid.spec.cell_of(0.0, 0.0)])
    rng = np.random.default_rng(3)
    for _ in range(10):
        only = rng.choice(explorable.index, size=200, replace=False)
        x, y = rng.uniform(-2.5, 2.5), rng.uniform(-1.0, 1.0)
        if grid.data[grid.spec.cell_of(x, y)] != FREE:
            continue
        every = np.intersect1d(views.seen(x, y), only)
        assert np.array_equal(every, np.intersect1d(views.seen(x, y, only), only))


def brute_force(start_dist: np.ndarray, dist: np.ndarray) -> float:
    m, k = start_dist.shape
    best = math.inf
    for owner in itertools.product(range(m), repeat=k):
        worst = 0.0
        for r in range(m):
            nodes = [i for i in range(k) if owner[i] == r]
            worst = max(worst, min(route_length(start_dist[r], dist, p)
                                   for p in itertools.permutations(nodes)))
        best = min(best, worst)
    return best


def random_instance(rng, m: int, k: int):
    points, starts = rng.uniform(0, 10, (k, 2)), rng.uniform(0, 10, (m, 2))
    return (np.linalg.norm(starts[:, None] - points[None], axis=2),
            np.linalg.norm(points[:, None] - points[None], axis=2))


def test_the_exact_tour_is_brute_force_and_the_heuristic_is_never_below_it():
    rng = np.random.default_rng(0)
    for _ in range(25):
        start_dist, dist = random_instance(rng, int(rng.integers(1, 4)), int(rng.integers(1, 6)))
        exact = exact_minmax(start_dist, dist)
        assert exact.makespan == pytest.approx(brute_force(start_dist, dist))
        assert sorted(itertools.chain(*exact.routes)) == list(range(dist.shape[0]))
        heuristic = heuristic_minmax(start_dist, dist)
        assert heuristic.makespan >= exact.makespan - 1e-9
        assert sorted(itertools.chain(*heuristic.routes)) == list(range(dist.shape[0]))


def test_the_heuristic_is_within_one_percent_of_optimal_on_small_cases():
    # docs/bound.md: over 200 such instances (3 robots at most, 10 nodes) the worst gap was 0.9 %
    rng = np.random.default_rng(1)
    gaps = []
    for _ in range(40):
        start_dist, dist = random_instance(rng, int(rng.integers(1, 4)), int(rng.integers(2, 9)))
        best = exact_minmax(start_dist, dist).makespan
        gaps.append(heuristic_minmax(start_dist, dist).makespan / best - 1.0)
    assert max(gaps) < 0.01


@pytest.fixture
def corridor_yaml(tmp_path):
    _, yaml = write_map(tmp_path / "corr", corridor(10.0, 1.0))
    return yaml


def test_the_cache_returns_the_computed_bound_and_keys_on_the_inputs(tmp_path, corridor_yaml):
    scenario = apply_settings(short_range(), {"world": str(corridor_yaml), "start": "-4.5,0,0"})
    first, cached = scenario_bound(scenario, 1.0, tmp_path / "cache")
    again, cached_again = scenario_bound(scenario, 1.0, tmp_path / "cache")
    assert not cached and cached_again and again == first
    faster = apply_settings(scenario, {"robot.v_max": 0.6})
    assert scenario_bound(faster, 1.0, tmp_path / "cache", compute=False) == (None, False)
    assert scenario_bound(faster, 1.0, tmp_path / "cache")[0].lower_bound_s == pytest.approx(
        first.lower_bound_s / 2)


def test_the_bound_command_prints_the_parts_and_refuses_bad_input(tmp_path, corridor_yaml):
    args = ["bound", "--world", str(corridor_yaml), "--start", "-4.5,0,0", "--fraction", "1",
            "--set", "lidar.range_max=3", "--cache", str(tmp_path / "c")]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    for part in ("lower bound [s]", "estimate (cover + tour) [s]", "cover size", "robot 1 tour [m]"):
        assert part in result.output
    bad = CliRunner().invoke(app, [*args[:-4], "--fraction", "1.5"])
    assert bad.exit_code == 2 and bad.output.startswith("error: --fraction")


def test_the_report_table_shows_multiples_and_says_how_to_fill_missing_bounds():
    rows = [{"world": "office", "start": "near", "robots": 3, "strategy": "cfe", "n": 2,
             "exploration_time_s": 300.0, "lower_bound_s": 30.0, "estimate_s": 60.0,
             "x_bound": 10.0, "x_estimate": 5.0},
            {"world": "maze", "start": "near", "robots": 3, "strategy": "cfe", "n": 0,
             "exploration_time_s": None, "lower_bound_s": None, "estimate_s": None,
             "x_bound": None, "x_estimate": None}]
    text = "\n".join(bound_markdown(rows))
    assert "| office | near | 3 | cfe | 2 | 300.0 | 30.0 | 60.0 | 10.00 | 5.00 |" in text
    assert "| maze | near | 3 | cfe | 0 | n/a |" in text and "mrexplore report --bound" in text


ROOM = """
################
#..............#
#..............#
#...######.....#
#........#.....#
#........#.....#
#..............#
#..............#
################
"""


def art(text: str) -> OccupancyMap:
    lines = text.strip().splitlines()[::-1]  # row 0 = south
    data = np.array([[OCCUPIED if ch == "#" else FREE for ch in line] for line in lines], np.int8)
    data = np.kron(data, np.ones((5, 5), dtype=np.int8))  # 0.5 m a character
    return OccupancyMap(data, GridSpec(rows=data.shape[0], cols=data.shape[1], resolution=0.1,
                                       origin_x=0.0, origin_y=0.0))


@pytest.mark.slow
@pytest.mark.parametrize("strategy", ["nearest", "cfe"])
def test_real_runs_never_beat_the_bound(tmp_path_factory, strategy):
    # a wrong bound (a sign, a unit, a missed view) shows as a bound above a real run's time
    from mrexplore.sim.loop import run

    folder = tmp_path_factory.mktemp("room")
    _, yaml = write_map(folder / "room", art(ROOM))
    scenario = apply_settings(Scenario(robots=2), {
        "world": str(yaml), "start": "1.25,1.25,0;2.25,1.25,0", "strategy": strategy,
        "sim.max_time": 300.0})
    metrics = run(scenario).metrics
    found, _ = scenario_bound(scenario, cache_dir=folder / "cache")
    assert metrics["stop_reason"] == "explored", metrics["stop_reason"]
    assert found is not None and 0 < found.lower_bound_s <= metrics["exploration_time_s"]
