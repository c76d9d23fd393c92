"""local_planner: the compiled rollout kernels against their slow twins, the local costmap's
marking / clearing / inflation, and the planner's behaviour (acceleration, walls, boxed in,
escape)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from reference import (
    create_trajectories_reference,
    footprint_cost_reference,
    inflate_reference,
    target_distance_reference,
    trajectory_reference,
)

from mrexplore import _rollout
from mrexplore.config import LocalPlannerConfig
from mrexplore.grid import Pose
from mrexplore.robot.local_costmap import INSCRIBED, LETHAL, LocalCostmap, inflation_costs
from mrexplore.robot.local_planner import TrajectoryPlanner
from mrexplore.sim.kinematics import integrate

CFG = LocalPlannerConfig()
# a coarse window so that the pure-Python twin stays fast
COARSE = dataclasses.replace(CFG, resolution=0.03, vx_samples=6, vtheta_samples=7)


def scene(seed: int, config: LocalPlannerConfig, n_points: int = 12) -> tuple[LocalCostmap, Pose]:
    rng = np.random.default_rng(seed)
    pose = Pose(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)), float(rng.uniform(-3, 3)))
    costmap = LocalCostmap(config)
    angles = rng.uniform(-math.pi, math.pi, n_points)
    ranges = rng.uniform(0.2, 0.7, n_points)
    points = np.stack([pose.x + ranges * np.cos(angles), pose.y + ranges * np.sin(angles)], axis=1)
    costmap.update(pose, (pose.x, pose.y), points)
    return costmap, pose


def straight_plan(pose: Pose, heading: float, length: float = 5.0, step: float = 0.05) -> np.ndarray:
    s = np.arange(0.0, length, step)
    return np.stack([pose.x + s * math.cos(heading), pose.y + s * math.sin(heading)], axis=1)


# -- twins ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(6))
def test_footprint_cost_matches_reference(seed):
    rng = np.random.default_rng(seed)
    cost = rng.choice(np.array([0, 10, 120, 252, 253, 254, 255], dtype=np.uint8), size=(60, 70),
                      p=[0.5, 0.2, 0.1, 0.05, 0.05, 0.07, 0.03])
    footprint = LocalCostmap(CFG).footprint
    g = (-0.3, -0.2, 0.01)
    for _ in range(50):
        x, y, th = rng.uniform(-0.35, 0.5), rng.uniform(-0.25, 0.45), rng.uniform(-4, 4)
        assert _rollout.footprint_cost(cost, *g, footprint, x, y, th) == \
            footprint_cost_reference(cost, g, footprint, x, y, th)


@pytest.mark.parametrize("seed", range(4))
def test_compiled_footprint_corners_equal_the_numpy_ones(seed):
    rng = np.random.default_rng(seed)
    fast, exact = LocalCostmap(CFG), LocalCostmap(CFG, exact=True)
    for _ in range(300):  # poses inside, near and off the window's edges, any yaw
        fast.origin_x = exact.origin_x = float(rng.uniform(-2, 2))
        fast.origin_y = exact.origin_y = float(rng.uniform(-2, 2))
        pose = Pose(fast.origin_x + float(rng.uniform(-0.2, 1.7)),
                    fast.origin_y + float(rng.uniform(-0.2, 1.7)), float(rng.uniform(-7, 7)))
        got, want = fast.footprint_corners(pose), exact.footprint_corners(pose)
        assert (got is None) == (want is None)
        if want is not None:
            assert got.dtype == want.dtype and got.flags.c_contiguous
            np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("seed", range(4))
def test_compiled_plan_window_equals_the_numpy_one(seed):
    rng = np.random.default_rng(seed)
    for _ in range(300):  # random walks that leave and re-enter the window, or never reach it
        n = int(rng.integers(0, 60))
        plan = np.cumsum(rng.normal(0.0, 0.2, (n, 2)), axis=0) + rng.uniform(-1.5, 1.5, 2)
        pose = Pose(float(rng.uniform(-0.5, 0.5)), float(rng.uniform(-0.5, 0.5)), 0.0)
        thr = float(rng.choice([0.75, 0.3, 1e-9]))
        assert _rollout.plan_window(np.ascontiguousarray(plan), pose.x, pose.y, thr) == \
            TrajectoryPlanner._window_exact(plan.reshape(-1, 2), pose, thr)


@pytest.mark.parametrize("seed", range(6))
def test_target_distance_matches_reference(seed):
    rng = np.random.default_rng(seed)
    cost = rng.choice(np.array([0, 50, 253, 254], dtype=np.uint8), size=(25, 33), p=[0.6, 0.2, 0.1, 0.1])
    within = (rng.random(cost.shape) < 0.1).astype(np.uint8)
    seeds = np.stack([rng.integers(0, 25, 4), rng.integers(0, 33, 4)], axis=1).astype(np.int64)
    out = np.empty(cost.shape)
    _rollout.target_distance(cost, within, seeds, out)
    np.testing.assert_array_equal(out, target_distance_reference(cost, within.astype(bool), seeds))


@pytest.mark.parametrize("seed", range(12))
def test_both_map_grids_in_one_call_match_the_reference(seed):
    # the fast path's one call: path_dist sparing the footprint polygon's cells, goal_dist from
    # the last seed; corners partly off the grid, None (no footprint) and no seeds at all
    rng = np.random.default_rng(seed)
    rows, cols = int(rng.integers(3, 40)), int(rng.integers(3, 40))
    cost = rng.choice(np.array([0, 50, 253, 254, 255], dtype=np.uint8), size=(rows, cols),
                      p=[0.55, 0.2, 0.1, 0.1, 0.05])
    k = 0 if seed == 5 else int(rng.integers(1, 6))
    seeds = np.stack([rng.integers(0, rows, k), rng.integers(0, cols, k)], axis=1).astype(np.int64)
    corners = None if seed % 4 == 3 else np.ascontiguousarray(np.stack(
        [rng.integers(-3, cols + 3, 6), rng.integers(-3, rows + 3, 6)], axis=1).astype(np.int64))
    within = (np.zeros(cost.shape, dtype=bool) if corners is None
              else _rollout.polygon_cells(rows, cols, corners))
    path_out, goal_out = np.empty(cost.shape), np.empty(cost.shape)
    _rollout.target_distances(cost, corners, seeds, path_out, goal_out)
    np.testing.assert_array_equal(path_out, target_distance_reference(cost, within, seeds))
    np.testing.assert_array_equal(goal_out,
                                  target_distance_reference(cost, np.zeros_like(within), seeds[-1:]))


@pytest.mark.parametrize("seed", range(4))
def test_inflation_matches_reference(seed):
    rng = np.random.default_rng(seed)
    config = dataclasses.replace(CFG, resolution=0.02, width=0.8, height=0.6)
    costmap = LocalCostmap(config)
    obstacles = np.where(rng.random((costmap.rows, costmap.cols)) < 0.01, LETHAL, 0).astype(np.uint8)
    out = np.empty_like(obstacles)
    _rollout.inflate(obstacles, inflation_costs(config, costmap.inscribed_radius), out)
    expected = inflate_reference(obstacles, 0.02, costmap.inscribed_radius, 0.55, 10.0)
    np.testing.assert_array_equal(out, expected)


@pytest.mark.parametrize("seed", range(8))
def test_rollout_and_sampling_match_reference(seed):
    rng = np.random.default_rng(seed)
    costmap, pose = scene(seed, COARSE)
    planner = TrajectoryPlanner(COARSE)
    planner.set_plan(straight_plan(pose, pose.yaw + rng.uniform(-1.5, 1.5)))
    window, _ = planner._transformed_plan(pose, costmap)
    assert window is not None
    planner._update_grids(pose, window, costmap)
    grids = (costmap.cost, planner.path_dist, planner.goal_dist, costmap.origin_x, costmap.origin_y,
             costmap.resolution, costmap.footprint, planner._scoring(costmap))
    g = (costmap.origin_x, costmap.origin_y, costmap.resolution)
    ref_grids = (costmap.cost, planner.path_dist, planner.goal_dist, g, costmap.footprint,
                 planner._scoring(costmap))
    codes = set()
    for _ in range(20):
        vx, vth = rng.uniform(0, 0.3), rng.uniform(-0.9, 0.9)
        samp = (rng.uniform(-0.1, 0.3), rng.uniform(-1, 1))
        got = _rollout.score_trajectory(*grids, pose.x, pose.y, pose.yaw, vx, vth, *samp)
        want = trajectory_reference(*ref_grids, pose.x, pose.y, pose.yaw, vx, vth, *samp)
        assert got == pytest.approx(want, rel=1e-12, abs=1e-12)
        codes.add(math.copysign(1, got[0]))
    for escaping, left, right in ((False, False, False), (True, False, True), (False, True, False)):
        vx, vth = rng.uniform(0, 0.3), rng.uniform(-0.9, 0.9)
        args = (pose.x, pose.y, pose.yaw, vx, vth, 0.05, 0.3, -1.0, 0.9, COARSE.vx_samples,
                COARSE.vtheta_samples, 0.7, 0.325, escaping, left, right)
        got = _rollout.create_trajectories(*grids, *args, exact=True)
        want = create_trajectories_reference(*ref_grids, *args)
        assert got == pytest.approx(want, rel=1e-12, abs=1e-12)
        # the fast path (pruning, outline bounds) gives the exact path's choice, bit for bit
        assert _rollout.create_trajectories(*grids, *args) == got
        assert _rollout.create_trajectories(*grids, *args, costmap.outline_bound) == got


def test_box_max_matches_a_padded_window_maximum():
    rng = np.random.default_rng(3)
    for h in (0, 1, 4, 21):
        cost = rng.integers(0, 256, size=(31, 47)).astype(np.uint8)
        out = np.zeros_like(cost)
        _rollout.box_max(cost, h, out)
        padded = np.pad(cost, h, constant_values=255)
        want = np.array([[padded[r:r + 2 * h + 1, c:c + 2 * h + 1].max() for c in range(47)]
                         for r in range(31)])
        np.testing.assert_array_equal(out, want)


def sampling_args(rng: np.random.Generator, pose: Pose) -> tuple:
    """createTrajectories' arguments around ``pose`` with random velocities, windows and flags."""
    vx, vth = rng.uniform(0, 0.3), rng.uniform(-0.9, 0.9)
    lo_x, lo_th = max(0.05, vx - 0.085), max(-1.0, vth - 3.4)
    flags = tuple(bool(f) for f in rng.random(3) < (0.15, 0.2, 0.2))
    return (pose.x, pose.y, pose.yaw, vx, vth, lo_x, max(min(0.3, vx + 0.085), 0.05), lo_th,
            min(0.9, vth + 3.4), CFG.vx_samples, CFG.vtheta_samples, 0.7, 0.325, *flags)


