"""planning: clearance, costmap, the compiled Dijkstra against scipy's on an explicit graph, and
paths."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reference import costmap_reference, dijkstra_reference

from mrexplore.config import NavConfig
from mrexplore.grid import FREE, OCCUPIED, UNKNOWN
from mrexplore.robot.planning import (
    changed_box,
    clearance,
    costmap,
    dijkstra,
    distance_field,
    extract_path,
    plan,
    update_costmap,
)

NAV = NavConfig()
RADIUS = 0.18


def random_cost(seed: int, shape: tuple[int, int], lethal: float) -> np.ndarray:
    rng = np.random.default_rng(seed)
    cost = rng.uniform(1.0, 10.0, shape)
    cost[rng.random(shape) < lethal] = np.inf
    return cost


def random_start(seed: int, shape: tuple[int, int]) -> tuple[int, int]:
    rng = np.random.default_rng(seed + 1000)
    return int(rng.integers(shape[0])), int(rng.integers(shape[1]))


# (seed, shape, share of lethal cells)
CASES = [
    (0, (1, 1), 0.0), (1, (1, 25), 0.0), (2, (25, 1), 0.1), (3, (2, 2), 0.0),
    (4, (8, 8), 0.2), (5, (15, 22), 0.0), (6, (15, 22), 0.3), (7, (30, 30), 0.45),
    (8, (40, 17), 0.1), (9, (12, 12), 0.6),
]
IDS = [f"seed{c[0]}-{c[1][0]}x{c[1][1]}" for c in CASES]


def step_cost(cost: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> float:
    return cost[b] * math.hypot(b[0] - a[0], b[1] - a[1])


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_dijkstra_matches_scipy_on_random_costs(case):
    seed, shape, lethal = case
    cost = random_cost(seed, shape, lethal)
    start = random_start(seed, shape)
    dist, parent = dijkstra(cost, start)
    expected = dijkstra_reference(cost, start)
    assert dist.dtype == np.float64 and dist.shape == shape
    assert parent.dtype == np.int64 and parent.shape == (cost.size,)
    np.testing.assert_array_equal(np.isinf(dist), np.isinf(expected))
    finite = np.isfinite(expected)
    np.testing.assert_allclose(dist[finite], expected[finite], rtol=1e-9, atol=0)
    assert dist[start] == 0.0


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_dijkstra_parents_form_shortest_path_trees(case):
    seed, shape, lethal = case
    cost = random_cost(seed, shape, lethal)
    start = random_start(seed, shape)
    dist, parent = dijkstra(cost, start)
    cols = shape[1]
    assert parent[start[0] * cols + start[1]] == -1
    for flat in np.flatnonzero(np.isfinite(dist.ravel())):
        cell = divmod(int(flat), cols)
        if cell == start:
            continue
        before = divmod(int(parent[flat]), cols)
        assert max(abs(before[0] - cell[0]), abs(before[1] - cell[1])) == 1
        assert dist[cell] == pytest.approx(dist[before] + step_cost(cost, before, cell), rel=1e-12)
    assert (parent[~np.isfinite(dist.ravel())] == -1).all()


@pytest.mark.parametrize("case", CASES[4:], ids=IDS[4:])
def test_dijkstra_with_a_goal_settles_every_cell_nearer_than_the_goal(case):
    seed, shape, lethal = case
    cost = random_cost(seed, shape, lethal)
    start = random_start(seed, shape)
    expected = dijkstra_reference(cost, start)
    reachable = np.argwhere(np.isfinite(expected))
    goal = tuple(int(v) for v in reachable[len(reachable) // 2])
    dist, _ = dijkstra(cost, start, goal)
    assert dist[goal] == pytest.approx(expected[goal], rel=1e-9)
    nearer = expected < expected[goal]
    np.testing.assert_allclose(dist[nearer], expected[nearer], rtol=1e-9)
    # tentative values are never below the true distance
    reached = np.isfinite(dist)
    assert (dist[reached] >= expected[reached] * (1 - 1e-12)).all()


def test_distance_field_stops_after_the_nearest_labelled_regions():
    shape = (20, 20)
    cost = random_cost(11, shape, 0.0)
    start = (0, 0)
    labels = np.zeros(shape, dtype=np.int32)
    labels[2, 3] = 1  # two regions near the start, one in the far corner
    labels[5, 0] = labels[5, 1] = 2
    labels[19, 19] = 3
    expected = dijkstra_reference(cost, start)
    dist, _ = distance_field(cost, start, labels, max_labels=2)
    for lab in (1, 2):  # both near regions were settled at their true distance
        assert dist[labels == lab].min() == pytest.approx(expected[labels == lab].min(), rel=1e-9)
    assert np.isinf(dist[19, 19])  # the search stopped long before the far corner
    full, _ = distance_field(cost, start)
    np.testing.assert_allclose(full, expected, rtol=1e-9)


def test_extract_path_follows_parents_back_to_the_start():
    cost = np.ones((3, 4))
    dist, parent = dijkstra(cost, (0, 0))
    path = extract_path(parent, 4, (2, 3))
    assert path.shape[1] == 2 and path.dtype == np.int64
    assert path[0].tolist() == [0, 0] and path[-1].tolist() == [2, 3]
    # two diagonal steps and one straight step: 2 sqrt 2 + 1
    assert len(path) == 4
    assert dist[2, 3] == pytest.approx(2 * math.sqrt(2) + 1)
    assert extract_path(parent, 4, (0, 0)).tolist() == [[0, 0]]


def test_plan_goes_around_a_wall_at_least_cost():
    # a 3x3 map with a wall in the middle column except its top cell
    cost = np.ones((3, 3))
    cost[0:2, 1] = np.inf
    path = plan(cost, (0, 0), (0, 2))
    assert path is not None
    cells = [tuple(p) for p in path.tolist()]
    assert cells[0] == (0, 0) and cells[-1] == (0, 2)
    assert all(np.isfinite(cost[c]) for c in cells)
    total = sum(step_cost(cost, a, b) for a, b in zip(cells, cells[1:], strict=False))
    assert total == pytest.approx(dijkstra_reference(cost, (0, 0))[0, 2])
    assert total == pytest.approx(2 * math.sqrt(2) + 2)  # (0,0) (1,0) (2,1) (1,2) (0,2)


@pytest.mark.parametrize("case", CASES[4:], ids=IDS[4:])
def test_plan_paths_are_8_connected_and_optimal(case):
    seed, shape, lethal = case
    cost = random_cost(seed, shape, lethal)
    start = random_start(seed, shape)
    expected = dijkstra_reference(cost, start)
    rng = np.random.default_rng(seed)
    for _ in range(5):
        goal = (int(rng.integers(shape[0])), int(rng.integers(shape[1])))
        path = plan(cost, start, goal)
        if not np.isfinite(expected[goal]):
            assert path is None
            continue
        assert path is not None
        cells = [tuple(p) for p in path.tolist()]
        assert cells[0] == start and cells[-1] == goal
        steps = np.abs(np.diff(path, axis=0))
        assert (steps.max(axis=1) == 1).all()
        total = sum(step_cost(cost, a, b) for a, b in zip(cells, cells[1:], strict=False))
        assert total == pytest.approx(expected[goal], rel=1e-9)


def test_plan_refuses_goals_off_the_grid_lethal_or_unreachable():
    cost = np.ones((5, 5))
    cost[:, 2] = np.inf  # a full wall: the right half is unreachable
    assert plan(cost, (0, 0), (5, 0)) is None
    assert plan(cost, (0, 0), (0, -1)) is None
    assert plan(cost, (0, 0), (2, 2)) is None
    assert plan(cost, (0, 0), (4, 4)) is None
    assert plan(cost, (0, 0), (4, 1)) is not None


def test_dijkstra_may_start_in_a_lethal_cell():
    cost = np.ones((1, 4))
    cost[0, 0] = np.inf
    dist, _ = dijkstra(cost, (0, 0))
    np.testing.assert_array_equal(dist, [[0.0, 1.0, 2.0, 3.0]])
    assert np.isinf(dijkstra(cost, (0, 1))[0][0, 0])


def test_clearance_is_measured_to_the_nearest_occupied_edge():
    grid = np.full((3, 5), FREE, dtype=np.int8)
    grid[0, 0] = OCCUPIED
    grid[2, 4] = UNKNOWN  # unknown is not an obstacle
    got = clearance(grid, 0.1)
    assert got.dtype == np.float32
    # centre distances 0, 1, 2, sqrt 2, ... cells, minus half a cell, never below 0
    assert got[0, 0] == 0.0
    assert got[0, 1] == pytest.approx(0.05)
    assert got[0, 4] == pytest.approx(0.35)
    assert got[1, 1] == pytest.approx(0.1 * math.sqrt(2) - 0.05)
    assert got[2, 4] == pytest.approx(0.1 * math.hypot(2, 4) - 0.05, rel=1e-6)
    assert np.isinf(clearance(np.full((2, 2), FREE, dtype=np.int8), 0.1)).all()


def test_costmap_lethal_inflated_neutral_and_unknown():
    grid = np.full((1, 12), FREE, dtype=np.int8)
    grid[0, 0] = OCCUPIED
    grid[0, 10] = UNKNOWN
    cost = costmap(grid, 0.1, RADIUS, NAV)
    assert cost.dtype == np.float64
    # clearance of column k is (k - 0.5) * 0.1 m: columns 0-2 lie within the 0.18 m radius
    assert np.isinf(cost[0, :3]).all()
    for k in (3, 4, 5):
        inflated = 252.0 * math.exp(-NAV.cost_scaling * ((k - 0.5) * 0.1 - RADIUS))
        assert cost[0, k] == pytest.approx(NAV.neutral_cost + 0.8 * inflated, rel=1e-5)
    # beyond the 0.55 m inflation radius: neutral; unknown cells cost unknown_cost
    assert cost[0, 7] == NAV.neutral_cost and cost[0, 11] == NAV.neutral_cost
    assert cost[0, 10] == NAV.unknown_cost
    # cost decays with clearance
    assert cost[0, 3] > cost[0, 4] > cost[0, 5] > NAV.neutral_cost


def test_costmap_lethal_wins_over_unknown():
    grid = np.full((1, 5), UNKNOWN, dtype=np.int8)
    grid[0, 0] = OCCUPIED
    flat = NavConfig(unknown_cost=253.0)  # navfn allow_unknown on a costmap keeping NO_INFORMATION
    cost = costmap(grid, 0.1, RADIUS, flat)
    assert np.isinf(cost[0, :3]).all()
    assert (cost[0, 3:] == flat.unknown_cost).all()
    everything_unknown = costmap(np.full((2, 2), UNKNOWN, dtype=np.int8), 0.1, RADIUS, NAV)
    assert (everything_unknown == NAV.unknown_cost).all()


def test_unknown_costs_like_free_by_default():
    # the seed's global costmap: the obstacle layer's FREE over the static layer's NO_INFORMATION,
    # inflated like free space; so by default an unknown cell costs exactly what free costs there
    assert NAV.unknown_cost == NAV.neutral_cost
    known = np.zeros((1, 12), dtype=np.int8)
    known[0, 0] = OCCUPIED
    unknown = known.copy()
    unknown[0, 1:] = UNKNOWN
    np.testing.assert_array_equal(costmap(unknown, 0.1, RADIUS, NAV), costmap(known, 0.1, RADIUS, NAV))
    # with the old flat 253 the unknown cells away from the wall cost far more than free ones
    flat = costmap(unknown, 0.1, RADIUS, NavConfig(unknown_cost=253.0))
    assert flat[0, 11] == 253.0 > costmap(known, 0.1, RADIUS, NAV)[0, 11] == NAV.neutral_cost


@pytest.mark.parametrize("seed", range(40))
def test_costmap_equals_its_whole_grid_twin_bit_for_bit(seed):
    # the compiled costmap reads costs from tables by squared distance and searches no farther
    # than the inflation reaches: on random maps, resolutions, radii and inflation settings it
    # must give exactly the formula's floats over a whole-grid distance transform
    rng = np.random.default_rng(seed)
    shape = (int(rng.integers(1, 70)), int(rng.integers(1, 70)))
    share = rng.dirichlet([1.0, 1.0, 0.3])
    grid = rng.choice(np.array([UNKNOWN, FREE, OCCUPIED], dtype=np.int8), size=shape, p=share)
    resolution = float(rng.choice([0.05, 0.1, 0.2]))
    radius = float(rng.uniform(0.05, 0.4))
    nav = NavConfig(inflation_radius=float(rng.uniform(0.1, 1.2)),
                    cost_scaling=float(rng.uniform(1.0, 20.0)),
                    unknown_cost=float(rng.choice([NAV.neutral_cost, 253.0])))
    np.testing.assert_array_equal(costmap(grid, resolution, radius, nav),
                                  costmap_reference(grid, resolution, radius, nav))


def test_costmap_equals_its_twin_on_the_seed_worlds():
    from mrexplore.world import load_world

    for name in ("blocks", "maze", "office", "warehouse"):
        grid = load_world(name).truth.data
        np.testing.assert_array_equal(costmap(grid, 0.1, RADIUS, NAV),
                                      costmap_reference(grid, 0.1, RADIUS, NAV))


@pytest.mark.parametrize("seed", range(20))
def test_too_close_equals_the_whole_grid_clearance_comparison(seed):
    from mrexplore.robot.planning import too_close

    rng = np.random.default_rng(seed)
    shape = (int(rng.integers(1, 70)), int(rng.integers(1, 70)))
    grid = rng.choice(np.array([UNKNOWN, FREE, OCCUPIED], dtype=np.int8), size=shape,
                      p=rng.dirichlet([1.0, 1.0, 0.2 if seed % 4 else 0.0]))
    resolution = float(rng.choice([0.05, 0.1, 0.2]))
    limit = float(rng.choice([0.0, 0.05, 0.2, rng.uniform(0.0, 1.0)]))
    np.testing.assert_array_equal(too_close(grid, resolution, limit), clearance(grid, resolution) < limit)


def _nearest_by_whole_grid(cost, start, labels, limit):
    """The whole-grid search and lexsort nearest_in_labels replaced: per label, the reached
    cell of least cost (ties: lowest flat index), labels counting only where cost is finite."""
    usable = np.where(np.isfinite(cost), labels, 0)
    dist, _ = distance_field(cost, start, usable, max_labels=limit)
    reached = (usable > 0) & np.isfinite(dist)
    flat = np.flatnonzero(reached)
    labs, d = usable.ravel()[flat], dist.ravel()[flat]
    order = np.lexsort((flat, d, labs))
    first = order[np.r_[True, labs[order][1:] != labs[order][:-1]]] if flat.size else order
    return d[first], labs[first], flat[first]


@pytest.mark.parametrize("seed", range(24))
def test_nearest_in_labels_equals_the_whole_grid_search_and_sort(seed):
    # nearest's per-label nearest reached cell, compiled, against the search cut short at
    # max_labels and the whole-grid lexsort it replaced (ties in cost included); odd seeds
    # also give cells of cost 1 and excluded cells (what nearest once did to copies of the grids)
    from mrexplore import _kernels

    rng = np.random.default_rng(seed)
    shape = (int(rng.integers(1, 50)), int(rng.integers(1, 50)))
    cost = rng.integers(1, 3, shape).astype(np.float64) if seed % 2 else rng.uniform(1.0, 4.0, shape)
    cost[rng.random(shape) < 0.25] = np.inf
    labels = np.where(rng.random(shape) < 0.15, rng.integers(1, 8, shape), 0).astype(np.int32)
    start = random_start(seed, shape)
    limit = int(rng.integers(1, 5))
    one = excluded = None
    modified, usable = cost.copy(), labels.copy()
    if seed % 2:
        walls, labelled = np.flatnonzero(~np.isfinite(cost)), np.flatnonzero(labels)
        one = rng.choice(walls, walls.size // 2, replace=False).astype(np.int64)  # walls opened
        excluded = rng.choice(labelled, labelled.size // 3, replace=False).astype(np.int64)
        modified.ravel()[one] = 1.0
        usable.ravel()[excluded] = 0
    want = _nearest_by_whole_grid(modified, start, usable, limit)
    for top in (-1, 7):
        got = _kernels.nearest_in_labels(cost, *start, labels, limit, top, one, excluded)
        for g, w in zip(got, want, strict=True):
            np.testing.assert_array_equal(g, w)
    # the flags of one call do not stay for the next
    plain = _kernels.nearest_in_labels(cost, *start, labels, limit)
    for g, w in zip(plain, _nearest_by_whole_grid(cost, start, labels, limit), strict=True):
        np.testing.assert_array_equal(g, w)


@pytest.mark.parametrize("seed", range(30))
def test_costmap_updated_in_a_box_equals_the_whole_costmap(seed):
    # walls and unknown cells change inside a box (a laser scan's reach); the update recomputes
    # only the cells near the box and must give the whole costmap's values, bit for bit
    rng = np.random.default_rng(seed)
    nav = NavConfig()
    # grids large enough that the window is computed alone (small ones are done whole)
    rows, cols = (int(v) for v in rng.integers(5, 160, 2)) if seed < 5 else (
        int(v) for v in rng.integers(150, 300, 2))
    occ = (0.001, 0.004, 0.02)[seed % 3]  # sparse walls: nearest ones up to the inflation's reach
    before = rng.choice(np.array([FREE, OCCUPIED, UNKNOWN], dtype=np.int8), size=(rows, cols),
                        p=(0.96 - occ, occ, 0.04))
    after = before.copy()
    r0, c0 = int(rng.integers(-10, rows)), int(rng.integers(-10, cols))
    r1, c1 = r0 + int(rng.integers(0, 30)), c0 + int(rng.integers(0, 30))
    box = after[max(r0, 0):max(r1 + 1, 0), max(c0, 0):max(c1 + 1, 0)]
    box[...] = rng.choice(np.array([FREE, OCCUPIED, UNKNOWN], dtype=np.int8), size=box.shape,
                          p=(0.9, 0.05, 0.05))
    old = costmap(before, 0.05, 0.18, nav)
    got = update_costmap(old, after, 0.05, 0.18, nav, (r0, r1), (c0, c1))
    want = costmap(after, 0.05, 0.18, nav)
    assert got.shape == want.shape and np.array_equal(got, want)
    assert np.array_equal(old, costmap(before, 0.05, 0.18, nav))  # the old costmap is left alone


@pytest.mark.parametrize("seed", range(8))
def test_changed_box_is_the_least_box_of_the_differing_cells(seed):
    rng = np.random.default_rng(seed)
    old = rng.choice(np.array([FREE, OCCUPIED, UNKNOWN], dtype=np.int8), size=(40, 50))
    new = old.copy()
    for _ in range(int(rng.integers(0, 4))):  # no change, or a few cells changed
        new[int(rng.integers(0, 40)), int(rng.integers(0, 50))] += 1
    rows, cols = np.nonzero(old != new)
    want = None if rows.size == 0 else ((rows.min(), rows.max()), (cols.min(), cols.max()))
    assert changed_box(old, new) == want


def test_compiled_plan_equals_dijkstra_and_extract_path_over_many_searches():
    # one search after another (the kept state is stamped per search), grids growing and
    # shrinking, integer costs (many equal-cost paths: the parents must be the same), walls
    from mrexplore import _kernels

    rng = np.random.default_rng(11)
    for trial in range(120):
        rows, cols = (int(v) for v in rng.integers(1, 60, 2))
        cost = rng.integers(1, 4, size=(rows, cols)).astype(np.float64)
        cost[rng.random((rows, cols)) < rng.uniform(0.0, 0.4)] = np.inf
        start = (int(rng.integers(0, rows)), int(rng.integers(0, cols)))
        goal = (int(rng.integers(0, rows)), int(rng.integers(0, cols)))
        got = _kernels.plan_cells(cost, *start, *goal)
        dist, parent = dijkstra(cost, start, goal)
        if not np.isfinite(dist[goal]):
            assert got.shape == (0, 2), trial
        else:
            assert np.array_equal(got, extract_path(parent, cols, goal)), trial