@pytest.mark.parametrize("seed", range(40))
def test_fast_sampling_gives_the_exact_choice_at_full_resolution(seed):
    # random obstacles from sparse to dense, close enough that many trajectories collide
    rng = np.random.default_rng(100 + seed)
    costmap, pose = scene(seed, CFG, n_points=int(rng.integers(0, 120)))
    planner = TrajectoryPlanner(CFG)
    planner.set_plan(straight_plan(pose, pose.yaw + rng.uniform(-3, 3)))
    window, _ = planner._transformed_plan(pose, costmap)
    assert window is not None
    planner._update_grids(pose, window, costmap)
    grids = (costmap.cost, planner.path_dist, planner.goal_dist, costmap.origin_x, costmap.origin_y,
             costmap.resolution, costmap.footprint, planner._scoring(costmap))
    box = np.zeros_like(costmap.cost)
    _rollout.box_max(costmap.cost, costmap._margin, box)  # a generic bound, from the costs alone
    for _ in range(6):
        args = sampling_args(rng, pose)
        exact = _rollout.create_trajectories(*grids, *args, exact=True)
        assert _rollout.create_trajectories(*grids, *args, costmap.outline_bound) == exact
        assert _rollout.create_trajectories(*grids, *args, box) == exact
        assert _rollout.create_trajectories(*grids, *args) == exact


@pytest.mark.parametrize("seed", range(30))
def test_fast_sampling_gives_the_exact_choice_under_any_dynamics(seed):
    # the fast path shares headings and speed ramps between samples: random accelerations,
    # horizons, granularities, start speeds on either side of the window (ramps up and down)
    rng = np.random.default_rng(700 + seed)
    costmap, pose = scene(seed, CFG, n_points=int(rng.integers(0, 80)))
    planner = TrajectoryPlanner(CFG)
    planner.set_plan(straight_plan(pose, pose.yaw + rng.uniform(-3, 3)))
    window, _ = planner._transformed_plan(pose, costmap)
    assert window is not None
    planner._update_grids(pose, window, costmap)
    for _ in range(4):
        scoring = (float(rng.choice([0.0, 0.05, rng.uniform(0.01, 3.0)])), float(rng.uniform(0.1, 5.0)),
                   float(rng.uniform(0.3, 3.0)), float(rng.uniform(0.01, 0.1)),
                   float(rng.uniform(0.01, 0.1)), *planner._scoring(costmap)[5:])
        grids = (costmap.cost, planner.path_dist, planner.goal_dist, costmap.origin_x,
                 costmap.origin_y, costmap.resolution, costmap.footprint, scoring)
        vx, vth = float(rng.uniform(-0.2, 0.6)), float(rng.uniform(-1.5, 1.5))
        lo_x = float(rng.uniform(0.0, 0.4))
        lo_th = float(rng.uniform(-2.0, 0.5))
        args = (pose.x, pose.y, pose.yaw, vx, vth, lo_x, lo_x + float(rng.uniform(0.0, 0.3)), lo_th,
                lo_th + float(rng.uniform(0.1, 2.5)), int(rng.integers(2, 25)),
                int(rng.integers(2, 25)), float(rng.uniform(0.0, 1.0)), 0.325,
                *(bool(f) for f in rng.random(3) < (0.15, 0.2, 0.2)))
        exact = _rollout.create_trajectories(*grids, *args, exact=True)
        assert _rollout.create_trajectories(*grids, *args, costmap.outline_bound) == exact
        assert _rollout.create_trajectories(*grids, *args) == exact


@pytest.mark.parametrize("seed", range(30))
def test_compiled_plan_seeds_equal_the_numpy_densify(seed):
    rng = np.random.default_rng(seed)
    costmap = LocalCostmap(CFG)
    costmap.origin_x, costmap.origin_y = rng.uniform(-1, 1, 2)
    n = int(rng.integers(0, 40))
    step = rng.choice([0.004, 0.01, 0.05, 0.3])  # finer and coarser than the grid
    heading = np.cumsum(rng.normal(0, 0.6, n))
    start = np.array([costmap.origin_x, costmap.origin_y]) + rng.uniform(-0.5, 2.0, 2)
    plan = start + np.cumsum(step * np.stack([np.cos(heading), np.sin(heading)], 1), axis=0)
    plan = np.ascontiguousarray(plan.reshape(-1, 2))
    got = _rollout.plan_seeds(plan, CFG.resolution, costmap.origin_x, costmap.origin_y,
                              costmap.rows, costmap.cols)
    np.testing.assert_array_equal(got, TrajectoryPlanner._seeds_exact(plan, costmap))


@pytest.mark.parametrize("seed", range(6))
def test_outline_bound_holds_the_outline_cost_at_any_yaw(seed):
    rng = np.random.default_rng(seed)
    costmap = LocalCostmap(CFG)
    density = (5e-5, 1e-4, 2e-4, 3e-4, 5e-4, 1e-3)[seed]
    costmap.obstacles[:] = np.where(rng.random(costmap.obstacles.shape) < density, LETHAL, 0)
    _rollout.inflate(costmap.obstacles, costmap._table, costmap.cost, costmap._bound_table,
                     costmap._margin, costmap.outline_bound)
    legal = tight = 0
    for _ in range(3000):
        x, y = rng.uniform(0.0, 1.5, 2)
        fc = costmap.footprint_cost(x, y, rng.uniform(-4, 4))
        r, c = int(y / CFG.resolution), int(x / CFG.resolution)
        bound = costmap.outline_bound[min(r, costmap.rows - 1), min(c, costmap.cols - 1)]
        if bound < LETHAL:
            assert 0 <= fc <= bound
            legal += 1
            tight += bound - fc < 40
        else:
            assert bound == LETHAL or bound == 255
    assert legal > 100 and tight > legal / 4  # the bound is used, and not vacuous


@pytest.mark.parametrize("seed", range(6))
def test_fast_inflation_equals_the_exact_transform(seed):
    rng = np.random.default_rng(seed)
    costmap = LocalCostmap(CFG)
    for density in (0.0, 1e-4, 1e-3, 1e-2, 0.2, 1.0):
        obstacles = np.where(rng.random(costmap.obstacles.shape) < density, LETHAL, 0).astype(np.uint8)
        fast, exact = np.empty_like(obstacles), np.empty_like(obstacles)
        _rollout.inflate(obstacles, costmap._table, fast, costmap._bound_table, costmap._margin,
                         costmap.outline_bound)
        _rollout.inflate_exact(obstacles, costmap._table, exact)
        np.testing.assert_array_equal(fast, exact)


@pytest.mark.parametrize("seed", range(4))
def test_a_refresh_that_keeps_an_unchanged_layer_equals_inflating_anew(seed):
    # scans from poses that stay, turn in place or move, and layers edited in place: after each
    # refresh the kept cost and outline bound equal those inflated from the layer as it is
    rng = np.random.default_rng(seed)
    fast, exact = LocalCostmap(CFG), LocalCostmap(CFG, exact=True)
    pose = Pose(0.0, 0.0, 0.0)
    angles = rng.uniform(-math.pi, math.pi, 40)
    ranges = rng.uniform(0.2, 0.7, 40)
    skipped = 0
    for _ in range(30):
        move = rng.integers(0, 4)
        if move == 1:  # a turn in place
            pose = Pose(pose.x, pose.y, float(rng.uniform(-3, 3)))
        elif move == 2:  # a move of up to a few cells
            pose = Pose(pose.x + float(rng.uniform(-0.03, 0.03)), pose.y, pose.yaw)
        points = np.stack([pose.x + ranges * np.cos(angles), pose.y + ranges * np.sin(angles)], axis=1)
        if move == 3:  # the layer edited in place, then refreshed
            r, c = rng.integers(0, fast.rows, 2)
            fast.obstacles[r, c] = exact.obstacles[r, c] = LETHAL - fast.obstacles[r, c]
            before = fast._inflated
            fast.refresh()
            exact.refresh()
        else:
            before = fast._inflated
            fast.update(pose, (pose.x, pose.y), points)
            exact.update(pose, (pose.x, pose.y), points)
        skipped += before is not None and fast._inflated is before  # kept, not inflated
        np.testing.assert_array_equal(fast.obstacles, exact.obstacles)
        np.testing.assert_array_equal(fast.cost, exact.cost)
        cost, bound = np.empty_like(fast.cost), np.empty_like(fast.cost)
        _rollout.inflate(fast.obstacles, fast._table, cost, fast._bound_table, fast._margin, bound)
        np.testing.assert_array_equal(fast.outline_bound, bound)
    assert 0 < skipped < 30


def lidar(pose: Pose, discs: np.ndarray, half_width: float, beams: int = 181) -> np.ndarray:
    """End points (n, 2) [m] of a forward 180-degree scan in a corridor |y| < half_width with
    disc obstacles (cx, cy, radius); beams without a hit within 3.0 m are left out."""
    angles = pose.yaw + np.linspace(-math.pi / 2, math.pi / 2, beams)
    d = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(d[:, 1] > 0, (half_width - pose.y) / d[:, 1], (-half_width - pose.y) / d[:, 1])
    t = np.where(t > 0, t, np.inf)
    for cx, cy, rad in discs:
        ox, oy = pose.x - cx, pose.y - cy
        b = d[:, 0] * ox + d[:, 1] * oy
        disc = b * b - (ox * ox + oy * oy - rad * rad)
        hit = -b - np.sqrt(np.maximum(disc, 0.0))
        t = np.where((disc >= 0) & (hit > 0) & (hit < t), hit, t)
    keep = t < 3.0
    return np.stack([pose.x + t[keep] * d[keep, 0], pose.y + t[keep] * d[keep, 1]], axis=1)


@pytest.mark.parametrize("seed", range(4))
def test_closed_loop_fast_path_equals_exact_path(seed):
    """Recorded scenes: a robot driven by the fast planner through a cluttered corridor; at every
    cycle the exact costmap and planner, given the same history, agree bit for bit."""
    rng = np.random.default_rng(seed)
    side = rng.choice([-1.0, 1.0], 6) * rng.uniform(0.3, 0.6, 6)  # beside the plan, narrowing it
    discs = np.stack([rng.uniform(0.8, 6.0, 6), side, rng.uniform(0.03, 0.12, 6)], 1)
    pose = Pose(0.0, float(rng.uniform(-0.2, 0.2)), float(rng.uniform(-0.5, 0.5)))
    fast_map, exact_map = LocalCostmap(CFG), LocalCostmap(CFG, exact=True)
    fast, exact = TrajectoryPlanner(CFG), TrajectoryPlanner(CFG, exact=True)
    for p in (fast, exact):
        p.set_plan(straight_plan(Pose(0.0, 0.0, 0.0), 0.0, 7.0))
    v = w = 0.0
    moved = 0.0
    for _ in range(150):
        points = lidar(pose, discs, 0.8)
        for costmap in (fast_map, exact_map):
            costmap.update(pose, (pose.x, pose.y), points)
        np.testing.assert_array_equal(fast_map.cost, exact_map.cost)
        cmd = fast.compute_velocity_commands(pose, v, w, fast_map)
        assert exact.compute_velocity_commands(pose, v, w, exact_map) == cmd
        for name in ("prev", "escape_pose", "escaping", "stuck_left", "stuck_right", "rotating_left",
                     "rotating_right", "reached_goal", "rotating_to_goal"):
            assert getattr(fast, name) == getattr(exact, name)
        np.testing.assert_array_equal(fast.path_dist, exact.path_dist)
        np.testing.assert_array_equal(fast.goal_dist, exact.goal_dist)
        v, w = (cmd.v, cmd.w) if cmd.ok else (0.0, 0.0)
        nxt = integrate(pose, v, w, CFG.sim_period)
        moved += math.hypot(nxt.x - pose.x, nxt.y - pose.y)
        pose = nxt
        if fast.is_goal_reached():
            break
    assert moved > 1.0  # the scenes cover driving, not only standing still


# -- the local costmap ---------------------------------------------------------------------------
def test_costmap_marks_within_obstacle_range_and_clears_along_rays():
    costmap = LocalCostmap(CFG)
    pose = Pose(0.0, 0.0, 0.0)
    wall = np.array([[0.5, y] for y in np.linspace(-0.3, 0.3, 61)])
    costmap.update(pose, (0.0, 0.0), wall)
    r, c = costmap.spec.cell_of(0.5, 0.0)
    assert costmap.obstacles[r, c] == LETHAL
    assert costmap.cost[r, c - 5] == INSCRIBED  # 5 cells < inscribed radius
    assert 0 < costmap.cost[r, c - 30] < INSCRIBED  # decaying inflation
    # the wall is gone: dense beams now end beyond the window and clear the cells they pass
    # (sparse beams leave some cells: Bresenham rays need not cross every cell of a thin wall)
    angles = np.linspace(-0.7, 0.7, 1401)
    far = 2.0 * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    costmap.update(pose, (0.0, 0.0), far)
    assert costmap.obstacles[r, c] == 0
    assert not (costmap.cost >= INSCRIBED).any()
    # readings flagged invalid (max range) neither mark nor clear
    costmap.update(pose, (0.0, 0.0), wall, valid=np.zeros(len(wall), dtype=bool))
    assert costmap.obstacles.max() == 0
    # beyond obstacle_range nothing is marked (a short range makes the window's edge far)
    short = LocalCostmap(dataclasses.replace(CFG, obstacle_range=0.4))
    short.update(pose, (0.0, 0.0), wall)
    assert short.obstacles.max() == 0


def test_costmap_rolls_with_the_robot_and_clears_its_footprint():
    costmap = LocalCostmap(CFG)
    costmap.update(Pose(0.0, 0.0, 0.0), (0.0, 0.0), np.array([[0.6, 0.0], [0.05, 0.0]]))
    assert costmap.obstacles[costmap.spec.cell_of(0.6, 0.0)] == LETHAL
    assert costmap.obstacles[costmap.spec.cell_of(0.05, 0.0)] == 0  # under the footprint
    costmap.update(Pose(0.3, 0.0, 0.0), (0.3, 0.0), np.zeros((0, 2)))
    assert costmap.origin_x == pytest.approx(0.3 - 0.7475, abs=0.011)
    (r, c), = np.argwhere(costmap.obstacles == LETHAL)  # remembered, shifted by whole cells
    x, y = costmap.spec.point_of(r, c)
    assert abs(x - 0.6) <= 0.011 and abs(y) <= 0.011
    costmap.update(Pose(2.0, 0.0, 0.0), (2.0, 0.0), np.zeros((0, 2)))
    assert costmap.obstacles.max() == 0  # left the window: forgotten


# -- the planner ---------------------------------------------------------------------------------
def drive(planner: TrajectoryPlanner, costmap: LocalCostmap, pose: Pose, seconds: float,
          walls: np.ndarray | None = None):
    """Apply each command for one control period (Gazebo's kobuki plugin sets wheel speeds at
    once); yield ``(t, pose, command)``."""
    v = w = 0.0
    period = CFG.sim_period
    for k in range(int(round(seconds / period))):
        points = walls if walls is not None else np.zeros((0, 2))
        costmap.update(pose, (pose.x, pose.y), points)
        cmd = planner.compute_velocity_commands(pose, v, w, costmap)
        yield k * period, pose, cmd
        v, w = (cmd.v, cmd.w) if cmd.ok else (0.0, 0.0)
        pose = integrate(pose, v, w, period)


def test_standstill_reaches_quarter_speed_within_2_5_s():
    pose = Pose(0.0, 0.0, 0.0)
    planner = TrajectoryPlanner(CFG)
    planner.set_plan(straight_plan(pose, 0.0, 6.0))
    speeds = [(t + CFG.sim_period, cmd.v) for t, _, cmd in drive(planner, LocalCostmap(CFG), pose, 4.0)]
    first = next(t for t, v in speeds if v >= 0.25)
    assert first <= 2.5
    assert max(v for _, v in speeds) <= CFG.max_vel_x + 1e-9
    # not at once either: each cycle's window grows by acc_lim_x * sim_time
    assert first >= 3 * CFG.sim_period - 1e-9


def test_never_drives_into_a_wall_across_the_path():
    pose = Pose(0.0, 0.0, 0.0)
    wall = np.array([[0.6, y] for y in np.linspace(-0.7, 0.7, 141)])
    planner = TrajectoryPlanner(CFG)
    planner.set_plan(straight_plan(pose, 0.0, 3.0))
    costmap = LocalCostmap(CFG)
    for _, p, cmd in drive(planner, costmap, pose, 10.0, wall):
        assert p.x + 0.19 < 0.6  # the padded footprint never reaches the wall
        if cmd.ok and cmd.v > 0:
            assert costmap.footprint_cost(p.x, p.y, p.yaw) >= 0


def test_boxed_in_reports_no_valid_trajectory():
    pose = Pose(0.0, 0.0, 0.0)
    s = np.linspace(-0.3, 0.3, 61)
    box = np.concatenate([np.stack([np.full_like(s, 0.3), s], 1), np.stack([np.full_like(s, -0.3), s], 1),
                          np.stack([s, np.full_like(s, 0.3)], 1), np.stack([s, np.full_like(s, -0.3)], 1)])
    costmap = LocalCostmap(CFG)
    costmap.update(pose, (0.0, 0.0), box)
    planner = TrajectoryPlanner(CFG)
    planner.set_plan(straight_plan(pose, 0.0, 3.0))
    assert planner.compute_velocity_commands(pose, 0.0, 0.0, costmap) == (0.0, 0.0, False)
    # the same robot with the box open towards the goal has a way out
    costmap = LocalCostmap(CFG)
    costmap.update(pose, (0.0, 0.0), box[box[:, 0] < 0.29])
    assert planner.compute_velocity_commands(pose, 0.0, 0.0, costmap).ok


def test_escape_backs_up_when_every_trajectory_collides_and_resets_after_escape_reset_dist():
    config = dataclasses.replace(CFG, footprint_clearing_enabled=False)
    pose = Pose(0.0, 0.0, 0.0)
    costmap = LocalCostmap(config)
    costmap.update(pose, (0.0, 0.0), np.array([[0.185, 0.0]]))  # lethal on the footprint's outline
    assert costmap.footprint_cost(0.0, 0.0, 0.0) == -1
    planner = TrajectoryPlanner(config)
    planner.set_plan(straight_plan(pose, 0.0, 3.0))
    cmd = planner.compute_velocity_commands(pose, 0.0, 0.0, costmap)
    assert cmd == (config.escape_vel, 0.0, True)  # backing up counts as valid, as in the original
    assert planner.escaping and planner.escape_pose[:2] == (0.0, 0.0)
    # still within escape_reset_dist of where it started: still escaping
    near = Pose(-0.05, 0.0, 0.0)
    planner.compute_velocity_commands(near, config.escape_vel, 0.0, costmap)
    assert planner.escaping
    away = Pose(-0.15, 0.0, 0.0)
    costmap.update(away, (away.x, away.y), np.zeros((0, 2)))
    cmd = planner.compute_velocity_commands(away, config.escape_vel, 0.0, costmap)
    assert cmd.ok and not planner.escaping


def test_goal_within_tolerance_stops_and_reports_reached():
    pose = Pose(0.0, 0.0, 0.0)
    planner = TrajectoryPlanner(CFG)
    planner.set_plan(straight_plan(pose, 0.0, 0.45))
    costmap = LocalCostmap(CFG)
    costmap.update(pose, (0.0, 0.0), np.zeros((0, 2)))
    assert planner.compute_velocity_commands(pose, 0.2, 0.0, costmap) == (0.0, 0.0, True)
    assert planner.is_goal_reached()
    # a goal yaw beyond yaw_goal_tolerance: slow down first (acc_lim_x * sim_period), then turn
    strict = TrajectoryPlanner(dataclasses.replace(CFG, yaw_goal_tolerance=0.1))
    strict.set_plan(straight_plan(pose, 0.0, 0.45), goal_yaw=math.pi / 2)
    cmd = strict.compute_velocity_commands(pose, 0.2, 0.0, costmap)
    assert cmd.ok and cmd.v == pytest.approx(0.2 - 0.05 * 0.2) and cmd.w == 0.0
    cmd = strict.compute_velocity_commands(pose, 0.0, 0.0, costmap)
    assert cmd.ok and cmd.v == 0.0 and CFG.min_in_place_vel_theta <= cmd.w <= 1.0
    assert not strict.is_goal_reached()


@pytest.mark.parametrize("seed", range(8))
def test_obstacle_update_skipping_repeated_end_cells_equals_walking_every_ray(seed):
    # dense beams end in the same cell; the fast path walks such a ray once. On random scans
    # (some beams past the window, some past the ranges) the grid must equal the exact walk's
    rng = np.random.default_rng(seed)
    rows, cols = int(rng.integers(20, 160)), int(rng.integers(20, 160))
    res = float(rng.choice([0.01, 0.1]))
    start = (rng.random((rows, cols)) < 0.2).astype(np.uint8) * LETHAL
    sx, sy = rng.uniform(0.2, 0.8) * cols * res, rng.uniform(0.2, 0.8) * rows * res
    angles = np.sort(rng.uniform(-math.pi, math.pi, int(rng.integers(1, 1500))))
    ranges = rng.uniform(0.0, 1.5, len(angles)) * max(rows, cols) * res
    points = np.ascontiguousarray(np.stack([sx + ranges * np.cos(angles), sy + ranges * np.sin(angles)],
                                           axis=1))
    grids = []
    for exact in (False, True):
        grid = start.copy()
        _rollout.update_obstacles(grid, 0.0, 0.0, res, sx, sy, points, 0.6 * cols * res, 0.8 * rows * res,
                                  exact)
        grids.append(grid)
    np.testing.assert_array_equal(grids[0], grids[1])
